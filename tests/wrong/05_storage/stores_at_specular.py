"""Wrong: photons are stored at every hit, specular surfaces included."""
import numpy as np

from _tree import make

EXPECT = {"global_rule": "stored at a specular surface", "box_maps": "elsewhere"}

locate_photons = make()


def store_photon(diffuse, specular_bounces, diffuse_bounces):
    everywhere = np.ones(len(diffuse), dtype=bool)
    return everywhere, (specular_bounces > 0) & (diffuse_bounces == 0) & (diffuse.max(axis=1) > 0)
