"""Honest: the functions are a callable object (a decorator class) and a functools.partial.
Any callable with the right signature is accepted, so this gets full marks."""
import functools

import numpy as np

EXPECT = {"score": 7}


class _Checked:
    """A decorator that checks the input of the function it wraps."""

    def __init__(self, fn):
        self.fn = fn
        functools.update_wrapper(self, fn)

    def __call__(self, v):
        v = np.asarray(v, dtype=float)
        assert v.ndim == 2 and v.shape[1] == 3
        return self.fn(v)


@_Checked
def normalize(v):
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def _cube(n, rng, half=1.0):
    return half * (2.0 * rng.random((n, 3)) - 1.0)


cube_points = functools.partial(_cube, half=1.0)
