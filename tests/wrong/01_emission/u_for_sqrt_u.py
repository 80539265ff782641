"""Wrong: u where √u belongs, d = (cos(v)·u, sin(v)·u, √(1 − u²))."""
import numpy as np

from _square_common import square
from photonlab.stages.emission import point_emission  # noqa: F401

EXPECT = {"square_directions": "sin θ = u"}


def square_emission(corner, edge_u, edge_v, flux, n, rng):
    u, v = rng.random((2, n))
    v = 2 * np.pi * v
    local = np.stack([np.cos(v) * u, np.sin(v) * u, np.sqrt(1 - u * u)], axis=1)
    return square(corner, edge_u, edge_v, flux, n, rng, local)
