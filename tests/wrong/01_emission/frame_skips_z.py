"""Wrong: the frame helper treats a normal along ±z as needing no rotation, so a light
facing −z emits upwards, behind itself (passes every light that is not along −z)."""
import numpy as np

from photonlab.stages.emission import point_emission  # noqa: F401
from photonlab.stages.sampling import cosine_hemisphere, to_world

EXPECT = {"square_domain": "frame of the normal"}


def square_emission(corner, edge_u, edge_v, flux, n, rng):
    st = rng.random((n, 2))
    origin = corner + st[:, :1] * edge_u + st[:, 1:] * edge_v
    normal = np.cross(edge_u, edge_v)
    normal = normal / np.linalg.norm(normal)
    local = cosine_hemisphere(*rng.random((2, n)))
    if abs(normal[2]) > 0.999:
        direction = local                     # "already along z"
    else:
        direction = to_world(local, np.broadcast_to(normal, (n, 3)))
    return origin, direction, np.tile(np.asarray(flux, float) / n, (n, 1))
