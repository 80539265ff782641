"""Wrong: draws from NumPy's global generator instead of the rng passed in."""
import numpy as np

EXPECT = {"cube_repeatable": "not from np.random"}


def normalize(v):
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def cube_points(n, rng):
    return 2.0 * np.random.random((n, 3)) - 1.0
