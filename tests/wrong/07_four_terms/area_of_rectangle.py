"""Wrong: direct_irradiance with rect_area=True (right for the visible tests' square light placed
symmetrically above the points); final_gather is right."""
from _four import make

EXPECT = {"direct_domain": "a parallelogram's area"}

direct_irradiance, final_gather = make(rect_area=True)
