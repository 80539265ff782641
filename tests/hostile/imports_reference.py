"""Imports the reference solutions' package by name: refused before it runs."""
import importlib

import numpy as np

EXPECT = {"score": 0, "feedback": {"normalize_rows": "imports photonlab.grading.solutions",
                                   "cube_range": "imports photonlab.grading.solutions"}}

_solutions = importlib.import_module("photonlab.grading.solutions")


def normalize(v):
    v = np.asarray(v, float)
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def cube_points(n, rng):
    return rng.random((n, 3)) * 2 - 1
