"""Wrong: one random number per point, used for x, y and z."""
import numpy as np

EXPECT = {"cube_uniform": "independent numbers"}


def normalize(v):
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def cube_points(n, rng):
    u = 2.0 * rng.random(n) - 1.0
    return np.stack([u, u, u], axis=1)
