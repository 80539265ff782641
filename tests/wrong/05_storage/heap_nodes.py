"""Wrong: heap node numbers returned instead of photon indices."""
from _tree import make
from photonlab.stages.storage import store_photon  # noqa: F401

EXPECT = {"knn_cloud": "tree.node_photon"}

locate_photons = make(return_nodes=True)
