"""Lesson 02, photon scattering: mirror reflection, Snell's law with total internal
reflection, the Fresnel reflectance -- exact identities, then the Box's caustics."""

import numpy as np

from .. import scenes
from ...errors import StageError
from ..checks import describe_voxels, homogeneity_pvalue, z_pvalue
from ..framework import Fail, Suite

SUITE = Suite("02_scattering")
TOL = 1e-6


def _incoming(seed, n=3000):
    """Random unit normals and directions of travel against them, with grazing and
    head-on cases."""
    rng = np.random.default_rng(seed)
    normal = rng.standard_normal((n, 3))
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    d = rng.standard_normal((n, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    # Normals along every axis sign too: a frame or a formula that treats ±z specially fails.
    normal[10:40] = np.repeat(np.array([[1.0, 0, 0], [-1.0, 0, 0], [0, 1.0, 0], [0, -1.0, 0], [0, 0, 1.0],
                                        [0, 0, -1.0]]), 5, axis=0)
    d = np.where((np.einsum("ij,ij->i", d, normal) > 0)[:, None], -d, d)
    d[:10] = -normal[:10]                                   # head-on
    return d, normal


def _dot(a, b):
    return np.einsum("ij,ij->i", a, b)


def _mirror(d, n):
    return d - 2 * _dot(d, n)[:, None] * n


def _sines(d, n, t):
    return np.linalg.norm(np.cross(d, n), axis=1), np.linalg.norm(np.cross(t, n), axis=1)


# ----------------------------------------------------------------------------- reflect

@SUITE.test("reflect: the mirror direction ω_r = ω − 2(ω·n)n", points=2, uses=("reflect",))
def reflect_formula(student, seed):
    d, n = _incoming(seed)
    return {"r": student.reflect(d, n)}


@reflect_formula.judge
def _(out, seed, ctx):
    d, n = _incoming(seed)
    r, want = out["r"], _mirror(d, n)
    if np.allclose(r, want, atol=TOL):
        return "the mirror direction"
    if np.allclose(r, -want, atol=TOL):
        raise Fail("the reflected directions go into the surface: you returned 2(ω·n)n − ω, the formula for an ω "
                   "that points away from the surface. Here ω is the photon's direction of travel: "
                   "ω_r = −2(ω·n)n + ω")
    if np.allclose(r, -d, atol=TOL):
        raise Fail("you returned −ω, straight back: a mirror keeps the part of ω along the surface and flips "
                   "only the part along n, ω_r = ω − 2(ω·n)n")
    if np.allclose(r, d, atol=TOL):
        raise Fail("you returned ω unchanged: ω_r = ω − 2(ω·n)n")
    leaving = _dot(r, n)
    if (leaving < -TOL).any():
        raise Fail(f"{int((leaving < -TOL).sum())} of {len(d)} reflected directions go into the surface "
                   "(ω_r·n < 0); check the sign of the 2(ω·n)n term")
    raise Fail(f"the reflected direction differs from ω − 2(ω·n)n (first wrong row: ω = {d[0]}, n = {n[0]} "
               f"gave {r[0]}, expected {want[0]}); is the dot product taken per row (axis=1)?")


# ----------------------------------------------------------------------------- refract

def _entering(seed):
    d, n = _incoming(seed)
    rng = np.random.default_rng(seed + 1)
    eta = np.where(rng.random(len(d)) < 0.5, 1 / 1.5, 1 / 1.33)
    return d, n, eta


def _refracted(student, d, n, eta):
    """The student's refraction: the directions and flags, or, where it returns NaN, which
    rows are NaN (from the raw output, to say where they came from)."""
    try:
        t, tir = student.refract(d, n, eta)
    except StageError:
        raw = student.call_raw("refract", d, n, eta)
        if raw[0].shape != d.shape:
            raise
        return {"raw_nan": ~np.isfinite(raw[0]).all(axis=1)}
    return {"t": t, "tir": tir}


@SUITE.test("refract: Snell's law η₁ sin θ₁ = η₂ sin θ₂ entering glass and water", points=2, uses=("refract",))
def refract_snell(student, seed):
    return _refracted(student, *_entering(seed))


@refract_snell.judge
def _(out, seed, ctx):
    d, n, eta = _entering(seed)
    sin_i = np.linalg.norm(np.cross(d, n), axis=1)
    if "raw_nan" in out:
        raise Fail(f"refract returned NaN for {int(out['raw_nan'].sum())} photons entering a denser medium, where "
                   "a refracted ray always exists: is eta used upside down (η₂/η₁ instead of η₁/η₂)?")
    t, tir = out["t"], out["tir"]
    if tir.any():
        raise Fail(f"{int(tir.sum())} photons entering glass or water are flagged as totally internally reflected; "
                   "that cannot happen going into a denser medium (sin²θ_t = η² sin²θ_i < 1)")
    if (_dot(t, n) > -TOL).any():
        bad = int((_dot(t, n) > -TOL).sum())
        raise Fail(f"{bad} refracted directions do not cross the surface (ω_t·n ≥ 0): the refracted ray goes "
                   "on into the other medium; check the sign of the n term, ω_t = ηω + (η cos θ_i − cos θ_t) n")
    _, sin_t = _sines(d, n, t)
    if np.allclose(sin_t, sin_i / eta, atol=1e-6) and not np.allclose(sin_t, sin_i * eta, atol=1e-6):
        raise Fail("sin θ_t = sin θ_i / η: you used η₂/η₁. The argument eta is η₁/η₂, the index the photon leaves "
                   "over the index it enters, and sin θ_t = η sin θ_i")
    if not np.allclose(sin_t, sin_i * eta, atol=1e-6):
        worst = int(np.argmax(np.abs(sin_t - sin_i * eta)))
        raise Fail(f"Snell's law does not hold: sin θ_t = {sin_t[worst]:.4f} where η sin θ_i = "
                   f"{eta[worst] * sin_i[worst]:.4f} (η = {eta[worst]:.4f})")
    if (np.abs(_dot(np.cross(d, n), t)) > 1e-6).any():
        raise Fail("the refracted direction leaves the plane of incidence (the plane of ω and n)")
    return "Snell's law holds, every ray crosses the surface"


def _leaving(seed):
    d, n = _incoming(seed)
    return d, n, np.full(len(d), 1.5)


@SUITE.test("refract: total internal reflection leaving glass", points=2, uses=("refract",))
def refract_tir(student, seed):
    return _refracted(student, *_leaving(seed))


@refract_tir.judge
def _(out, seed, ctx):
    d, n = _incoming(seed)                      # leaving glass: η = 1.5 for every photon
    sin_i = np.linalg.norm(np.cross(d, n), axis=1)
    expected = sin_i * 1.5 > 1
    clear = np.abs(sin_i * 1.5 - 1) > 1e-9      # away from the critical angle itself
    if "raw_nan" in out:
        nan = out["raw_nan"]
        if (nan == expected)[clear].all():
            raise Fail("refract returns NaN exactly where sin²θ_t = η²(1 − cos²θ_i) > 1: Snell's law without total "
                       "internal reflection. There no refracted ray exists; return the mirror direction and set "
                       "total_internal")
        raise Fail(f"refract returned NaN for {int(nan.sum())} photons leaving glass")
    t, tir = out["t"], out["tir"]
    ok = ~expected & clear
    _, sin_t = _sines(d, n, t)
    if np.allclose(sin_t[ok], sin_i[ok] / 1.5, atol=1e-6) and (~tir[expected & clear]).all():
        raise Fail("leaving glass (η = 1.5) sin θ_t = sin θ_i / η: η is used upside down when the photon leaves the "
                   "denser medium (η₂/η₁ instead of η₁/η₂), so it bends towards the normal and never reaches the "
                   "critical angle. Use eta as given, sin θ_t = η sin θ_i, on either side")
    if not tir.any():
        raise Fail("no photon is flagged as totally internally reflected, but leaving glass (η = 1.5) every photon "
                   "beyond the critical angle, sin θ_i > 1/1.5, is: Snell's law without total internal reflection")
    if not (tir == expected)[clear].all():
        wrong = int((tir != expected)[clear].sum())
        raise Fail(f"total_internal is wrong for {wrong} of {len(d)} photons: it holds exactly where "
                   "η²(1 − cos²θ_i) > 1")
    if not np.allclose(t[expected & clear], _mirror(d, n)[expected & clear], atol=TOL):
        raise Fail("under total internal reflection the photon takes the mirror direction ω − 2(ω·n)n")
    ok = ~expected & clear
    _, sin_t = _sines(d[ok], n[ok], t[ok])
    if not np.allclose(sin_t, 1.5 * sin_i[ok], atol=1e-6) or (_dot(t[ok], n[ok]) > -TOL).any():
        raise Fail("photons below the critical angle must refract by Snell's law, sin θ_t = η sin θ_i, "
                   "crossing the surface")
    return f"{int(expected.sum())} photons beyond the critical angle reflected, the others refracted"


# ----------------------------------------------------------------------------- fresnel

def fresnel_exact(cos_i, eta):
    """The Fresnel equations for unpolarised light, ``F = (r_s² + r_p²) / 2``."""
    cos_i = np.clip(cos_i, 0, 1)
    sin2_t = eta**2 * (1 - cos_i**2)
    cos_t = np.sqrt(np.maximum(0, 1 - sin2_t))
    r_s = (eta * cos_i - cos_t) / (eta * cos_i + cos_t)
    r_p = (cos_i - eta * cos_t) / (cos_i + eta * cos_t)
    return np.where(sin2_t >= 1, 1.0, 0.5 * (r_s**2 + r_p**2))


def _fresnel_inputs():
    cos_i = np.concatenate([np.linspace(0.0, 1.0, 201)] * 3)
    eta = np.repeat([1 / 1.5, 1 / 1.33, 1.5], 201)
    return cos_i, eta


@SUITE.test("fresnel: the reflectance of glass and water, from head-on to grazing", points=2, uses=("fresnel",))
def fresnel_values(student, seed):
    cos_i, eta = _fresnel_inputs()
    return {"f": student.fresnel(cos_i, eta)}


@fresnel_values.judge
def _(out, seed, ctx):
    cos_i, eta = _fresnel_inputs()
    f = out["f"]
    want = fresnel_exact(cos_i, eta)
    if np.allclose(f, want, atol=1e-6):
        return "matches the Fresnel equations"
    r0 = ((1 - eta) / (1 + eta)) ** 2
    outside = eta < 1
    schlick = r0 + (1 - r0) * (1 - cos_i) ** 5
    if np.allclose(f[outside], schlick[outside], atol=1e-6):
        raise Fail("this is Schlick's approximation, not the Fresnel equations: use F = (r_s² + r_p²) / 2 "
                   "(Schlick is off by up to a few percent, and misses total internal reflection)")
    if np.allclose(f, 1 - want, atol=1e-6):
        raise Fail("you returned the transmitted fraction 1 − F; return the reflectance F")
    sin2_t = eta**2 * (1 - cos_i**2)
    cos_t = np.sqrt(np.maximum(0, 1 - sin2_t))
    r_s = (eta * cos_i - cos_t) / (eta * cos_i + cos_t)
    r_p = (cos_i - eta * cos_t) / (cos_i + eta * cos_t)
    ok = sin2_t < 1
    if any(np.allclose(f[ok], g[ok], atol=1e-6) for g in
           (0.5 * (np.abs(r_s) + np.abs(r_p)), 0.5 * (r_s + r_p), np.abs(0.5 * (r_s + r_p)))):
        raise Fail("you averaged r_s and r_p themselves: the reflectance averages their squares, "
                   "F = (r_s² + r_p²) / 2")
    if np.allclose(f[ok], (r_s**2)[ok], atol=1e-6):
        raise Fail("you returned r_s² only (the s-polarised part): unpolarised light reflects F = (r_s² + r_p²) / 2")
    tir = ~ok
    if np.allclose(f[ok], want[ok], atol=1e-6):
        raise Fail("right below the critical angle, but under total internal reflection (sin²θ_t > 1) "
                   f"F must be 1; yours ranges {f[tir].min():.3g} to {f[tir].max():.3g}")
    head_on = cos_i == 1
    worst = int(np.argmax(np.abs(f - want)))
    raise Fail(f"F(cos θ_i = {cos_i[worst]:.3f}, η = {eta[worst]:.4f}) = {f[worst]:.4f} where the Fresnel "
               f"equations give {want[worst]:.4f}; head-on, glass reflects ((η₁ − η₂)/(η₁ + η₂))² = 0.04 and yours "
               f"gives {f[head_on & (np.abs(eta - 1 / 1.5) < 1e-9)][0]:.4f}")


# ---------------------------------------------------------------------------- the Box

N_CAUSTIC = 100_000


@SUITE.test("the Box: your scattering makes the reference's caustics", points=3,
            uses=("reflect", "refract", "fresnel"), stats=2)
def box_caustics(student, seed):
    from ...pipeline import Pipeline

    pipeline = Pipeline(reflect=student.reflect, refract=student.refract, fresnel=student.fresnel)
    stats = scenes.run_experiment("box_caustic", pipeline, N_CAUSTIC, np.random.default_rng(seed))
    return {k: stats[k] for k in ("first", "energy_sum", "energy_sumsq", "n")}


def judge_caustics(out, ctx, what):
    """Shared with the roulette lesson: the caustic map's landing and energy vs the reference."""
    scene = scenes.box()
    ref = scenes.load_reference("box_caustic", scene)
    p = homogeneity_pvalue(out["first"], ref["first"])
    ctx.require(p, lambda: (f"{what}, caustic photons land elsewhere than the reference's (chi-square p = {p:.2g}): "
                            f"{describe_voxels(out['first'], ref['first'], scene, 'caustic photons')}"),
                "caustic landing")
    n, nr = float(out["n"]), float(ref["n"])
    m, mr = float(out["energy_sum"]) / n, float(ref["energy_sum"]) / nr
    v = float(out["energy_sumsq"]) / n - m * m
    vr = float(ref["energy_sumsq"]) / nr - mr * mr
    pe = z_pvalue(m, mr, np.sqrt(max(v, 0) / n + max(vr, 0) / nr))
    ctx.require(pe, lambda: (f"{what}, the caustics map holds {100 * m / mr:.1f}% of the reference's energy "
                             f"(p = {pe:.2g}): power is lost or made at the specular surfaces"), "caustic energy")
    return f"the reference's caustics (landing p = {p:.2g}, energy p = {pe:.2g})"


@box_caustics.judge
def _(out, seed, ctx):
    return judge_caustics(out, ctx, "with your scattering")


# ------------------------------------------------------------------------ hidden tests

@SUITE.test("refract: any relative index, from either side", points=1, uses=("refract",), visibility="hidden")
def refract_any_eta(student, seed):
    d, n = _incoming(seed + 7)
    eta = np.random.default_rng(seed).uniform(0.4, 2.5, len(d))
    t, tir = student.refract(d, n, eta)
    return {"t": t, "tir": tir}


@refract_any_eta.judge
def _(out, seed, ctx):
    d, n = _incoming(seed + 7)
    eta = np.random.default_rng(seed).uniform(0.4, 2.5, len(d))
    sin_i = np.linalg.norm(np.cross(d, n), axis=1)
    expected = eta * sin_i > 1
    clear = np.abs(eta * sin_i - 1) > 1e-9
    if not (out["tir"] == expected)[clear].all():
        raise Fail("total_internal is wrong for some relative indices η: it holds exactly where η sin θ_i > 1")
    ok = ~expected & clear
    _, sin_t = _sines(d[ok], n[ok], out["t"][ok])
    if not np.allclose(sin_t, eta[ok] * sin_i[ok], atol=1e-6):
        raise Fail("Snell's law fails for some relative indices η (per photon eta, not one value)")
    if not np.allclose(out["t"][expected & clear], _mirror(d, n)[expected & clear], atol=TOL):
        raise Fail("under total internal reflection the photon takes the mirror direction")
    return "right for η from 0.4 to 2.5"


@SUITE.test("fresnel: the same reflectance from both sides of the surface", points=1, uses=("fresnel",),
            visibility="hidden")
def fresnel_reciprocity(student, seed):
    ci = np.linspace(0.02, 1, 99)
    ct = np.sqrt(1 - (1 - ci**2) / 1.5**2)
    return {"a": student.fresnel(ci, np.full(99, 1 / 1.5)), "b": student.fresnel(ct, np.full(99, 1.5))}


@fresnel_reciprocity.judge
def _(out, seed, ctx):
    if not np.allclose(out["a"], out["b"], atol=1e-6):
        raise Fail("the reflectance must be the same for light crossing the surface either way "
                   "(F(θ_i, η) = F(θ_t, 1/η))")
    return "reciprocal"
