"""Wrong: every record is used, however small its weight."""
from _cache import make

EXPECT = {"interpolate": "however small its weight", "cache": "Ward's bound keeps it near a"}

ward_weight, interpolate_irradiance = make(threshold=False)
