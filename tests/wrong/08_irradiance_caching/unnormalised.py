"""Wrong: the weighted sum is not divided by the sum of the weights."""
from _cache import make

EXPECT = {"interpolate": "not normalised", "constant": "reproduces a constant exactly"}

ward_weight, interpolate_irradiance = make(normalise=False)
