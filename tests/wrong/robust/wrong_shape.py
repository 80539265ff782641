"""Lesson 00: cube_points returns (n, 2); normalize returns a flat array."""
import numpy as np


def normalize(v):
    return (v / np.linalg.norm(v, axis=1, keepdims=True)).ravel()


def cube_points(n, rng):
    return 2.0 * rng.random((n, 2)) - 1.0
