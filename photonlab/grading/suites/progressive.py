"""Lesson 11, progressive photon mapping (Hachisuka, Ogaki and Jensen 2008; Hachisuka and
Jensen 2009): the radius and flux update and the progressive estimate.

The update and the estimate are exact rules, checked against the reference over random
inputs (scales 1e-3 to 1e3 in the hidden test); the convergence test runs the passes on a
plane whose irradiance is known, the grader tracing the photons and finding them, the
student's functions updating and estimating, and compares the bias left after 64 passes
with the analytic answer. Nothing is statistical: the photons come from the seed.
"""

import functools

import numpy as np

from ..framework import Fail, Suite

SUITE = Suite("11_progressive")


def _ref():
    from ...stages.progressive import sppm_radiance, sppm_update

    return sppm_update, sppm_radiance


def _inputs(seed, m=500, scale=1.0, spread=1.0):
    """Points mid-way through the passes: some have seen no photon yet, some find none now."""
    rng = np.random.default_rng(seed)
    radius = scale * rng.uniform(0.2, 1.0, m) * 10.0 ** rng.uniform(-spread, spread, m)
    count = np.floor(rng.uniform(0, 400, m) * 10.0 ** rng.uniform(-2, 0, m)) + rng.uniform(0, 1, m).round(2)
    count[: m // 10] = 0.0
    new_count = rng.integers(0, 60, m).astype(float)
    new_count[m // 10: m // 5] = 0.0
    flux = rng.uniform(0.1, 2.0, (m, 3)) * (count > 0)[:, None] * 10.0 ** rng.uniform(-spread, spread, (m, 1))
    new_flux = rng.uniform(0.0, 0.1, (m, 3)) * new_count[:, None] * 10.0 ** rng.uniform(-spread, spread, (m, 1))
    alpha = float(rng.choice([0.5, 0.6, 0.7, 0.8]))
    return radius, count, flux, new_count, new_flux, alpha


def _ratio(num, den):
    return np.divide(num, den, out=np.ones_like(num), where=den > 0)


def _mistakes(radius, count, flux, new_count, new_flux, alpha):
    """(R', N', τ') of the mistakes students make, each with its feedback."""
    n_a, n_m = count + alpha * new_count, count + new_count
    ratio = _ratio(n_a, n_m)
    r_ok, tau_ok = radius * np.sqrt(ratio), (flux + new_flux) * ratio[:, None]
    before = _ratio(n_a + alpha * new_count, n_a + new_count)
    return [
        ((r_ok, n_m, (flux + alpha * new_flux) * ratio[:, None]),
         "α is applied to the flux instead of the count: N' = N + αM keeps a fraction α of the new photons' "
         "count, and the flux is scaled by the shrinking disk, τ' = (τ + Φ_M) R'²/R²"),
        ((r_ok, n_m, tau_ok), "the count keeps every new photon, N' = N + M: keep only α of them, N' = N + αM"),
        ((radius, n_a, flux + new_flux),
         "the radius never shrinks (R' = R): then the estimate keeps its bias forever; "
         "R' = R √((N + αM)/(N + M))"),
        ((radius * np.sqrt(before), n_a, (flux + new_flux) * before[:, None]),
         "the photons were counted before the update: R'/R uses N, the count before this pass, "
         "√((N + αM)/(N + M)), not the count that already includes αM"),
        ((radius * ratio, n_a, tau_ok),
         "the radius shrinks by (N + αM)/(N + M): that is the ratio of the disks' areas, R'²/R²; "
         "the radius takes its square root"),
        ((r_ok, n_a, flux + new_flux),
         "the flux is not scaled with the disk: τ' = (τ + Φ_M) R'²/R² (the photons outside the smaller "
         "disk no longer count)"),
        ((r_ok, n_a, (flux + new_flux) * np.sqrt(ratio)[:, None]),
         "the flux is scaled by R'/R: it scales with the disk's area, τ' = (τ + Φ_M) R'²/R²"),
    ]


def _judge_update(out, inputs, where):
    radius, count, flux = out["radius"], out["count"], out["flux"]
    want = _ref()[0](*inputs)
    got = (radius, count, flux)

    def same(a, b):
        return all(x.shape == y.shape and np.allclose(x, y, rtol=1e-9, atol=0) for x, y in zip(a, b))

    if same(got, want):
        return True
    for candidate, message in _mistakes(*inputs):
        if same(got, candidate):
            raise Fail(message)
    r, n, *_ = inputs
    names = ("R'", "N'", "τ'")
    for name, g, w in zip(names, got, want):
        bad = ~np.isclose(g, w, rtol=1e-9, atol=0)
        if bad.any():
            i = int(np.argwhere(bad)[0][0])
            raise Fail(f"{name} at point {i}{where} is {np.round(g[i], 9).tolist()} where "
                       f"{np.round(w[i], 9).tolist()} is expected (R = {r[i]:.6g}, N = {n[i]:.6g}, "
                       f"M = {inputs[3][i]:.6g}, α = {inputs[5]})")
    raise Fail("the update differs from N' = N + αM, R' = R √((N + αM)/(N + M)), τ' = (τ + Φ_M) R'²/R²")


@SUITE.test("the update N' = N + αM, R' = R √((N + αM)/(N + M)), τ' = (τ + Φ_M) R'²/R²", points=4,
            uses=("sppm_update",))
def update(student, seed):
    r, n, f, m, phi, alpha = _inputs(seed, spread=0.0)
    r, n, f = student.sppm_update(r, n, f, m, phi, alpha)
    return {"radius": r, "count": n, "flux": f}


@update.judge
def _(out, seed, ctx):
    _judge_update(out, _inputs(seed, spread=0.0), "")
    return "the radius, the count and the flux at 500 points, some with no photon yet"


@SUITE.test("a point no photon has reached (N + M = 0) keeps its radius; its first photons shrink it by √α",
            points=1, uses=("sppm_update",))
def first_pass(student, seed):
    r = np.array([1.0, 2.0, 0.5])
    zero = np.zeros(3)
    out = student.call_raw("sppm_update", r, zero, np.zeros((3, 3)), np.array([0.0, 4.0, 10.0]),
                           np.array([[0.0] * 3, [1.0, 2.0, 3.0], [5.0, 5.0, 5.0]]), 0.7)
    return {"radius": out[0], "count": out[1], "flux": out[2]}


@first_pass.judge
def _(out, seed, ctx):
    r, n, f = out["radius"], out["count"], out["flux"]
    if r.shape != (3,) or n.shape != (3,) or f.shape != (3, 3):
        raise Fail(f"sppm_update returned shapes {r.shape}, {n.shape}, {f.shape} for 3 points; "
                   "(3,), (3,) and (3, 3) are expected")
    if not np.isfinite(r[0]) or not np.isfinite(f[0]).all():
        raise Fail("a point that has no photon yet and finds none (N = M = 0) gets NaN: (N + αM)/(N + M) is 0/0 "
                   "there; keep its radius (the ratio is 1)")
    if not np.isclose(r[0], 1.0, rtol=1e-12):
        raise Fail(f"a point with N = M = 0 ends with radius {r[0]:.6g} instead of keeping its radius 1")
    want = np.sqrt(0.7) * np.array([2.0, 0.5])
    if not np.allclose(r[1:], want, rtol=1e-9):
        raise Fail(f"the first photons (N = 0, M = 4 and 10, α = 0.7) give radii {r[1:].round(6).tolist()} where "
                   f"R √α = {want.round(6).tolist()} is expected")
    if not np.allclose(n, [0.0, 2.8, 7.0], rtol=1e-9) or not np.allclose(f[1:], 0.7 * np.array(
            [[1.0, 2.0, 3.0], [5.0, 5.0, 5.0]]), rtol=1e-9):
        raise Fail(f"the first photons give N' = {n.round(6).tolist()} and τ' = {f.round(6).tolist()} where "
                   "N' = αM = [0, 2.8, 7] and τ' = α Φ_M are expected")
    return "0/0 avoided, and the first photons shrink the radius by √α"


@SUITE.test("the estimate L = τ / (π R² N_e)", points=2, uses=("sppm_radiance",))
def radiance(student, seed):
    r, _, f, *_ = _inputs(seed, spread=0.0)
    return {"L": student.sppm_radiance(f, r, 12345)}


@radiance.judge
def _(out, seed, ctx):
    r, _, f, *_ = _inputs(seed, spread=0.0)
    L = out["L"]
    want = _ref()[1](f, r, 12345)
    if np.allclose(L, want, rtol=1e-9):
        return "L = τ / (π R² N_e) at 500 points"
    r2 = r[:, None] ** 2
    for candidate, message in (
            (f / (r2 * 12345), "π is missing: the disk's area is π R²"),
            (f / (np.pi * r[:, None] * 12345), "the radius is not squared: the disk's area is π R²"),
            (f / (np.pi * r2), "N_e is missing: τ sums the photons' full flux, so divide by the photons emitted"),
            (f / (np.pi * r2 * 12345) / np.pi, "the BRDF is applied twice: τ already holds ρ/π")):
        if np.allclose(L, candidate, rtol=1e-6):
            raise Fail(message)
    i = int(np.argmax(np.abs(L - want).max(axis=1)))
    raise Fail(f"L at point {i} is {L[i].round(9).tolist()} where {want[i].round(9).tolist()} is expected "
               f"(τ = {f[i].round(6).tolist()}, R = {r[i]:.6g}, N_e = 12345)")


# --------------------------------------------------------------------- the analytic plane

CURVE = 4.0        # E(x) ∝ 1 + a x² over the square [-1, 1]²
PASSES = 64
PHOTONS = 1500
POINTS = 150
RADIUS0 = 0.25
ALBEDO = np.array([0.8, 0.5, 0.2])


def _plane_photons(rng, n):
    """n photons on [-1, 1]², with density ∝ 1 + a x² (by rejection)."""
    out, have = [], 0
    while have < n:
        p = rng.uniform(-1, 1, (2 * n, 2))
        p = p[rng.random(2 * n) * (1 + CURVE) < 1 + CURVE * p[:, 0] ** 2]
        out.append(p)
        have += len(p)
    return np.concatenate(out)[:n]


def _plane_truth(point):
    """L = ρ/π E with E the photons' density times their full flux 1: ρ/π (1 + a x²)/(4 + 4a/3)."""
    return ALBEDO / np.pi * ((1 + CURVE * point[:, :1] ** 2) / (4 + 4 * CURVE / 3))


def _plane(update, radiance_fn, seed):
    """The passes over the plane with these functions: the estimate after 4 and after 64."""
    from scipy.spatial import cKDTree

    rng = np.random.default_rng(seed + 11)
    point = rng.uniform(-0.5, 0.5, (POINTS, 2))
    radius, count, flux = np.full(POINTS, RADIUS0), np.zeros(POINTS), np.zeros((POINTS, 3))
    out = {}
    for k in range(1, PASSES + 1):
        photons = _plane_photons(rng, PHOTONS)
        # Every photon carries the same flux: the count within R is all a point needs.
        m = cKDTree(photons).query_ball_point(point, radius * (1 - 1e-12), return_length=True).astype(float)
        radius, count, flux = update(radius, count, flux, m, m[:, None] * ALBEDO / np.pi, 0.7)
        if k in (4, PASSES):
            out[f"L{k}"] = np.asarray(radiance_fn(flux, radius, k * PHOTONS), dtype=float)
            out[f"R{k}"] = np.asarray(radius, dtype=float)
    return point, out


@functools.lru_cache(maxsize=4)
def _reference_plane(seed):
    return _plane(*_ref(), seed)


def _bias(point, L):
    rel = L / _plane_truth(point) - 1
    return float(rel.mean()), float(np.sqrt((rel**2).mean()))


@SUITE.test("a plane with a known irradiance: after 64 passes the radius has shrunk and the bias is the "
            "reference's", points=3, uses=("sppm_update", "sppm_radiance"), timeout=30)
def plane(student, seed):
    return _plane(student.sppm_update, student.sppm_radiance, seed)[1]


@plane.judge
def _(out, seed, ctx):
    point, want = _reference_plane(seed)
    bias, rms = _bias(point, out[f"L{PASSES}"])
    want_bias, want_rms = _bias(point, want[f"L{PASSES}"])
    shrunk = float(out[f"R{PASSES}"].mean() / RADIUS0)
    about = (f"after {PASSES} passes of {PHOTONS} photons your estimate is off the analytic answer by {100 * bias:+.1f}% "
             f"on average (rms {100 * rms:.1f}%), the reference's by {100 * want_bias:+.1f}% (rms {100 * want_rms:.1f}%)")
    if shrunk > 0.99:
        raise Fail(f"{about}; the radius never shrank (R = {shrunk:.2f} R₀), so the bias of the disk stays")
    if abs(bias - want_bias) > 0.005 or abs(rms - want_rms) > 0.005:
        raise Fail(f"{about}; the radius shrank to {shrunk:.2f} R₀ (the reference's: "
                   f"{want[f'R{PASSES}'].mean() / RADIUS0:.2f} R₀)")
    return f"{about[6:]}; the radius shrank to {shrunk:.2f} R₀"


# ------------------------------------------------------------- the whole domain (hidden)

@SUITE.test("the update at scales 1e-3 to 1e3, counts from 0 to thousands", points=1, uses=("sppm_update",),
            visibility="hidden")
def update_domain(student, seed):
    scale = _domain_scale(seed)
    r, n, f, m, phi, alpha = _inputs(seed + 3, scale=scale, spread=3.0)
    r, n, f = student.sppm_update(r, n, f, m, phi, alpha)
    return {"radius": r, "count": n, "flux": f}


def _domain_scale(seed):
    from .. import domain

    return float(domain.scales(np.random.default_rng(seed + 5), 1)[0])


@update_domain.judge
def _(out, seed, ctx):
    scale = _domain_scale(seed)
    _judge_update(out, _inputs(seed + 3, scale=scale, spread=3.0), f" (scale {scale:.3g})")
    return f"right at scale {scale:.3g}, radii and fluxes over six decades"
