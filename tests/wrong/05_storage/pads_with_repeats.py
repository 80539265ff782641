"""Wrong: with fewer than k photons within max_radius, the row is filled up with the last
photon found again instead of index −1 and dist2 inf."""
from _tree import make
from photonlab.stages.storage import store_photon  # noqa: F401

EXPECT = {"knn_domain": "filled up with the last photon again"}

locate_photons = make(pad_with_last=True)
