"""Lesson 00, setting up: rows of vectors, and random numbers from the generator passed in."""

import numpy as np

from ..checks import grid_counts, require_uniform
from ..framework import Fail, Suite

SUITE = Suite("00_setup")
N = 60_000


def _vectors(seed):
    rng = np.random.default_rng(seed)
    v = rng.normal(size=(2000, 3)) * 10.0 ** rng.uniform(-3, 3, size=(2000, 1))
    return np.concatenate([np.eye(3) * [2.0, 0.5, 7.0], v])


@SUITE.test("normalize: every row becomes a unit vector in the same direction", points=2, uses=("normalize",))
def normalize_rows(student, seed):
    return {"u": student.normalize(_vectors(seed))}


@normalize_rows.judge
def _(out, seed, ctx):
    v = _vectors(seed)
    u = out["u"]
    length = np.linalg.norm(v, axis=1)
    want = v / length[:, None]
    if np.allclose(u, want, rtol=0, atol=1e-6):
        return "unit rows, directions kept"
    got = np.linalg.norm(u, axis=1)
    if np.allclose(u, v / np.linalg.norm(v, axis=0, keepdims=True), atol=1e-9):
        raise Fail("each row is one vector, but you divided by the length of each column (axis=0); "
                   "use np.linalg.norm(v, axis=1, keepdims=True)")
    if np.allclose(got, 1 / length, rtol=1e-6):
        raise Fail("the lengths come out as 1/|v|: you divided by |v|² instead of |v|")
    if np.allclose(u, v / length.max(), atol=1e-9) or np.allclose(u, v / np.linalg.norm(v), atol=1e-9):
        raise Fail("you divided every row by one number (the length of the whole array); "
                   "divide each row by its own length")
    if not np.allclose(got, 1, atol=1e-6):
        raise Fail(f"the rows are not unit vectors: lengths from {got.min():.3g} to {got.max():.3g}")
    bad = np.einsum("ij,ij->i", u, want) < 1 - 1e-6
    raise Fail(f"{int(bad.sum())} of {len(v)} rows have length 1 but another direction than the input "
               f"(row {int(np.argmax(bad))}: {v[np.argmax(bad)]} -> {u[np.argmax(bad)]})")


@SUITE.test("cube_points: the points fill the cube [-1, 1]³", points=1, uses=("cube_points",))
def cube_range(student, seed):
    return {"p": student.cube_points(N, np.random.default_rng(seed))}


@cube_range.judge
def _(out, seed, ctx):
    p = out["p"]
    lo, hi = p.min(axis=0), p.max(axis=0)
    if (lo < -1).any() or (hi > 1).any():
        raise Fail(f"points outside the cube: coordinates from {lo.min():.3g} to {hi.max():.3g}")
    if (lo >= 0).all():
        raise Fail("every coordinate is in [0, 1): rng.random() is uniform on [0, 1), so use "
                   "2·rng.random() − 1 to cover [−1, 1]")
    # With 60 000 uniform points the chance that an axis stays 1% short of a face is 1e-260.
    if (lo > -0.99).any() or (hi < 0.99).any():
        raise Fail(f"the points do not reach the faces of the cube: per axis from {np.round(lo, 3)} "
                   f"to {np.round(hi, 3)}")
    return "inside [-1, 1]³, reaching every face"


@SUITE.test("cube_points: uniform in the cube", points=2, uses=("cube_points",), stats=1)
def cube_uniform(student, seed):
    return {"p": student.cube_points(N, np.random.default_rng(seed))}


@cube_uniform.judge
def _(out, seed, ctx):
    p = out["p"]
    if (np.abs(p) > 1).any():
        raise Fail("points outside the cube [-1, 1]³ (see the test above)")

    def correlated():
        c = np.corrcoef(p.T)
        if np.abs(c[np.triu_indices(3, 1)]).max() > 0.5:
            return ("x, y and z are strongly correlated (correlations "
                    f"{c[0, 1]:.2f}, {c[0, 2]:.2f}, {c[1, 2]:.2f}): draw three independent numbers "
                    "per point, for example rng.random((n, 3))")
        return None

    p_value = require_uniform(ctx, grid_counts((p.T + 1) / 2, 5), "uniform in the cube",
                              "not uniform in the cube (chi-square p = {p:.2g}): one of {cells} equal cells holds "
                              "{count} points where {expected:.0f} are expected", correlated)
    return f"uniform (chi-square p = {p_value:.2g})"


@SUITE.test("cube_points: repeatable, from the rng it is given", points=1, uses=("cube_points",))
def cube_repeatable(student, seed):
    a = student.cube_points(1000, np.random.default_rng(seed))
    b = student.cube_points(1000, np.random.default_rng(seed))
    c = student.cube_points(1000, np.random.default_rng(seed + 1))
    return {"a": a, "b": b, "c": c}


@cube_repeatable.judge
def _(out, seed, ctx):
    if not np.array_equal(out["a"], out["b"]):
        raise Fail("two calls with generators of the same seed gave different points: draw every random "
                   "number from the rng argument (rng.random), not from np.random or the random module")
    if np.array_equal(out["a"], out["c"]):
        raise Fail("generators of different seeds gave the same points: the points must come from rng")
    return "the same seed gives the same points"
