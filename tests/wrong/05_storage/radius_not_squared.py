"""Wrong: max_radius compared with squared distances without squaring it."""
from _tree import make
from photonlab.stages.storage import store_photon  # noqa: F401

EXPECT = {"knn_surface": "farther than max_radius"}

locate_photons = make(radius_squared=False)
