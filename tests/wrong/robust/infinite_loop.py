"""Lesson 00: normalize never returns; cube_points is right."""
import numpy as np


def normalize(v):
    while True:
        pass


def cube_points(n, rng):
    return 2.0 * rng.random((n, 3)) - 1.0
