"""Wrong: records in front of the point are used."""
from _cache import make

EXPECT = {"interpolate": "records in front of the point are used"}

ward_weight, interpolate_irradiance = make(in_front=False)
