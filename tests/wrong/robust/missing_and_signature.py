"""Lesson 00: no cube_points, and normalize with the wrong signature."""
import numpy as np


def normalize(v, axis):
    return v / np.linalg.norm(v, axis=axis, keepdims=True)
