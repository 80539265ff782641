"""Wrong: the cone filter not normalised by 1 − 2/(3 k_f)."""
from _estimate import make

EXPECT = {"cone_filter": "not normalised"}

radiance_estimate = make(cone_norm=False)
