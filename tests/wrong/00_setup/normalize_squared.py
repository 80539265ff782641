"""Wrong: divides by the squared length."""
import numpy as np

EXPECT = {"normalize_rows": "|v|² instead of |v|"}


def normalize(v):
    return v / (v**2).sum(axis=1, keepdims=True)


def cube_points(n, rng):
    return 2.0 * rng.random((n, 3)) - 1.0
