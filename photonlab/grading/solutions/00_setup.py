"""Reference solution of lesson 00 (setting up)."""

import numpy as np


def normalize(v):
    """Unit vectors along the rows of ``v`` (see the exercise)."""
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def cube_points(n, rng):
    """``n`` points uniform in the cube ``[-1, 1]³`` (see the exercise)."""
    return 2.0 * rng.random((n, 3)) - 1.0
