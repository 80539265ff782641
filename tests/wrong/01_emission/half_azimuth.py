"""Wrong: the azimuth is φ = π·v, half the circle; cos θ is right. The feedback must name
the azimuth, not say "not cosine-weighted"."""
import numpy as np

from photonlab.stages.emission import point_emission  # noqa: F401
from photonlab.stages.sampling import to_world

EXPECT = {"square_directions": "azimuth φ about it is not uniform"}


def square_emission(corner, edge_u, edge_v, flux, n, rng):
    st = rng.random((n, 2))
    origin = corner + st[:, :1] * edge_u + st[:, 1:] * edge_v
    normal = np.cross(edge_u, edge_v)
    normal = np.broadcast_to(normal / np.linalg.norm(normal), (n, 3))
    u, v = rng.random((2, n))
    phi = np.pi * v
    local = np.stack([np.cos(phi) * np.sqrt(u), np.sin(phi) * np.sqrt(u), np.sqrt(1 - u)], axis=1)
    return origin, to_world(local, normal), np.tile(np.asarray(flux, float) / n, (n, 1))
