"""Correct, written differently: rng.uniform, one axis at a time."""
import numpy as np

EXPECT = {}


def normalize(v):
    return v / np.sqrt(np.einsum("ij,ij->i", v, v))[:, None]


def cube_points(n, rng):
    z = rng.uniform(-1, 1, n)
    x = rng.uniform(-1, 1, n)
    y = rng.uniform(-1, 1, n)
    return np.stack([x, y, z], axis=1)
