"""Inputs over a stage's whole domain, and the checks that a stage draws from its stream.

A test that only ever sees unit-sized scenes, normals along +z and grey surfaces passes
code that squares a distance where it should not, leaves ±z unrotated or reads one colour
channel. The generators here give every test the same spread: lengths from 1e-3 to 1e3,
normals along every axis sign as well as tilted ones, non-rectangular lights, coloured
values per channel.

:func:`declare_stream_test` declares, for a stochastic stage, the test that the random
numbers come from the argument it is given: the same stream gives the same output, another
stream another output.
"""

from __future__ import annotations

import numpy as np

from .framework import Fail

#: The six axis directions, in the order +x, −x, +y, −y, +z, −z.
AXES = np.array([[1.0, 0, 0], [-1.0, 0, 0], [0, 1.0, 0], [0, -1.0, 0], [0, 0, 1.0], [0, 0, -1.0]])
AXIS_NAMES = ("+x", "−x", "+y", "−y", "+z", "−z")


def scales(rng, n, lo=1e-3, hi=1e3):
    """``n`` length scales, log-uniform in [lo, hi]."""
    return 10.0 ** rng.uniform(np.log10(lo), np.log10(hi), n)


def unit(v):
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def normals(rng, n):
    """``n`` unit normals: the first six along the axes (±x, ±y, ±z, exactly), then a third
    of the rest along a random axis sign, the others uniform over the sphere."""
    out = unit(rng.standard_normal((n, 3)))
    k = min(6, n)
    out[:k] = AXES[:k]
    rest = np.arange(k, n)
    on_axis = rest[rng.random(len(rest)) < 1 / 3]
    out[on_axis] = AXES[rng.integers(0, 6, len(on_axis))]
    return out


def frame(normal):
    """A right-handed frame (t, b) of each unit normal, built here (not the student's)."""
    normal = np.atleast_2d(normal)
    helper = np.where(np.abs(normal[:, :1]) < 0.9, [[1.0, 0, 0]], [[0, 1.0, 0]])
    t = unit(np.cross(helper, normal))
    return t, np.cross(normal, t)


def local_directions(direction, normal, rays):
    """Directions in the frame (t, b, n) of each one's own normal, after checking that none
    points below its surface.

    Parameters
    ----------
    direction, normal : ndarray of shape (N, 3)
        Unit directions, and the normal of the point each one leaves.
    rays : str
        What the directions are, in the feedback ("the AO rays").

    Returns
    -------
    ndarray of shape (N, 3)
        ``(d · t, d · b, d · n)`` with :func:`frame`'s t and b.
    """
    cos = np.einsum("ij,ij->i", direction, normal)
    below = cos < -1e-9
    if below.any():
        bad = normal[below]
        names = {AXIS_NAMES[k] for k in range(6) if np.all(np.isclose(bad, AXES[k]), axis=1).any()}
        where = f" (among them normals along {', '.join(sorted(names))})" if names else ""
        raise Fail(f"{100 * below.mean():.1f}% of {rays} point below the surface{where}: rotate the local "
                   "directions into the frame of each point's own normal")
    t, b = frame(normal)
    return np.stack([np.einsum("ij,ij->i", direction, t), np.einsum("ij,ij->i", direction, b), cos], axis=1)


def parallelogram(rng, normal, scale):
    """A parallelogram light facing ``normal``: unequal, non-perpendicular edges of size
    about ``scale`` whose cross product points along ``normal``.

    Returns
    -------
    edge_u, edge_v : ndarray of shape (3,)
    """
    t, b = frame(normal)
    t, b = t[0], b[0]
    a = rng.uniform(0, 2 * np.pi)
    lu, lv = scale * rng.uniform(0.4, 1.0), scale * rng.uniform(1.3, 2.0)
    shear = rng.uniform(0.3, 0.9) * rng.choice([-1, 1])
    u = np.cos(a) * t + np.sin(a) * b
    w = -np.sin(a) * t + np.cos(a) * b
    return lu * u, lv * (w + shear * u) / np.sqrt(1 + shear**2)


def _same_then_different(out, differ, same):
    """Fail with ``differ`` unless calls a and b agree, with ``same`` if call c agrees too.

    ``out`` holds each output of three calls as ``a_<key>``, ``b_<key>``, ``c_<key>``: a and b
    with the same random stream, c with another.
    """
    keys = sorted(k[2:] for k in out if k.startswith("a_"))
    if not all(np.array_equal(out[f"a_{k}"], out[f"b_{k}"], equal_nan=True) for k in keys):
        raise Fail(differ)
    if all(np.array_equal(out[f"a_{k}"], out[f"c_{k}"], equal_nan=True) for k in keys):
        raise Fail(same)


def _declare(suite, name, title, uses, inputs, call, points, visibility, differ, same, passed):
    """Declare the test of three calls ``call(student, arg)``, the args tagged a, b and c by
    ``inputs(seed) -> [(tag, arg)]``, judged by :func:`_same_then_different`; ``passed`` is
    the message of a pass."""

    def collect(student, seed):
        out = {}
        for tag, arg in inputs(seed):
            for k, v in call(student, arg).items():
                out[f"{tag}_{k}"] = v
        return out

    collect.__name__ = name
    test = suite.test(title, points=points, uses=uses, visibility=visibility)(collect)

    @test.judge
    def _(out, seed, ctx):
        _same_then_different(out, differ, same)
        return passed

    return test


def declare_stream_test(suite, name, title, uses, call, *, points=1, visibility="hidden", what="results"):
    """Declare the test that a stochastic function draws from the generator it is given.

    ``call(student, rng) -> dict of arrays`` makes one call. The test makes three: two with
    generators of the same seed, one with another seed. The first two must agree exactly
    (code that draws from ``np.random`` or ``random`` does not), the third must differ.
    """

    def inputs(seed):
        return [(tag, np.random.default_rng(s)) for tag, s in (("a", seed), ("b", seed), ("c", seed + 1))]

    return _declare(
        suite, name, title, uses, inputs, call, points, visibility,
        f"two calls with generators of the same seed gave different {what}: draw every random number "
        "from the rng argument (rng.random(...)), not from np.random or the random module, so that "
        "a run can be repeated",
        f"generators of different seeds gave the same {what}: the random numbers must come from "
        "the rng argument",
        "the same stream gives the same results, another stream other results")


def declare_xi_test(suite, name, title, uses, call, *, points=1, visibility="hidden"):
    """The same for a stage given its uniform numbers ``xi``: ``call(student, xi) -> dict``.

    Calls with the same ``xi`` must agree; ``xi`` and ``1 − xi`` must give other events.
    """

    def inputs(seed):
        xi = np.random.default_rng(seed).random(20_000)
        return [("a", xi), ("b", xi.copy()), ("c", np.nextafter(1.0, 0.0) - xi)]

    return _declare(
        suite, name, title, uses, inputs, call, points, visibility,
        "two calls with the same xi gave different events: the choice must be made with the uniform "
        "numbers xi you are given, not with numbers drawn from np.random or the random module",
        "xi and 1 − xi gave the same events: the choice must depend on the xi you are given",
        "the events follow the xi given")
