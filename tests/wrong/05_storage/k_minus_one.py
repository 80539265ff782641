"""Wrong: a query that returns k − 1 photons."""
from _tree import make
from photonlab.stages.storage import store_photon  # noqa: F401

EXPECT = {"knn_cloud": "k − 1"}

locate_photons = make(size_offset=-1)
