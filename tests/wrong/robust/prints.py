"""Lesson 00: prints a lot and returns the wrong points."""
import numpy as np


def normalize(v):
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def cube_points(n, rng):
    for i in range(5000):
        print("debugging line", i)
    return rng.random((n, 3))
