"""Lesson 00: cube_points returns NaN in every row; normalize is right."""
import numpy as np


def normalize(v):
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def cube_points(n, rng):
    p = 2.0 * rng.random((n, 3)) - 1.0
    p[:, 1] = np.nan
    return p
