"""Wrong: the normal term without its square root."""
from _cache import make

EXPECT = {"weight": "lacks its square root"}

ward_weight, interpolate_irradiance = make(sqrt=False)
