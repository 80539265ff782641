"""Wrong: the irradiance returned instead of the radiance."""
from _estimate import make

EXPECT = {"uniform_density": "returned the irradiance"}

radiance_estimate = make(radiance=False)
