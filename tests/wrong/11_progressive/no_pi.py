"""Wrong: the estimate divides by R² N_e, not by the disk's area π R² times N_e."""
from _sppm import make

EXPECT = {"radiance": "π is missing", "plane": "your estimate is off"}

sppm_update, sppm_radiance = make(pi=False)
