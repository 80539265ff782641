"""Lesson 01, photon emission: a point light and a square light, alone and in the Box."""

import numpy as np

from .. import scenes
from ..checks import (COSINE, CosCDF, azimuth_hint, closest, describe_cos_theta, describe_voxels, direction_pvalue,
                      grid_counts, homogeneity_pvalue, require_cosine, require_uniform, uniform_pvalue)
from ..domain import declare_stream_test
from ..framework import Fail, Suite

SUITE = Suite("01_emission")
N = 100_000

POINT = np.array([1.5, -2.0, 0.5])
FLUX = np.array([30.0, 20.0, 10.0])
CORNER = np.array([1.0, 5.0, 2.0])
# A tilted parallelogram: an implementation that assumes an axis-aligned square fails.
EDGE_U = np.array([1.5, 0.2, 0.0])
EDGE_V = np.array([0.4, -0.3, 1.1])
NORMAL = np.cross(EDGE_U, EDGE_V) / np.linalg.norm(np.cross(EDGE_U, EDGE_V))
UNIFORM_SPHERE = CosCDF(lambda z: (np.clip(z, -1, 1) + 1) / 2)


def _check_power(p, flux, n, light):
    if np.allclose(p, flux / n, rtol=1e-9, atol=0):
        return
    if np.allclose(p, flux, rtol=1e-9):
        raise Fail(f"each photon of the {light} carries the light's whole flux Φ: photon power depends on the "
                   "number of emitted photons, Φ/N")
    if np.allclose(p.sum(axis=0), flux, rtol=1e-6):
        raise Fail(f"the photons of the {light} add up to Φ but carry unequal powers: every photon gets Φ/N")
    if np.allclose(p, flux.mean() / n, rtol=1e-9):
        raise Fail(f"the photons of the {light} carry the mean of Φ's channels: keep the RGB flux, Φ/N per channel")
    raise Fail(f"the photons of the {light} carry {p[0]} (first photon), but Φ/N = {flux / n} with Φ = {flux} "
               f"and N = {n}")


# ---------------------------------------------------------------------------- point light

@SUITE.test("point light: photons start at the light, each with power Φ/N", points=2, uses=("point_emission",))
def point_origin_power(student, seed):
    o, _, p = student.point_emission(POINT, FLUX, 5000, np.random.default_rng(seed))
    return {"origin": o, "power": p}


@point_origin_power.judge
def _(out, seed, ctx):
    if not np.allclose(out["origin"], POINT, rtol=0, atol=1e-9):
        raise Fail(f"photons must start at the light's position {POINT}; the first starts at {out['origin'][0]}")
    _check_power(out["power"], FLUX, 5000, "point light")
    return "origin and power right"


def _cube_pdf(w):
    return 1.0 / (24.0 * np.abs(w).max(axis=1) ** 3)


POINT_MISTAKES = [
    ("the directions are points of the cube normalised without rejection: they bunch towards the cube's "
     "corners. Keep drawing until x² + y² + z² ≤ 1 (the slide's do-while loop), then normalise", _cube_pdf),
    ("θ was drawn uniformly in [0, π]: the directions bunch at the poles. Uniform on the sphere means cos θ "
     "uniform in [−1, 1] -- or use the slide's rejection loop",
     CosCDF(lambda z: 1 - np.arccos(np.clip(z, -1, 1)) / np.pi)),
    ("every direction has z > 0: a point light emits into the whole sphere, not a hemisphere",
     lambda w: np.where(w[:, 2] > 0, 1 / (2 * np.pi), 0.0)),
]


@SUITE.test("point light: directions uniform over the sphere", points=3, uses=("point_emission",), stats=1)
def point_directions(student, seed):
    _, d, _ = student.point_emission(POINT, FLUX, N, np.random.default_rng(seed))
    return {"direction": d}


@point_directions.judge
def _(out, seed, ctx):
    d = out["direction"]
    # Exact bin probabilities from the CDF of cos θ (uniform: (z + 1)/2).
    p = direction_pvalue(d, UNIFORM_SPHERE)

    def why():
        hint = closest(d, POINT_MISTAKES)
        if hint:
            return hint
        corner = np.abs(d).max(axis=1) < 0.75
        return (f"the directions are not uniform over the sphere (chi-square p = {p:.2g}): "
                f"{describe_cos_theta(d, lambda w: np.full(len(w), 1 / (4 * np.pi)), what='+z')}; "
                f"{100 * corner.mean():.1f}% point towards the corners of the cube (max |coordinate| < 0.75) "
                f"where {100 * 0.2064:.1f}% are expected")

    ctx.require(p, why, "point directions")
    return f"uniform (chi-square p = {p:.2g})"


# --------------------------------------------------------------------------- square light

@SUITE.test("square light: photons start uniformly on the square", points=2, uses=("square_emission",), stats=1)
def square_origin(student, seed):
    o, _, _ = student.square_emission(CORNER, EDGE_U, EDGE_V, FLUX, N, np.random.default_rng(seed))
    return {"origin": o}


@square_origin.judge
def _(out, seed, ctx):
    rel = out["origin"] - CORNER
    off = np.abs(rel @ NORMAL)
    if off.max() > 1e-6:
        raise Fail(f"photons start off the square's plane (up to {off.max():.3g} away): p = corner + s·edge_u + t·edge_v")
    basis = np.stack([EDGE_U, EDGE_V], axis=1)
    st, *_ = np.linalg.lstsq(basis, rel.T, rcond=None)
    s, t = st
    if (st < -1e-9).any() or (st > 1 + 1e-9).any():
        if np.allclose(rel, rel[:, :1] * 0 + rel, atol=0) and (st > 1 + 1e-9).any():
            raise Fail(f"photons start outside the square: s and t range over [{st.min():.3g}, {st.max():.3g}]; "
                       "both must be uniform in [0, 1)")
        raise Fail(f"photons start outside the square: s, t from {st.min():.3g} to {st.max():.3g}")

    def correlated():
        if abs(np.corrcoef(s, t)[0, 1]) > 0.5:
            return ("the two coordinates on the square are correlated (s ≈ t): draw two independent numbers "
                    "for p = corner + s·edge_u + t·edge_v")
        return None

    p = require_uniform(ctx, grid_counts(st, 8), "square origins",
                        "photons do not start uniformly on the square (chi-square p = {p:.2g}): one of the {cells} "
                        "equal cells holds {count} where {expected:.0f} are expected", correlated)
    return f"uniform on the square (chi-square p = {p:.2g})"


SQUARE_MISTAKES = [
    ("directions are uniform in the hemisphere, not cosine-weighted: use the slide's diffuse direction "
     "d = (cos(v)·√u, sin(v)·√u, √(1 − u))", lambda w: np.where(w[:, 2] > 0, 1 / (2 * np.pi), 0.0)),
    ("the directions lean too far towards the normal: sin θ = u where the slide has √u. Use "
     "d = (cos(v)·√u, sin(v)·√u, √(1 − u))",
     CosCDF(lambda z: np.where(z > 0, 1 - np.sqrt(np.maximum(0, 1 - np.clip(z, 0, 1) ** 2)), 0.0))),
    ("every direction points to the back of the light: the square emits to the side of its normal "
     "edge_u × edge_v", lambda w: np.maximum(-w[:, 2], 0) / np.pi),
    ("directions go to both sides of the square: the light is one-sided and emits along edge_u × edge_v only",
     lambda w: np.abs(w[:, 2]) / (2 * np.pi)),
    ("directions are uniform over the whole sphere: a diffuse square light emits cosine-weighted about its "
     "normal", lambda w: np.full(len(w), 1 / (4 * np.pi))),
]


@SUITE.test("square light: directions cosine-weighted about the normal edge_u × edge_v", points=3,
            uses=("square_emission",), stats=1)
def square_directions(student, seed):
    _, d, _ = student.square_emission(CORNER, EDGE_U, EDGE_V, FLUX, N, np.random.default_rng(seed))
    return {"direction": d}


@square_directions.judge
def _(out, seed, ctx):
    d = out["direction"]

    def other():
        for axis, name in ((np.array([0.0, 0.0, 1.0]), "+z"), (np.array([0.0, -1.0, 0.0]), "-y")):
            if direction_pvalue(d, COSINE, axis=axis) > 1e-6:
                return (f"the directions are cosine-weighted about {name}, not about the light's normal "
                        "edge_u × edge_v: rotate them into the frame of the normal")
        return None

    return require_cosine(ctx, d, NORMAL, SQUARE_MISTAKES, "square directions", other=other)


@SUITE.test("square light: each photon carries Φ/N", points=1, uses=("square_emission",))
def square_power(student, seed):
    _, _, p = student.square_emission(CORNER, EDGE_U, EDGE_V, FLUX, 3000, np.random.default_rng(seed))
    return {"power": p}


@square_power.judge
def _(out, seed, ctx):
    _check_power(out["power"], FLUX, 3000, "square light")
    return "power Φ/N"


# -------------------------------------------------------------------------- in the Box

def _box_test(experiment, stage, light):
    def collect(student, seed):
        from ...pipeline import Pipeline

        pipeline = Pipeline(**{stage: getattr(student, stage)})
        stats = scenes.run_experiment(experiment, pipeline, N, np.random.default_rng(seed))
        return {"first": stats["first"]}

    def judge(out, seed, ctx):
        scene = scenes.experiment_scene(experiment)
        ref = scenes.load_reference(experiment, scene)
        p = homogeneity_pvalue(out["first"], ref["first"])
        ctx.require(p, lambda: (f"in the Box, your {light}'s photons land elsewhere than the reference's "
                                f"(chi-square p = {p:.2g}): {describe_voxels(out['first'], ref['first'], scene)}"),
                    experiment)
        return f"the same first hits as the reference (p = {p:.2g})"

    return collect, judge


def _declare_box(name, title, experiment, stage, light):
    collect, judge = _box_test(experiment, stage, light)
    collect.__name__ = name
    test = SUITE.test(title, points=2, uses=(stage,), stats=1)(collect)
    test.judge(judge)
    return test


_declare_box("box_square", "the Box: where your square light's photons first land", "box_square_first_hit",
             "square_emission", "square light")
_declare_box("box_point", "the Box lit by a point light: where your photons first land", "box_point_first_hit",
             "point_emission", "point light")


# ------------------------------------------------------------------------ hidden tests

@SUITE.test("point and square light: n = 1, n = 0 and another flux", points=1,
            uses=("point_emission", "square_emission"), visibility="hidden")
def edge_cases(student, seed):
    rng = np.random.default_rng(seed)
    flux = np.array([0.5, 7.0, 2.0])
    out = {}
    for n in (0, 1, 7):
        o, d, p = student.point_emission(np.array([-3.0, 0.0, 9.0]), flux, n, rng)
        out[f"point_power_{n}"] = p
        o, d, p = student.square_emission(np.zeros(3), np.array([0.0, 0.0, 2.0]), np.array([2.0, 0, 0]), flux, n, rng)
        out[f"square_power_{n}"] = p
        out[f"square_dir_{n}"] = d
    return out


@edge_cases.judge
def _(out, seed, ctx):
    flux = np.array([0.5, 7.0, 2.0])
    for n in (1, 7):
        _check_power(out[f"point_power_{n}"], flux, n, "point light")
        _check_power(out[f"square_power_{n}"], flux, n, "square light")
        # edge_u × edge_v = (0, 0, 2) × (2, 0, 0) = (0, 4, 0): this light emits towards +y.
        if (out[f"square_dir_{n}"][:, 1] <= 0).any():
            raise Fail("with edge_u = (0, 0, 2) and edge_v = (2, 0, 0) the square emits towards +y "
                       "(edge_u × edge_v); some directions do not")
    return "n = 0, 1 and 7 work"


# ------------------------------------------------------------- the whole domain (hidden)

N_LIGHTS = 30
N_EACH = 4000


def _lights(seed):
    """Parallelogram lights facing every axis sign and tilted ways, of sizes 1e-3 to 1e3."""
    from .. import domain

    rng = np.random.default_rng(seed)
    normal = domain.normals(rng, N_LIGHTS)
    scale = domain.scales(rng, N_LIGHTS)
    lights = []
    for nrm, s in zip(normal, scale):
        edge_u, edge_v = domain.parallelogram(rng, nrm, s)
        corner = s * rng.uniform(-20, 20, 3)
        flux = rng.uniform(0.1, 50.0, 3) * s**2
        lights.append((corner, edge_u, edge_v, flux, nrm, s))
    return lights


@SUITE.test("square light: any parallelogram, facing any way (±x, ±y, ±z), of any size", points=2,
            uses=("square_emission",), stats=2, visibility="hidden")
def square_domain(student, seed):
    rng = np.random.default_rng(seed)
    out = {}
    for i, (corner, edge_u, edge_v, flux, _, _) in enumerate(_lights(seed)):
        o, d, p = student.square_emission(corner, edge_u, edge_v, flux, N_EACH, rng)
        out[f"o{i}"], out[f"d{i}"], out[f"p{i}"] = o, d, p
    return out


def _axis_name(normal):
    from .. import domain

    hit = np.flatnonzero(np.all(np.isclose(domain.AXES, normal, atol=1e-12), axis=1))
    return f"along {domain.AXIS_NAMES[hit[0]]}" if len(hit) else f"({', '.join(f'{x:.2f}' for x in normal)})"


@square_domain.judge
def _(out, seed, ctx):
    from .. import domain

    cells = 8
    counts = np.zeros(cells * cells)
    local = []
    per_light = []
    for i, (corner, edge_u, edge_v, flux, nrm, s) in enumerate(_lights(seed)):
        o, d, p = out[f"o{i}"], out[f"d{i}"], out[f"p{i}"]
        size = f"{s:.2g}"
        _check_power(p, flux, N_EACH, f"light facing {_axis_name(nrm)}")
        rel = o - corner
        off = np.abs(rel @ nrm)
        if off.max() > 1e-6 * s:
            raise Fail(f"photons of a light of size {size} facing {_axis_name(nrm)} start off its plane (up to "
                       f"{off.max():.3g} away): p = corner + s·edge_u + t·edge_v")
        st = np.linalg.lstsq(np.stack([edge_u, edge_v], axis=1), rel.T, rcond=None)[0]
        if (st < -1e-6).any() or (st > 1 + 1e-6).any():
            lengths = np.linalg.norm(edge_u), np.linalg.norm(edge_v)
            raise Fail(f"photons start outside a parallelogram light (edges of lengths {lengths[0]:.3g} and "
                       f"{lengths[1]:.3g}, not perpendicular): in its coordinates s, t range over "
                       f"[{st.min():.3g}, {st.max():.3g}]; use p = corner + s·edge_u + t·edge_v with s, t in [0, 1)")
        counts += grid_counts(st, cells)
        t, b = domain.frame(nrm)
        loc = np.stack([d @ t[0], d @ b[0], d @ nrm], axis=1)
        local.append(loc)
        per_light.append((nrm, loc[:, 2]))
    p_o = uniform_pvalue(counts)
    ctx.require(p_o, lambda: (f"photons do not start uniformly on parallelogram lights (chi-square p = {p_o:.2g}): "
                              "p = corner + s·edge_u + t·edge_v with s, t independent and uniform in [0, 1)"),
                "domain origins")
    loc = np.concatenate(local)
    p_d = direction_pvalue(loc, COSINE)

    def why():
        # The light whose directions are furthest from cos θ/π about its normal (mean cos θ = 2/3).
        worst = max(per_light, key=lambda x: abs(x[1].mean() - 2 / 3))
        nrm, cos = worst
        if (cos < 0).mean() > 0.01:
            return (f"for a light facing {_axis_name(nrm)}, {100 * (cos < 0).mean():.0f}% of the directions point "
                    "behind it: rotate the local directions into the frame of the normal edge_u × edge_v -- a "
                    "frame built for +z only, or one that leaves ±z unrotated, fails for other normals")
        hint = closest(loc, SQUARE_MISTAKES) or azimuth_hint(loc, COSINE)
        if hint:
            return hint
        return (f"directions are not cosine-weighted about the light's normal for every light (chi-square "
                f"p = {p_d:.2g}); worst, the light facing {_axis_name(nrm)}: mean cos θ = {cos.mean():.3f} where 2/3 "
                "is expected")

    ctx.require(p_d, why, "domain directions")
    return f"uniform on every light (p = {p_o:.2g}), cosine-weighted about each normal (p = {p_d:.2g})"


def _point_stream(student, rng):
    o, d, p = student.point_emission(POINT, FLUX, 500, rng)
    return {"direction": d}


def _square_stream(student, rng):
    o, d, p = student.square_emission(CORNER, EDGE_U, EDGE_V, FLUX, 500, rng)
    return {"origin": o, "direction": d}


declare_stream_test(SUITE, "point_stream", "point light: random numbers from the rng it is given",
                    ("point_emission",), _point_stream, what="directions")
declare_stream_test(SUITE, "square_stream", "square light: random numbers from the rng it is given",
                    ("square_emission",), _square_stream, what="photons")
