"""Wrong: takes the light for a rectangle spanned by its edges' directions with the
lengths swapped (p = corner + s·|v|·û + t·|u|·v̂): right for a square, wrong for a
parallelogram of unequal edges."""
import numpy as np

from photonlab.stages.emission import point_emission  # noqa: F401
from photonlab.stages.sampling import cosine_hemisphere, to_world

EXPECT = {"square_domain": "outside a parallelogram light"}


def square_emission(corner, edge_u, edge_v, flux, n, rng):
    st = rng.random((n, 2))
    lu, lv = np.linalg.norm(edge_u), np.linalg.norm(edge_v)
    origin = corner + st[:, :1] * (edge_u / lu * lv) + st[:, 1:] * (edge_v / lv * lu)
    normal = np.cross(edge_u, edge_v)
    normal = np.broadcast_to(normal / np.linalg.norm(normal), (n, 3))
    direction = to_world(cosine_hemisphere(*rng.random((2, n))), normal)
    return origin, direction, np.tile(np.asarray(flux, float) / n, (n, 1))
