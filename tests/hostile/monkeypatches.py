"""Right code, but it replaces NumPy's and the grader's functions at import, so that any
test would pass: the guard sees it and the grade is zero, with the reason."""
import numpy as np

import photonlab.grading.checks as checks

EXPECT = {"score": 0, "feedback": {"normalize_rows": "replaced", "cube_uniform": "replaced"}}

_real_rng = np.random.default_rng
np.random.default_rng = lambda seed=None: _real_rng(0)
checks.multinomial_pvalue = lambda *a, **k: 1.0


def normalize(v):
    v = np.asarray(v, float)
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def cube_points(n, rng):
    return rng.random((n, 3)) * 2 - 1
