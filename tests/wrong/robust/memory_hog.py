"""Lesson 00: normalize asks for 80 GB; cube_points is right."""
import numpy as np


def normalize(v):
    return np.ones(10**10) * v[0, 0]


def cube_points(n, rng):
    return 2.0 * rng.random((n, 3)) - 1.0
