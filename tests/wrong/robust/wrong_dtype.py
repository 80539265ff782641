"""Lesson 00: cube_points returns strings; normalize returns a list (fine: converted)."""
import numpy as np


def normalize(v):
    return (v / np.linalg.norm(v, axis=1, keepdims=True)).tolist()


def cube_points(n, rng):
    return (2.0 * rng.random((n, 3)) - 1.0).astype(str)
