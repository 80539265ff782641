"""Wrong: the disk's area taken as r² (no π)."""
from _estimate import make

EXPECT = {"uniform_density": "π times too large"}

radiance_estimate = make(area="r2")
