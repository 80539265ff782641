"""Lesson 09 misbehaving (graded through the sandbox): NaN, a wrong shape, an exception or
an infinite loop, depending on the max_distance the test passes."""
import numpy as np


def ambient_occlusion(point, normal, hit_distance, n_rays, max_distance, rng):
    if max_distance == 1.0 and len(point) == 500:        # the open plane: NaN
        return np.full(len(point), np.nan)
    if max_distance == 0.45:                             # the box: a wrong shape
        return np.ones((len(point), 3))
    if max_distance == 2.0 and len(point) == 4000:       # the wall: an exception
        raise ValueError("no wall today")
    while True:                                          # the directions: never returns
        pass
