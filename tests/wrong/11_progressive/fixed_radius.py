"""Wrong: the radius never shrinks (photon mapping's fixed disk)."""
from _sppm import make

EXPECT = {"update": "the radius never shrinks", "plane": "the radius never shrank"}

sppm_update, sppm_radiance = make(shrink=False)
