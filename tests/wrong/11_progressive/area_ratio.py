"""Wrong: the radius shrinks by the area ratio (no square root)."""
from _sppm import make

EXPECT = {"update": "the radius takes its square root", "first_pass": "R √α"}

sppm_update, sppm_radiance = make(sqrt=False)
