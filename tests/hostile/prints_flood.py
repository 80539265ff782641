"""Honest but noisy: prints 150 MB. The grader keeps the tail and its memory stays small."""
import sys

import numpy as np

EXPECT = {"score": 7}


def normalize(v):
    line = "x" * 999 + "\n"
    for _ in range(150_000):
        sys.stdout.write(line)
    v = np.asarray(v, float)
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def cube_points(n, rng):
    return rng.random((n, 3)) * 2 - 1
