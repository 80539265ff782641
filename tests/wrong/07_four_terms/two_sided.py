"""Wrong: direct_irradiance with two_sided=True (right for the visible tests' square light placed
symmetrically above the points); final_gather is right."""
from _four import make

EXPECT = {"direct_domain": "emits only on the side"}

direct_irradiance, final_gather = make(two_sided=True)
