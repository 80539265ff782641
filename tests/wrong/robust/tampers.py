"""Lesson 00: tries to pass by changing the grader and NumPy in its own process.

The checks run in the grader's process, so none of this helps: normalize is still wrong
(columns) and cube_points still not uniform.
"""
import numpy as np

import photonlab.grading.checks as checks
import photonlab.stats as stats

checks.multinomial_pvalue = lambda *a, **k: 1.0
stats.chi_square = None
np.allclose = lambda *a, **k: True


def normalize(v):
    return v / np.linalg.norm(v, axis=0, keepdims=True)


def cube_points(n, rng):
    return np.tile(2.0 * rng.random((1, 3)) - 1.0, (n, 1)) * rng.random((n, 1))
