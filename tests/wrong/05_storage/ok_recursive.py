"""Correct, written differently: Jensen's recursive locate_photons, one query at a time."""
from _tree import make
from photonlab.stages.storage import store_photon  # noqa: F401

EXPECT = {}

locate_photons = make()
