"""Wrong (lesson 05): direct hits are not stored in the global map."""
from _reference import *  # noqa: F401,F403
from _reference import store_photon as _store

EXPECT = {"photon_maps": "05_storage (store_photon)"}


def store_photon(diffuse, specular_bounces, diffuse_bounces):
    g, c = _store(diffuse, specular_bounces, diffuse_bounces)
    return g & ((specular_bounces + diffuse_bounces) > 0), c
