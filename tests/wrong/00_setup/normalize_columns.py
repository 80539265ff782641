"""Wrong: normalises the columns (axis=0) instead of the rows."""
import numpy as np

EXPECT = {"normalize_rows": "axis=0"}


def normalize(v):
    return v / np.linalg.norm(v, axis=0, keepdims=True)


def cube_points(n, rng):
    return 2.0 * rng.random((n, 3)) - 1.0
