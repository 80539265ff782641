"""Lesson 00: normalize raises; cube_points is right."""
import numpy as np


def normalize(v):
    raise ValueError("something went wrong in my code")


def cube_points(n, rng):
    return 2.0 * rng.random((n, 3)) - 1.0
