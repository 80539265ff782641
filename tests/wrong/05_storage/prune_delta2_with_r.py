"""Wrong: the far side of a split plane is pruned by comparing δ² with the radius r, not
with r² (the bound is kept squared, but its square root is used in the test). At unit scale
with r < 1 that only searches more; at scale 1000 it skips photons."""
from _tree import make
from photonlab.stages.storage import store_photon  # noqa: F401

EXPECT = {"knn_domain": "δ² with r instead of r²"}

locate_photons = make(prune_with_radius=True)
