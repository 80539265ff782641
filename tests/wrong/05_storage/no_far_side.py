"""Wrong: a query that never searches the far side of a split plane, and misses the true nearest."""
from _tree import make
from photonlab.stages.storage import store_photon  # noqa: F401

EXPECT = {"knn_cloud": "true nearest photon is missed"}

locate_photons = make(far_side=False)
