"""Wrong: emits about edge_v × edge_u, to the back of the light."""
import numpy as np

from _square_common import square
from photonlab.stages.emission import point_emission  # noqa: F401
from photonlab.stages.sampling import cosine_hemisphere

EXPECT = {"square_directions": "back of the light", "box_square": "land elsewhere"}


def square_emission(corner, edge_u, edge_v, flux, n, rng):
    u, v = rng.random((2, n))
    return square(corner, edge_u, edge_v, flux, n, rng, cosine_hemisphere(u, v), normal=np.cross(edge_v, edge_u))
