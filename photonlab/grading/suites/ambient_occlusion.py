"""Lesson 09, ambient occlusion: the fraction of cosine-weighted rays that travel a maximum
distance unblocked, against analytic values.

A wall at distance D from a point on the floor blocks the rays whose horizontal component
towards it exceeds c = D / d_max. Cosine-weighted directions project to points uniform on
the unit disk, so the blocked fraction is (arccos c − c √(1 − c²)) / π; directions uniform
over the hemisphere would block (1 − c) / 2 instead, so the test tells the two apart.
"""

import numpy as np

from ..checks import direction_pvalue, mean_pvalue
from ..framework import Fail, Suite

SUITE = Suite("09_ambient_occlusion")
N_RAYS = 16


def _floor(seed, m):
    rng = np.random.default_rng(seed)
    point = np.column_stack([rng.uniform(-5, 5, (m, 2)), np.zeros(m)])
    return point, np.tile([0.0, 0.0, 1.0], (m, 1))


def _nothing(origin, direction):
    return np.full(len(origin), np.inf)


@SUITE.test("an open plane: nothing occludes, AO = 1", points=2, uses=("ambient_occlusion",))
def open_plane(student, seed):
    point, normal = _floor(seed, 500)
    return {"ao": student.ambient_occlusion(point, normal, _nothing, N_RAYS, 1.0, np.random.default_rng(seed))}


@open_plane.judge
def _(out, seed, ctx):
    ao = out["ao"]
    if np.all(ao == 1):
        return "AO = 1 everywhere"
    if np.all(ao == 0):
        raise Fail("an open plane gets AO = 0: AO is the fraction of rays that hit nothing (the unoccluded "
                   "fraction), 1 where nothing is near")
    raise Fail(f"an open plane gets AO from {ao.min():.3g} to {ao.max():.3g}; nothing occludes it, so AO = 1")


D_WALL = 1.0
D_MAX = 2.0          # c = 0.5


def _wall(x_wall):
    """Distance along each ray to the wall plane x = x_wall (inf if the ray moves away)."""
    def hit_distance(origin, direction):
        o, d = np.asarray(origin, float), np.asarray(direction, float)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (x_wall - o[:, 0]) / d[:, 0]
        return np.where(t > 0, t, np.inf)

    return hit_distance


def _blocked_cosine(c):
    return (np.arccos(c) - c * np.sqrt(1 - c**2)) / np.pi


@SUITE.test("a wall at distance D, d_max = 2D: AO = 1 − (arccos ½ − ½√¾)/π for cosine-weighted rays",
            points=4, uses=("ambient_occlusion",), stats=1)
def wall(student, seed):
    m = 4000
    point = np.zeros((m, 3))
    normal = np.tile([0.0, 0.0, 1.0], (m, 1))
    return {"ao": student.ambient_occlusion(point, normal, _wall(D_WALL), N_RAYS, D_MAX, np.random.default_rng(seed))}


@wall.judge
def _(out, seed, ctx):
    c = D_WALL / D_MAX
    want = 1 - _blocked_cosine(c)
    ao = out["ao"]
    p = mean_pvalue(ao, want)

    def why():
        mean = ao.mean()
        known = [(1 - (1 - c) / 2, "AO matches directions uniform over the hemisphere, not cosine-weighted: draw "
                                   "d = (cos 2πv √u, sin 2πv √u, √(1 − u)) about the normal"),
                 (0.5, "every ray towards the wall counts as blocked, however far the wall: a ray is occluded only "
                       "if it hits something within max_distance"),
                 (1 - want, "AO counts the rays that hit something: it is the fraction that hit nothing within "
                            "max_distance (1 on an open plane)"),
                 ((1 - c) / 2, "AO counts the blocked rays, and of uniform directions: count the rays that hit "
                               "nothing, and draw them cosine-weighted")]
        for value, message in known:
            if abs(mean - value) < 0.01:
                return message
        return (f"next to a wall at distance D with max_distance 2D, AO is {mean:.4f} on average where "
                f"{want:.4f} is expected (p = {p:.2g})")

    ctx.require(p, why, "wall")
    return f"AO = {ao.mean():.4f} next to the wall, {want:.4f} expected (p = {p:.2g})"


@SUITE.test("in a closed box: max_distance below the nearest wall gives AO = 1, above the diagonal AO = 0",
            points=2, uses=("ambient_occlusion",))
def box(student, seed):
    def hit_distance(origin, direction):
        o, d = np.asarray(origin, float), np.asarray(direction, float)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.maximum((0 - o) / d, (1 - o) / d)          # the exit distance of the unit cube
        return np.nanmin(np.where(np.isfinite(t), t, np.inf), axis=1)

    rng = np.random.default_rng(seed)
    centre = np.tile([0.5, 0.5, 0.0], (300, 1))
    up = np.tile([0.0, 0.0, 1.0], (300, 1))
    anywhere = np.column_stack([rng.uniform(0.05, 0.95, (300, 2)), np.zeros(300)])
    return {"near": student.ambient_occlusion(centre, up, hit_distance, N_RAYS, 0.45, rng),
            "far": student.ambient_occlusion(anywhere, up, hit_distance, N_RAYS, 2.0, rng)}


@box.judge
def _(out, seed, ctx):
    near, far = out["near"], out["far"]
    if np.all(near == 0) and np.all(far == 1):
        raise Fail("AO counts the rays that hit something: it is the fraction that hit nothing within max_distance")
    if not np.all(near == 1):
        raise Fail(f"in the middle of the floor of a unit box with max_distance 0.45 (the walls are 0.5 away) AO is "
                   f"{near.mean():.3f} on average where 1 is expected: occluders farther than max_distance do not "
                   "count")
    if not np.all(far == 0):
        raise Fail(f"in a closed box with max_distance 2 (beyond the diagonal) AO is {far.mean():.3f} on average "
                   "where 0 is expected: every ray hits a wall within max_distance")
    return "1 in the middle of a face with a short max_distance, 0 with a long one"


NORMAL = np.array([-2.0, 1.0, 2.0]) / 3.0


@SUITE.test("ray directions: cosine-weighted about the normal", points=2, uses=("ambient_occlusion",), stats=1)
def directions(student, seed):
    rays = []

    def hit_distance(origin, direction):
        rays.append(np.asarray(direction, float))
        return np.full(len(origin), np.inf)

    m = 2000
    rng = np.random.default_rng(seed)
    point = rng.random((m, 3))
    student.ambient_occlusion(point, np.tile(NORMAL, (m, 1)), hit_distance, N_RAYS, 1.0, rng)
    d = np.concatenate(rays) if rays else np.zeros((0, 3))
    return {"directions": d[:100_000]}


@directions.judge
def _(out, seed, ctx):
    d = out["directions"]
    if len(d) == 0:
        raise Fail("ambient_occlusion never called hit_distance(origin, direction): shoot the rays through it")
    if np.abs(np.linalg.norm(d, axis=1) - 1).max() > 1e-6:
        raise Fail("the directions passed to hit_distance are not unit vectors")
    if (d @ NORMAL < -1e-9).any():
        raise Fail(f"{100 * (d @ NORMAL < 0).mean():.1f}% of the rays point below the surface: they leave in the "
                   "hemisphere about the normal")
    p = direction_pvalue(d, lambda v: np.where(v[:, 2] > 0, v[:, 2] / np.pi, 0.0), NORMAL)

    def why():
        uni = direction_pvalue(d, lambda v: np.where(v[:, 2] > 0, 1 / (2 * np.pi), 0.0), NORMAL)
        if uni > 1e-6:
            return "the rays are uniform over the hemisphere, not cosine-weighted (density cos θ / π about the normal)"
        return f"the rays are not cosine-weighted about the normal (chi-square p = {p:.2g})"

    ctx.require(p, why, "directions")
    return f"cosine-weighted about the normal (p = {p:.2g})"


@SUITE.test("a wall at distance D, d_max = 4D/3, points along the wall", points=1, uses=("ambient_occlusion",),
            stats=1, visibility="hidden")
def wall_far(student, seed):
    m = 3000
    rng = np.random.default_rng(seed)
    point = np.column_stack([np.zeros(m), rng.uniform(-3, 3, (m, 2))])
    point[:, 2] = 0.0
    normal = np.tile([0.0, 0.0, 1.0], (m, 1))
    return {"ao": student.ambient_occlusion(point, normal, _wall(D_WALL), N_RAYS, 4 * D_WALL / 3, rng)}


@wall_far.judge
def _(out, seed, ctx):
    want = 1 - _blocked_cosine(0.75)
    p = mean_pvalue(out["ao"], want)
    ctx.require(p, f"with the wall 3/4 of max_distance away AO is {out['ao'].mean():.4f} where {want:.4f} is expected",
                "wall far")
    return f"AO = {out['ao'].mean():.4f} (p = {p:.2g})"
