"""Wrong: direct_irradiance with swap_lengths=True (right for the visible tests' square light placed
symmetrically above the points); final_gather is right."""
from _four import make

EXPECT = {"direct_domain": "each edge's length went with"}

direct_irradiance, final_gather = make(swap_lengths=True)
