"""Wrong: photons from behind the surface counted."""
from _estimate import make

EXPECT = {"behind": "from behind the surface were counted"}

radiance_estimate = make(facing=False)
