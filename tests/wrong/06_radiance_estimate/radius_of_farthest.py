"""Wrong: r taken as the farthest photon found even when fewer than k lie within max_radius."""
from _estimate import make

EXPECT = {"max_radius": "r is max_radius"}

radiance_estimate = make(r_from="farthest")
