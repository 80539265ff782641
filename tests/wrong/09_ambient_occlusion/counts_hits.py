"""Wrong: the fraction of rays that hit something."""
from _ao import make

EXPECT = {"open_plane": "fraction of rays that hit nothing", "wall": "counts the rays that hit something"}

ambient_occlusion = make(misses=False)
