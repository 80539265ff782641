"""Wrong: no guard for the points no photon has reached (0/0)."""
from _sppm import make

EXPECT = {"first_pass": "0/0"}

sppm_update, sppm_radiance = make(guard=False)
