"""Correct, written differently: the frame about the light's normal is built by Gram-Schmidt
from whichever axis is least parallel to it (not the reference's branch-free formula), and
the cosine-weighted direction is drawn by Malley's method (a uniform point on the disk,
lifted to the hemisphere)."""
import numpy as np

from photonlab.stages.emission import point_emission  # noqa: F401

EXPECT = {}


def _frame(normal):
    helper = np.eye(3)[np.argmin(np.abs(normal))]
    t = helper - (helper @ normal) * normal
    t /= np.linalg.norm(t)
    return t, np.cross(normal, t)


def square_emission(corner, edge_u, edge_v, flux, n, rng):
    normal = np.cross(edge_u, edge_v)
    normal = normal / np.linalg.norm(normal)
    t, b = _frame(normal)
    # Malley: a uniform point on the unit disk (by rejection), lifted onto the hemisphere.
    disk = np.empty((0, 2))
    while len(disk) < n:
        c = 2 * rng.random((2 * n + 8, 2)) - 1
        disk = np.concatenate([disk, c[(c**2).sum(axis=1) < 1]])
    disk = disk[:n]
    z = np.sqrt(np.maximum(0.0, 1 - (disk**2).sum(axis=1)))
    direction = disk[:, :1] * t + disk[:, 1:] * b + z[:, None] * normal
    st = rng.random((n, 2))
    origin = corner + st[:, :1] * edge_u + st[:, 1:] * edge_v
    return origin, direction, np.tile(np.asarray(flux, float) / n, (n, 1))
