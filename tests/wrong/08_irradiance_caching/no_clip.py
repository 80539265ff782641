"""Wrong: √(1 − n · n_i) without clipping n · n_i: for two equal tilted normals the dot
product can round to 1 + 2e-16, and the square root of −2e-16 is NaN (the visible tests'
equal normals are along +z, where n · n_i is exactly 1)."""
from _cache import make

EXPECT = {"weight_domain": "clip n · n_i to [−1, 1] first"}

ward_weight, interpolate_irradiance = make(clip=False)
