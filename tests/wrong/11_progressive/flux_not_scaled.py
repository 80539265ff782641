"""Wrong: the flux keeps the photons outside the smaller disk."""
from _sppm import make

EXPECT = {"update": "the flux is not scaled with the disk", "plane": "your estimate is off"}

sppm_update, sppm_radiance = make(scale_flux=False)
