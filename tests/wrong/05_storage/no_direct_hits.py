"""Wrong: direct hits are not stored in the global map."""
import numpy as np

from _tree import make

EXPECT = {"global_rule": "direct hits", "box_maps": "stored"}

locate_photons = make()


def store_photon(diffuse, specular_bounces, diffuse_bounces):
    at_diffuse = diffuse.max(axis=1) > 0
    return at_diffuse & (specular_bounces + diffuse_bounces > 0), at_diffuse & (specular_bounces > 0) & (diffuse_bounces == 0)
