"""Wrong: |x − x_i| not divided by R_i."""
from _cache import make

EXPECT = {"weight": "not divided by the record's radius"}

ward_weight, interpolate_irradiance = make(over_r=False)
