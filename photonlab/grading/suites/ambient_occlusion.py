"""Lesson 09, ambient occlusion: the fraction of cosine-weighted rays that travel a maximum
distance unblocked, against analytic values.

A wall at distance D from a point on the floor blocks the rays whose horizontal component
towards it exceeds c = D / d_max. Cosine-weighted directions project to points uniform on
the unit disk, so the blocked fraction is (arccos c − c √(1 − c²)) / π; directions uniform
over the hemisphere would block (1 − c) / 2 instead, so the test tells the two apart.
"""

import numpy as np

from .. import render_checks
from ..checks import CosCDF, azimuth_hint, direction_pvalue, hemisphere_hint, known_mistake, mean_pvalue
from ..domain import declare_stream_test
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
        return known_mistake(mean, known, 0.01) or (
            f"next to a wall at distance D with max_distance 2D, AO is {mean:.4f} on average where {want:.4f} is "
            f"expected (p = {p:.2g})")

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
        uniform = "the rays are uniform over the hemisphere, not cosine-weighted (density cos θ / π about the normal)"
        return (hemisphere_hint(d, NORMAL, uniform)
                or f"the rays are not cosine-weighted about the normal (chi-square p = {p:.2g})")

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



# ----------------------------------------------------------------- in the real renderer

render_checks.declare_test(SUITE, "render_ao", "ao",
                           "the Box rendered by ambient occlusion with your ambient_occlusion, as the reference's",
                           "look at the ray directions (cosine-weighted about the normal) and the max_distance test")


# ------------------------------------------------------------- the whole domain (hidden)

RAY_COUNTS = (1, 3, 7, 10, 25)
M_EACH = 600


def _domain(seed):
    """Points of sizes 1e-3 to 1e3 facing every axis sign and tilted ways, ray counts other
    than 16; a third fully occluded (AO = 0), a third open (AO = 1), a third under a
    ceiling parallel to the surface at distance c·d_max (AO = c²)."""
    from .. import domain

    rng = np.random.default_rng(seed + 51)
    m = M_EACH * len(RAY_COUNTS)
    scale = domain.scales(rng, m)
    point = rng.uniform(-1, 1, (m, 3)) * scale[:, None]
    normal = domain.normals(rng, m)
    kind = rng.integers(0, 3, m)                   # 0 blocked, 1 open, 2 ceiling
    c = rng.uniform(0.2, 0.95, m)
    max_distance = rng.uniform(0.5, 2.0) * 10.0 ** rng.choice([-2.0, 0.0, 2.0])
    return point, normal, kind, c, max_distance


def _domain_scene(point, normal, kind, c, max_distance, rays=None):
    from scipy.spatial import cKDTree

    tree = cKDTree(point)

    def hit_distance(origin, direction):
        o, d = np.asarray(origin, float), np.asarray(direction, float)
        dist, which = tree.query(o)
        if rays is not None:
            rays.append(np.column_stack([which, d]))
        cos = np.einsum("ij,ij->i", d, normal[which])
        with np.errstate(divide="ignore", invalid="ignore"):
            ceiling = np.where(cos > 0, c[which] * max_distance / cos, np.inf)
        t = np.select([kind[which] == 0, kind[which] == 1], [np.full(len(o), 0.5 * max_distance), np.inf], ceiling)
        return np.where(dist <= 1e-6 * (1 + np.abs(point[which]).max(axis=1)), t, np.inf)

    return hit_distance


@SUITE.test("any point: sizes 1e-3 to 1e3, normals along every axis sign, 1 to 25 rays, occluders that differ from "
            "point to point", points=2, uses=("ambient_occlusion",), stats=2, visibility="hidden", timeout=30)
def ao_domain(student, seed):
    point, normal, kind, c, dmax = _domain(seed)
    rng = np.random.default_rng(seed)
    out = {}
    for g, n_rays in enumerate(RAY_COUNTS):
        sel = slice(g * M_EACH, (g + 1) * M_EACH)
        rays = []
        scene = _domain_scene(point[sel], normal[sel], kind[sel], c[sel], dmax, rays)
        out[f"ao{g}"] = student.ambient_occlusion(point[sel], normal[sel], scene, n_rays, dmax, rng)
        out[f"rays{g}"] = np.concatenate(rays) if rays else np.zeros((0, 4))
    return out


@ao_domain.judge
def _(out, seed, ctx):
    from .. import domain

    point, normal, kind, c, dmax = _domain(seed)
    diffs, local = [], []
    for g, n_rays in enumerate(RAY_COUNTS):
        sel = slice(g * M_EACH, (g + 1) * M_EACH)
        ao, rays = out[f"ao{g}"], out[f"rays{g}"]
        k, nrm = kind[sel], normal[sel]
        if (ao[k == 0] == 1).all() and (ao[k == 1] == 0).all():
            raise Fail("points whose every ray is blocked get AO = 1 and open ones AO = 0: AO is the fraction of rays "
                       "that travel max_distance unblocked, not the fraction that hit something")
        if (ao[k == 0] != 0).any():
            raise Fail(f"with {n_rays} rays, {int((ao[k == 0] != 0).sum())} points that every ray finds blocked within "
                       "max_distance got AO > 0: each point's rays must be counted for that point (rays built with "
                       "np.repeat(point, n_rays, axis=0) are reshaped as (m, n_rays); np.tile mixes the points up)")
        if (ao[k == 1] != 1).any():
            raise Fail(f"with {n_rays} rays, points where nothing occludes got AO < 1: a point's AO comes from its own "
                       "rays only (repeat versus tile?)")
        counts = np.bincount(rays[:, 0].astype(int), minlength=M_EACH) if len(rays) else np.zeros(M_EACH)
        if not (counts == n_rays).all():
            raise Fail(f"with n_rays = {n_rays}, the points cast {int(counts.min())} to {int(counts.max())} rays each: "
                       f"cast exactly n_rays rays per point (not 16, nor ⌊√n⌋² when n is not a square)")
        if not np.allclose(ao * n_rays, np.round(ao * n_rays), atol=1e-9):
            raise Fail(f"with n_rays = {n_rays} AO is not a fraction of the rays, k / n_rays")
        which, d = rays[:, 0].astype(int), rays[:, 1:]
        local.append(domain.local_directions(d, nrm[which], "the AO rays"))
        ceil = k == 2
        diffs.append(ao[ceil] - c[sel][ceil] ** 2)
    local = np.concatenate(local)
    p_dir = direction_pvalue(local, lambda v: np.where(v[:, 2] > 0, v[:, 2] / np.pi, 0.0))
    ctx.require(p_dir, lambda: azimuth_hint(local, CosCDF(lambda z: np.clip(z, 0, 1) ** 2)) or (
        f"the AO rays are not cosine-weighted about each point's normal when normals point along every axis and in "
        f"between (chi-square p = {p_dir:.2g})"), "ao domain directions")
    diffs = np.concatenate(diffs)
    p = mean_pvalue(diffs, 0.0)
    def why_mean():
        ceilings = np.concatenate([c[g * M_EACH:(g + 1) * M_EACH][kind[g * M_EACH:(g + 1) * M_EACH] == 2]
                                   for g in range(len(RAY_COUNTS))])
        # AO = 0 under every ceiling: the mean difference from c² is −mean(c²).
        zero = ("under a ceiling every ray finds it at some distance, and AO comes out 0: a ray is occluded only if it "
                "hits something within max_distance (t < max_distance)")
        return known_mistake(diffs.mean(), [(-(ceilings**2).mean(), zero)], 0.01) or (
            f"under a ceiling at distance c·max_distance, where a fraction c² of cosine-weighted rays escapes, AO is "
            f"{diffs.mean():+.4f} from c² on average (p = {p:.2g})")

    ctx.require(p, why_mean, "ao domain mean")
    return f"exact where fully open or blocked, c² under ceilings (p = {p:.2g}), directions right (p = {p_dir:.2g})"


def _ao_stream(student, rng):
    point, normal = _floor(2, 100)
    return {"ao": student.ambient_occlusion(point, normal, _wall(1.0), 5, D_MAX, rng)}


declare_stream_test(SUITE, "ao_stream", "ambient occlusion: random numbers from the rng it is given",
                    ("ambient_occlusion",), _ao_stream, what="occlusion")
