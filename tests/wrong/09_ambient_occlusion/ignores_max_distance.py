"""Wrong: every hit occludes, however far."""
from _ao import make

EXPECT = {"wall": "however far the wall", "box": "farther than max_distance do not count"}

ambient_occlusion = make(use_max=False)
