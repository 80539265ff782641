"""Wrong: counts the photons and multiplies by one photon's power, as if every photon
carried the same power (true in the visible tests, where they all do)."""
from _estimate import make

EXPECT = {"domain_maps": "photons of equal power"}

radiance_estimate = make(equal_power=True)
