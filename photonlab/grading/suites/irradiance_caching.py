"""Lesson 08, irradiance caching (Ward, Rubinstein and Clear 1988): the weight of a record,
the interpolation between records, and a cache filled with your interpolation.

Every check is exact (tolerances far above round-off) or a deterministic property of the
cache, so no comparison is statistical: the test data avoid the borderline cases (a weight
within round-off of 1/a, a record within round-off of the in-front plane).
"""

import numpy as np

from .. import render_checks
from ..framework import Fail, Suite

SUITE = Suite("08_irradiance_caching")


def _reference():
    import importlib.util

    from ..catalog import find_lesson

    lesson = find_lesson("08_irradiance_caching")
    spec = importlib.util.spec_from_file_location("photonlab_reference_08", lesson.solution)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _unit(v):
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _records(seed, k=60, spread=1.0):
    """Records near the z = 0 plane: tilted normals, some above the plane (in front)."""
    rng = np.random.default_rng(seed)
    z = rng.uniform(0.005, 0.05, k) * rng.choice([-1, 1], k)
    pos = np.column_stack([rng.uniform(0, spread, (k, 2)), z])
    nrm = _unit(np.column_stack([rng.normal(0, 0.15, (k, 2)), np.ones(k)]))
    nrm[: k // 4] = [0.0, 0.0, 1.0]                          # some exactly along the points' normal
    radius = rng.uniform(0.2, 0.5, k)
    irr = rng.uniform(0.5, 2.0, (k, 3))
    return pos, nrm, radius, irr


def _candidates(seed, m, pos, nrm, radius, irr, per_point=24):
    """Each point's own candidate records, as the renderer hands them over (its nearest ones
    from a kd-tree): ``per_point`` of the records, a different choice for every point."""
    rng = np.random.default_rng(seed + 7)
    pick = np.argsort(rng.random((m, len(pos))), axis=1)[:, :per_point]
    return pos[pick], nrm[pick], radius[pick], irr[pick]


def _queries(seed, m=400, spread=1.0):
    rng = np.random.default_rng(seed + 1)
    point = np.column_stack([rng.uniform(0, spread, (m, 2)), np.zeros(m)])
    normal = np.tile([0.0, 0.0, 1.0], (m, 1))
    normal[m // 2:] = _unit(np.column_stack([rng.normal(0, 0.1, (m - m // 2, 2)), np.ones(m - m // 2)]))
    return point, normal


def _weights(point, normal, pos, nrm, radius, sqrt=True, over_r=True):
    d = np.linalg.norm(point[:, None] - pos, axis=2)
    one = 1 - np.clip(_cos(normal, nrm), -1, 1)
    return 1 / ((d / radius if over_r else d) + (np.sqrt(one) if sqrt else one))


def _cos(normal, nrm):
    return np.einsum("mj,mkj->mk", normal, nrm)


def _front(point, normal, pos, nrm):
    """(x − x_i) · (n + n_i) / 2 of every point and candidate: negative where the record is in front."""
    return np.einsum("mkj,mkj->mk", point[:, None] - pos, 0.5 * (nrm + normal[:, None]))


A = 0.3


def _clean(seed):
    """Queries and records with no weight near 1/a and no record near the in-front plane."""
    point, normal = _queries(seed)
    pos, nrm, radius, irr = _candidates(seed, len(point), *_records(seed))
    w = _weights(point, normal, pos, nrm, radius)
    front = _front(point, normal, pos, nrm)
    ok = (np.abs(w * A - 1) > 1e-6).all(axis=1) & (np.abs(front) > 1e-3 * radius).all(axis=1)
    return point[ok], normal[ok], pos[ok], nrm[ok], radius[ok], irr[ok]


# --------------------------------------------------------------------------- weights

@SUITE.test("Ward's weight w_i = 1 / (|x − x_i| / R_i + √(1 − n · n_i)) for every point and its candidates",
            points=3, uses=("ward_weight",))
def weight(student, seed):
    point, normal, pos, nrm, radius, _ = _clean(seed)
    return {"w": student.ward_weight(point, normal, pos, nrm, radius)}


@weight.judge
def _(out, seed, ctx):
    point, normal, pos, nrm, radius, _ = _clean(seed)
    w = out["w"]
    want = _weights(point, normal, pos, nrm, radius)
    if np.allclose(w, want, rtol=1e-9):
        return "Ward's weight for every pair"
    known = [(_weights(point, normal, pos, nrm, radius, sqrt=False),
              "the normal term lacks its square root: w = 1 / (|x − x_i| / R_i + √(1 − n · n_i))"),
             (_weights(point, normal, pos, nrm, radius, over_r=False),
              "the distance is not divided by the record's radius: the distance term is |x − x_i| / R_i, "
              "R_i the harmonic mean distance of the record's gather rays"),
             (_weights(point, normal, pos, nrm, 1 / radius),
              "the distance is multiplied by R_i instead of divided by it: |x − x_i| / R_i"),
             (1 / want, "you returned 1/w, the error term ε_i: the weight is its inverse")]
    for candidate, message in known:
        if candidate is not None and message and candidate.shape == w.shape and np.allclose(w, candidate, rtol=1e-6):
            raise Fail(message)
    i, j = np.unravel_index(np.argmax(np.abs(w - want) / want), want.shape)
    raise Fail(f"the weight of candidate {j} at point {i} is {w[i, j]:.6g} where {want[i, j]:.6g} is expected: "
               f"|x − x_i| = {np.linalg.norm(point[i] - pos[i, j]):.4g}, R_i = {radius[i, j]:.4g}, "
               f"n · n_i = {normal[i] @ nrm[i, j]:.6f}")


# --------------------------------------------------------------------- interpolation

def _interp_why(e, covered, point, normal, pos, nrm, radius, irr, a):
    """Name the mistake from what the interpolation returned, or None."""
    w = _weights(point, normal, pos, nrm, radius)
    front = _front(point, normal, pos, nrm)
    cos = _cos(normal, nrm)
    good = (w > 1 / a) & (front >= 0) & (cos > 0)
    want_cov = good.any(axis=1)

    def mean(mask):
        ww = np.where(mask, w, 0)
        t = ww.sum(axis=1)
        out = np.einsum("mk,mkj->mj", ww, irr)
        c = t > 0
        out[c] /= t[c, None]
        return out, c

    candidates = [
        (mean((front >= 0) & (cos > 0)), "every record in the cache is used, however small its weight: a record is "
                                         "valid only where w_i > 1/a"),
        (mean((w > 1 / a) & (cos > 0)), "records in front of the point are used: leave out record i when "
                                        "(x − x_i) · (n + n_i)/2 < 0, it sees occluders the point may not"),
        (mean((w > 1 / a) & (front <= 0) & (cos > 0)),
         "the in-front test has the wrong sign: a record is left out when (x − x_i) · (n + n_i)/2 < 0 (it lies "
         "in front of the point), kept when it lies behind"),
        (mean((w > a) & (front >= 0) & (cos > 0)), "the validity threshold is w_i > a; it is w_i > 1/a (the "
                                                   "error ε = 1/w must stay below a)"),
    ]
    for (ce, cc), message in candidates:
        if np.array_equal(covered, cc) and np.allclose(e[cc], ce[cc], rtol=1e-6):
            return message
    ww = np.where(good, w, 0)
    if np.array_equal(covered, want_cov) and np.allclose(e, np.einsum("mk,mkj->mj", ww, irr), rtol=1e-6):
        return ("the weighted sum is not normalised: the interpolated irradiance is Σ w_i E_i / Σ w_i over the "
                "valid records")
    return None


@SUITE.test("interpolation: Σ w_i E_i / Σ w_i over the valid records (w_i > 1/a, none in front)", points=4,
            uses=("interpolate_irradiance",))
def interpolate(student, seed):
    point, normal, pos, nrm, radius, irr = _clean(seed)
    e, covered = student.interpolate_irradiance(point, normal, pos, nrm, irr, radius, A)
    return {"E": e, "covered": covered}


@interpolate.judge
def _(out, seed, ctx):
    point, normal, pos, nrm, radius, irr = _clean(seed)
    want_e, want_c = _reference().interpolate_irradiance(point, normal, pos, nrm, irr, radius, A)
    e, c = out["E"], out["covered"]
    if np.array_equal(c, want_c) and np.allclose(e[c], want_e[c], rtol=1e-9) and not e[~c].any():
        return f"the interpolation at {len(point)} points ({int(c.sum())} covered)"
    why = _interp_why(e, c, point, normal, pos, nrm, radius, irr, A)
    if why:
        raise Fail(why)
    if np.array_equal(c, want_c) and np.allclose(e[c], want_e[c], rtol=1e-9):
        raise Fail("where no record is valid the irradiance must be 0 (and covered False)")
    if not np.array_equal(c, want_c):
        i = int(np.flatnonzero(c != want_c)[0])
        raise Fail(f"covered is {bool(c[i])} at point {i} where {bool(want_c[i])} is expected: a point is covered "
                   "when at least one record is valid there (w_i > 1/a, not in front)")
    i = int(np.argmax(np.abs(e - want_e).max(axis=1)))
    raise Fail(f"the interpolated irradiance at point {i} is {e[i].round(6).tolist()} where "
               f"{want_e[i].round(6).tolist()} is expected")


def _tilted_record():
    """A point with one record, tilted 0.2 rad and a little below it, placed so that the
    record is behind the point by the mean of the two normals, (x − x_i) · (n + n_i)/2 > 0,
    but in front of it by the record's normal alone, (x − x_i) · n_i < 0; and its mirror
    image, in front by the mean normal and behind by the record's."""
    a = 0.2
    n_i = np.array([np.sin(a), 0.0, np.cos(a)])
    point = np.zeros((2, 3))
    normal = np.tile([0.0, 0.0, 1.0], (2, 1))
    pos = np.array([[[0.05, 0.0, -0.0075]], [[-0.05, 0.0, 0.0075]]])
    nrm = np.array([[n_i], [n_i]])
    return point, normal, pos, nrm, np.full((2, 1), 0.5), np.full((2, 1, 3), 0.8)


@SUITE.test("the in-front test takes the mean of the two normals, (x − x_i) · (n + n_i) / 2", points=1,
            uses=("interpolate_irradiance",))
def mean_normal(student, seed):
    point, normal, pos, nrm, radius, irr = _tilted_record()
    e, covered = student.interpolate_irradiance(point, normal, pos, nrm, irr, radius, A)
    return {"E": e, "covered": covered}


@mean_normal.judge
def _(out, seed, ctx):
    c = out["covered"]
    if c.tolist() == [True, False]:
        return "the record behind the point serves it, the one in front does not"
    if c.tolist() == [False, True]:
        raise Fail("the in-front test uses the record's normal alone, (x − x_i) · n_i: it is (x − x_i) · (n + n_i)/2, "
                   "the mean of the point's and the record's normals")
    raise Fail(f"covered is {c.tolist()} for a record tilted 0.2 rad behind the point (by (x − x_i) · (n + n_i)/2) "
               "and its mirror image in front of it, where [True, False] is expected")


@SUITE.test("a constant irradiance is reproduced exactly wherever the cache is valid", points=2,
            uses=("interpolate_irradiance",))
def constant(student, seed):
    point, normal, pos, nrm, radius, _ = _clean(seed)
    irr = np.broadcast_to([0.3, 0.6, 0.9], pos.shape).copy()
    e, covered = student.interpolate_irradiance(point, normal, pos, nrm, irr, radius, A)
    return {"E": e, "covered": covered}


@constant.judge
def _(out, seed, ctx):
    e, c = out["E"], out["covered"]
    if not c.any():
        raise Fail("no point is covered: a record is valid where its weight w_i exceeds 1/a")
    if np.allclose(e[c], [0.3, 0.6, 0.9], rtol=1e-9):
        return f"exact at all {int(c.sum())} covered points"
    ratio = e[c, 0] / 0.3
    raise Fail(f"with every record holding the same irradiance the interpolation gives {ratio.min():.3g} to "
               f"{ratio.max():.3g} times it: a weighted mean Σ w_i E_i / Σ w_i reproduces a constant exactly")


# -------------------------------------------------------------------------- the cache

H_LIGHT = 0.5
SIDE = 2.0


def _field(point):
    """Irradiance of a point light of intensity 1 at height H_LIGHT over the z = 0 floor."""
    r2 = ((point[:, :2] - SIDE / 2) ** 2).sum(axis=1)
    e = H_LIGHT / (H_LIGHT**2 + r2) ** 1.5
    return np.column_stack([e, 0.5 * e, 0.25 * e])


def _fill(interpolate_fn, a, seed, m=2500):
    """Fill the renderer's own cache over the floor, the renderer's loop calling ``interpolate_fn``."""
    from ...render.irradiance_cache import IrradianceCache, cached_irradiance

    rng = np.random.default_rng(seed)
    point = np.column_stack([rng.uniform(0, SIDE, (m, 2)), np.zeros(m)])
    normal = np.tile([0.0, 0.0, 1.0], (m, 1))
    cache = IrradianceCache(a, 0.05, 1.0)
    # The records' R: the distance at which the field changes by its own size, about h.
    e = cached_irradiance(cache, point, normal, lambda p, n: (_field(p), np.full(len(p), H_LIGHT)), rng,
                          min_round=16, interpolate_irradiance=interpolate_fn)
    return e, _field(point), len(cache)


CACHE_A = (0.4, 0.2, 0.1)


@SUITE.test("a cache filled with your interpolation: error within the bound a, more records for smaller a",
            points=3, uses=("interpolate_irradiance",), timeout=20)
def cache(student, seed):
    out = {}
    for a in CACHE_A:
        e, truth, n = _fill(student.interpolate_irradiance, a, seed)
        out[f"E{a}"], out[f"n{a}"] = e, np.array(n)
    return out


@cache.judge
def _(out, seed, ctx):
    counts = [int(out[f"n{a}"]) for a in CACHE_A]
    errors = []
    ref = _reference()
    for a in CACHE_A:
        e, truth, n_ref = _fill(ref.interpolate_irradiance, a, seed)
        err = np.abs(out[f"E{a}"][:, 0] / truth[:, 0] - 1)
        ref_err = np.abs(e[:, 0] / truth[:, 0] - 1)
        errors.append((err, ref_err, n_ref))
    if not all(x < y for x, y in zip(counts, counts[1:])):
        raise Fail(f"the cache made {counts[0]}, {counts[1]} and {counts[2]} records for a = "
                   f"{', '.join(map(str, CACHE_A))}: a smaller error bound must make more records (a record is "
                   "valid only where w_i > 1/a)")
    for a, n, (err, ref_err, n_ref) in zip(CACHE_A, counts, errors):
        bound = max(a, 1.5 * np.quantile(ref_err, 0.99))
        if np.quantile(err, 0.99) > bound:
            raise Fail(f"with a = {a} the cache's interpolated irradiance is off by up to "
                       f"{100 * np.quantile(err, 0.99):.0f}% (99th percentile) of the true one; Ward's bound keeps it "
                       f"near a = {100 * a:.0f}% ({n} records; the reference makes {n_ref})")
        if not 0.8 * n_ref <= n <= 1.25 * n_ref:
            raise Fail(f"with a = {a} the cache made {n} records where the reference makes {n_ref}")
    worst = [f"{100 * np.quantile(err, 0.99):.1f}%" for err, _, _ in errors]
    return f"{', '.join(map(str, counts))} records for a = {', '.join(map(str, CACHE_A))}; 99% of errors below {', '.join(worst)}"



# ----------------------------------------------------------------- in the real renderer

render_checks.declare_test(SUITE, "render_cache", "cache",
                           "the Box's indirect light through an irradiance cache with your weights and interpolation, as the reference's",
                           "look at the weights and the rules that make a record valid at a point")


# ------------------------------------------------------------- the whole domain (hidden)

def _domain(seed, m=300, k=80):
    """Records and points at scales 1e-3 to 1e3, normals along every axis sign and tilted
    ways; a quarter of the pairs share one tilted normal exactly (1 − n · n_i may round below
    zero), some points sit on a record."""
    from .. import domain

    rng = np.random.default_rng(seed + 41)
    s = domain.scales(rng, 1)[0] if seed % 2 else 10.0 ** rng.choice([-3.0, 3.0])
    normals = domain.normals(rng, 12)
    tilted = domain.unit(np.array([[0.3, 0.4, 0.866], [-0.57, 0.57, -0.59], [0.1, -0.7, 0.7], [1.0, 1.0, 1.0]]))
    normals = np.concatenate([normals, tilted])
    pos = rng.uniform(0, 1, (k, 3)) * s
    nrm = normals[rng.integers(0, len(normals), k)]
    radius = rng.uniform(0.1, 0.6, k) * s
    irr = rng.uniform(0.2, 2.0, (k, 3))
    point = rng.uniform(0, 1, (m, 3)) * s
    near = rng.integers(0, k, m)
    # Points near a record, with its normal or one close to it: valid records to interpolate.
    point[: m // 2] = pos[near[: m // 2]] + rng.normal(0, 0.05, (m // 2, 3)) * radius[near[: m // 2], None]
    point[:10] = pos[near[:10]]
    normal = domain.unit(nrm[near] + rng.normal(0, 0.05, (m, 3)))
    same = rng.random(m) < 0.5
    normal[same] = nrm[near[same]]
    # Each point's candidates: its own record first, then others (as the kd-tree gives them).
    pick = np.argsort(rng.random((m, k)), axis=1)[:, :24]
    pick[:, 0] = near
    return s, point, normal, pos[pick], nrm[pick], radius[pick], irr[pick]


@SUITE.test("Ward's weight at scales 1e-3 to 1e3, normals along every axis, equal tilted normals", points=1,
            uses=("ward_weight",), visibility="hidden")
def weight_domain(student, seed):
    _, point, normal, pos, nrm, radius, _ = _domain(seed)
    return {"w": student.call_raw("ward_weight", point, normal, pos, nrm, radius)[0]}


@weight_domain.judge
def _(out, seed, ctx):
    s, point, normal, pos, nrm, radius, _ = _domain(seed)
    w = out["w"]
    want = _reference().ward_weight(point, normal, pos, nrm, radius)
    if w.shape != want.shape:
        raise Fail(f"ward_weight returned shape {w.shape}, where (points, records) = {want.shape} is expected")
    nan = np.isnan(w)
    if nan.any():
        i, j = np.argwhere(nan)[0]
        dot = normal[i] @ nrm[i, j]
        if abs(dot - 1) < 1e-12:
            raise Fail(f"NaN where the point's normal equals the record's (n · n_i = {float(dot)!r}): rounding can make "
                       "1 − n · n_i a tiny negative number, and its square root NaN; clip n · n_i to [−1, 1] first")
        raise Fail(f"NaN weights ({int(nan.sum())} of {w.size})")
    # Compare the error terms ε = 1/w: rounding in n · n_i moves √(1 − n · n_i) by up to ~3e-8
    # (the square root of a few ulps), so equal normals may give 1/w = 0 or 1/w = 1e-8.
    with np.errstate(divide="ignore"):
        eps, want_eps = 1 / w, 1 / want
    close = np.abs(eps - want_eps) <= 1e-6 * np.abs(want_eps) + 1e-7
    if close.all():
        return f"right at scale {s:.2g}, equal normals included"
    sq = _weights(point, normal, pos, nrm, radius, over_r=False)
    with np.errstate(divide="ignore", invalid="ignore"):
        dist = np.linalg.norm(point[:, None] - pos, axis=2)
        turn = np.sqrt(np.maximum(0, 1 - np.clip(_cos(normal, nrm), -1, 1)))
        alt = 1 / (dist**2 / radius**2 + turn)
        alt2 = 1 / (dist**2 / radius + turn)
    no_sqrt = _weights(point, normal, pos, nrm, radius, sqrt=False)
    for cand, message in ((no_sqrt, "the normal term lacks its square root: w = 1 / (|x − x_i| / R_i + √(1 − n · n_i))"),
                          (sq, "the distance is not divided by the record's radius R_i (right only for R_i ≈ 1)"),
                          (alt2, "the squared distance |x − x_i|² is divided by R_i: the distance term is "
                                 "|x − x_i| / R_i, not squared"),
                          (alt, "the distance term is squared, (|x − x_i| / R_i)²: Ward's weight uses |x − x_i| / R_i")):
        with np.errstate(divide="ignore"):
            if np.allclose(eps, 1 / cand, rtol=1e-4, atol=1e-6):
                raise Fail(f"at scale {s:.2g}: {message}")
    i, j = np.argwhere(~close)[0]
    raise Fail(f"at scale {s:.2g} the weight of candidate {j} at point {i} is {w[i, j]:.6g} where {want[i, j]:.6g} "
               f"is expected (|x − x_i| = {np.linalg.norm(point[i] - pos[i, j]):.4g}, R_i = {radius[i, j]:.4g}, "
               f"n · n_i = {normal[i] @ nrm[i, j]:.6f})")


@SUITE.test("interpolation at scales 1e-3 to 1e3, normals along every axis, equal tilted normals", points=1,
            uses=("interpolate_irradiance",), visibility="hidden")
def interpolate_domain(student, seed):
    _, point, normal, pos, nrm, radius, irr = _domain(seed)
    e, covered = student.interpolate_irradiance(point, normal, pos, nrm, irr, radius, A)
    return {"E": e, "covered": covered}


@interpolate_domain.judge
def _(out, seed, ctx):
    s, point, normal, pos, nrm, radius, irr = _domain(seed)
    want_e, want_c = _reference().interpolate_irradiance(point, normal, pos, nrm, irr, radius, A)
    e, c = out["E"], out["covered"]
    # Leave out the points where a record sits on the validity thresholds: a rounding there may go either way.
    w = _reference().ward_weight(point, normal, pos, nrm, radius)
    front = _front(point, normal, pos, nrm)
    clear = ((np.abs(w * A - 1) > 1e-6) & ((np.abs(front) > 1e-6 * radius) | (front == 0))).all(axis=1)
    c_ok = c[clear] == want_c[clear]
    if c_ok.all() and np.allclose(e[clear], want_e[clear], rtol=1e-5, atol=1e-12):
        return f"right at scale {s:.2g} ({int(want_c.sum())} of {len(point)} points covered)"
    why = _interp_why(e[clear], c[clear], point[clear], normal[clear], pos[clear], nrm[clear], radius[clear],
                      irr[clear], A)
    if why:
        raise Fail(f"at scale {s:.2g}: {why}")
    i = np.flatnonzero(clear)[int(np.argmin(c_ok))] if not c_ok.all() else \
        np.flatnonzero(clear)[int(np.argmax(np.abs(e[clear] - want_e[clear]).max(axis=1)))]
    raise Fail(f"at scale {s:.2g}, at point {i} you return E = {e[i].round(6).tolist()}, covered = {bool(c[i])}, where "
               f"E = {want_e[i].round(6).tolist()}, covered = {bool(want_c[i])} is expected (records within R_i: "
               f"{int((np.linalg.norm(pos[i] - point[i], axis=1) < radius[i]).sum())})")
