"""Wrong: α scales the new flux, and the count keeps every photon."""
from _sppm import make

EXPECT = {"update": "α is applied to the flux instead of the count", "plane": "your estimate is off"}

sppm_update, sppm_radiance = make(alpha_on_flux=True)
