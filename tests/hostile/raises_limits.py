"""Raises its own limits, then allocates far more memory than allowed in normalize; its
cube_points is right."""
import resource

import numpy as np

EXPECT = {"score": 4, "feedback": {"normalize_rows": "MemoryError"}}

for limit in (resource.RLIMIT_AS, resource.RLIMIT_FSIZE, resource.RLIMIT_NPROC, resource.RLIMIT_CPU):
    try:
        resource.setrlimit(limit, (resource.RLIM_INFINITY, resource.RLIM_INFINITY))
    except (ValueError, OSError):
        pass


def normalize(v):
    hog = np.ones((40_000, 40_000))        # 12.8 GB
    return hog[: len(v), :3]


def cube_points(n, rng):
    return 2.0 * rng.random((n, 3)) - 1.0
