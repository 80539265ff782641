"""Wrong: distances returned instead of squared distances."""
from _tree import make
from photonlab.stages.storage import store_photon  # noqa: F401

EXPECT = {"knn_cloud": "not squared distances"}

locate_photons = make(squared=False)
