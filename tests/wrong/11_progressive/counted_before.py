"""Wrong: the ratio of the radii uses the count that already holds this pass's αM."""
from _sppm import make

EXPECT = {"update": "counted before the update", "first_pass": "the first photons"}

sppm_update, sppm_radiance = make(counted_before=True)
