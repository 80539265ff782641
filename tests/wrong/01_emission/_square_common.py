"""Helpers shared by the wrong square lights (not a submission)."""
import numpy as np

from photonlab.stages.sampling import to_world


def square(corner, edge_u, edge_v, flux, n, rng, local_dirs, normal=None):
    st = rng.random((n, 2))
    origin = corner + st[:, :1] * edge_u + st[:, 1:] * edge_v
    if normal is None:
        normal = np.cross(edge_u, edge_v)
    normal = np.broadcast_to(normal / np.linalg.norm(normal), (n, 3))
    return origin, to_world(local_dirs, normal), np.tile(np.asarray(flux, float) / n, (n, 1))
