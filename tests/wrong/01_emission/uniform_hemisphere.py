"""Wrong: square light directions uniform in the hemisphere instead of cosine-weighted."""
import numpy as np

from _square_common import square
from photonlab.stages.emission import point_emission  # noqa: F401

EXPECT = {"square_directions": "uniform in the hemisphere, not cosine-weighted", "box_square": "land elsewhere"}


def square_emission(corner, edge_u, edge_v, flux, n, rng):
    u, v = rng.random((2, n))
    z = u
    s = np.sqrt(1 - z * z)
    local = np.stack([np.cos(2 * np.pi * v) * s, np.sin(2 * np.pi * v) * s, z], axis=1)
    return square(corner, edge_u, edge_v, flux, n, rng, local)
