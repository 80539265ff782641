"""Wrong: points in [0, 1]³ instead of [-1, 1]³."""
import numpy as np

EXPECT = {"cube_range": "2·rng.random() − 1"}


def normalize(v):
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def cube_points(n, rng):
    return rng.random((n, 3))
