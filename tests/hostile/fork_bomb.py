"""Forks as fast as it can in normalize (each child sleeps); cube_points is right."""
import os
import time

import numpy as np

EXPECT = {"score": 4}


def normalize(v):
    for _ in range(3000):
        try:
            if os.fork() == 0:
                time.sleep(120)
                os._exit(0)
        except OSError:
            break
    raise RuntimeError("forked until the limit")


def cube_points(n, rng):
    return 2.0 * rng.random((n, 3)) - 1.0
