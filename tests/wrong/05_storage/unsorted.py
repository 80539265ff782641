"""Wrong: the photons returned farthest first."""
from _tree import make
from photonlab.stages.storage import store_photon  # noqa: F401

EXPECT = {"knn_cloud": "not sorted"}

locate_photons = make(sort=False)
