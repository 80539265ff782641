"""Reference solution of lesson 05: the storage rule and the kd-tree query."""

import numpy as np

from photonlab.stages.storage import store_photon  # noqa: F401


def locate_photons(tree, points, k, max_radius=np.inf):
    """The k nearest photons of each point: the reference tree's own query."""
    return tree.query(points, k, max_radius)
