"""Wrong: assumes the square spans x and z, p = corner + (s·|edge_u|, 0, t·|edge_v|)."""
import numpy as np

from _square_common import square
from photonlab.stages.emission import point_emission  # noqa: F401
from photonlab.stages.sampling import cosine_hemisphere

EXPECT = {"square_origin": "off the square's plane"}


def square_emission(corner, edge_u, edge_v, flux, n, rng):
    o, d, p = square(corner, edge_u, edge_v, flux, n, rng, cosine_hemisphere(*rng.random((2, n))))
    st = rng.random((n, 2))
    o = corner + np.stack([st[:, 0] * np.linalg.norm(edge_u), np.zeros(n), st[:, 1] * np.linalg.norm(edge_v)], axis=1)
    return o, d, p
