"""Lesson 10, the two passes together: your stages of lessons 01–05 trace the Box, and the
reference renderer turns your photon maps into an image.

Graded against the reference: where the global and caustic photons are stored, how often
each photon is stored and the energy stored (two-sample tests against the stored reference
statistics, as in lessons 01–05), and the mean indirect term of a small rendering of the Box from your
maps against the spread of the same rendering from the reference's maps (a t-test against
``RENDERS`` stored renderings, so the stored sample's own noise is accounted for).

When something differs, each earlier lesson's stages are also plugged in *alone* into the
reference pipeline, and the feedback names the lessons whose stages alone already change
the Box.
"""

from __future__ import annotations

import numpy as np

from .. import render_checks, scenes
from ..checks import describe_voxels, homogeneity_pvalue, z_pvalue
from ..framework import Fail, Suite

SUITE = Suite("10_two_passes")

#: Which exercise function is which pipeline stage, by the lesson that teaches it.
GROUPS = {
    "01_emission": {"point_emission": "point_emission", "square_emission": "square_emission"},
    "02_scattering": {"reflect": "reflect", "refract": "refract", "fresnel": "fresnel"},
    "03_roulette": {"russian_roulette": "roulette"},
    "04_brdf": {"sample_brdf": "brdf"},
    "05_storage": {"store_photon": "storage"},
}
ALL = tuple(f for g in GROUPS.values() for f in g)
N_PHOTONS = 80_000
N_ALONE = 30_000

#: The small rendering: photons and settings, the same for the reference's stored renders.
RENDER_PHOTONS = (20_000, 5_000)
RENDER = dict(quality="draft", width=24, height=24, workers=1, cache_min_pixels=0)
#: Stored renderings. The test reads a student's number against their mean and spread (a
#: t-test that allows for the sample's own noise on average), but one stored sample's
#: standard deviation is itself off by about 1 / √(2n), and the false failures follow it:
#: at the test's level (t near 3.9), a spread 10 % narrow fails a correct student about
#: twice as often. With 40, a regeneration (12-22) came out 20 % narrow, and 4.2 % of the
#: reference's own runs scored p < 1 % (120 seeds, KS p 0.006). 400 keep it within 3.5 %.
RENDERS = 400
RENDER_DATA = scenes.DATA.parent / "render_reference.npz"


def _pipeline(student, groups=tuple(GROUPS)):
    from ...pipeline import Pipeline

    stages = {stage: getattr(student, fn) for g in groups for fn, stage in GROUPS[g].items()}
    return Pipeline(**stages)


def _maps_statistics(pipeline, n, rng):
    g = scenes.run_experiment("box_global", pipeline, n, rng)
    c = scenes.run_experiment("box_caustic", pipeline, n, rng)
    return {"first": g["first"], "count": g["count"], "energy_sum": g["energy_sum"],
            "energy_sumsq": g["energy_sumsq"], "n": g["n"], "caustic": c["first"],
            "caustic_energy_sum": c["energy_sum"], "caustic_energy_sumsq": c["energy_sumsq"]}


def render_box(pipeline, seed):
    """Trace the Box's maps with ``pipeline`` and render it small.

    Returns
    -------
    means : ndarray of shape (5,)
        Mean luminance of the image and of the direct, specular, caustics and indirect terms.
    indirect : ndarray of shape (height, width)
        The luminance of the indirect term, pixel by pixel.
    """
    from ...render.renderer import TERMS, render, settings_for
    from ...tracer import trace_photons

    scene = scenes.box()
    ss = np.random.SeedSequence(seed).spawn(2)
    maps = trace_photons(scene, *RENDER_PHOTONS, rng=np.random.default_rng(ss[0]), pipeline=pipeline)
    settings = settings_for(**RENDER, seed=int(ss[1].generate_state(1)[0]))
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        result = render(scene, settings, maps=maps)
    lum = scenes.LUMINANCE
    terms = [float((result.terms[t] @ lum).mean()) if t in result.terms else 0.0 for t in TERMS]
    indirect = result.terms["indirect"] @ lum if "indirect" in result.terms else np.zeros(result.image.shape[:2])
    return np.array([float((result.image @ lum).mean()), *terms]), indirect


def image_scores(reference, image):
    """PSNR (dB) and SSIM of ``image`` against ``reference`` (scikit-image's metrics).

    Parameters
    ----------
    reference, image : ndarray of shape (h, w)
        Luminance; the data range is the reference's maximum.
    """
    from skimage.metrics import peak_signal_noise_ratio, structural_similarity

    rng = float(reference.max()) or 1.0
    image = np.nan_to_num(np.asarray(image, float), nan=0.0, posinf=rng, neginf=0.0)
    with np.errstate(divide="ignore"):
        psnr = peak_signal_noise_ratio(reference, image, data_range=rng)
    ssim = structural_similarity(reference, image, data_range=rng, win_size=7)
    return float(psnr), float(ssim)


def _render_key():
    # v2: the mean indirect image and the reference's own image scores are stored too.
    return f"{scenes.fingerprint(scenes.box())}/{RENDER_PHOTONS}/{sorted(RENDER.items())}/v2"


def generate_render_reference(runs=RENDERS, seed=20240602, progress=print):
    """The reference's small renderings of the Box, ``runs`` seeds: the data of the render test."""
    import time

    from ...pipeline import Pipeline

    t0 = time.perf_counter()
    runs = [render_box(Pipeline(), [seed, i]) for i in range(runs)]
    means = np.array([m for m, _ in runs])
    images = np.array([img for _, img in runs])
    indirect = images.mean(axis=0)
    # How far one reference rendering is from the mean of the others: the scale on which a
    # student's image scores are read.
    loo = np.array([image_scores((images.sum(axis=0) - img) / (len(images) - 1), img) for img in images])
    progress(f"render reference: {len(runs)} renderings in {time.perf_counter() - t0:.1f} s")
    return {"means": means, "indirect": indirect, "scores": loo, "key": np.array(_render_key())}


def load_render_reference():
    return render_checks.load_renderings(RENDER_DATA, _render_key(), ("means", "indirect", "scores"),
                                         "the render reference data")


# ------------------------------------------------------------------- the photon maps

def _energy_p(out, ref, prefix=""):
    n, nr = float(out["n"]), float(ref["n"])
    m, mr = float(out[f"{prefix}energy_sum"]) / n, float(ref["energy_sum"]) / nr
    v = float(out[f"{prefix}energy_sumsq"]) / n - m * m
    vr = float(ref["energy_sumsq"]) / nr - mr * mr
    return z_pvalue(m, mr, np.sqrt(max(v, 0) / n + max(vr, 0) / nr)), (m / mr if mr else np.inf)


def _suspects(out, ref, ref_c):
    """The earlier lessons whose stages alone already change the Box (a diagnosis, no level)."""
    bad = []
    for g in GROUPS:
        alone = {k[len(g) + 1:]: v for k, v in out.items() if k.startswith(g + "/")}
        if not alone:
            continue
        ps = [homogeneity_pvalue(alone["first"], ref["first"]), homogeneity_pvalue(alone["count"], ref["count"]),
              _energy_p(alone, ref)[0], homogeneity_pvalue(alone["caustic"], ref_c["first"])]
        if min(ps) < 1e-6:
            bad.append(g)
    if not bad:
        return ("each lesson's stages alone trace the Box as the reference does, so the difference comes from them "
                "together")
    names = ", ".join(f"{g} ({', '.join(GROUPS[g])})" for g in bad)
    return f"the likely culprit: {names} — with only that lesson's stages yours the Box already differs; run its check"


@SUITE.test("the Box traced with all your stages: both photon maps as the reference's", points=6, uses=ALL,
            stats=4, timeout=40)
def photon_maps(student, seed):
    rng = np.random.default_rng(seed)
    out = _maps_statistics(_pipeline(student), N_PHOTONS, rng)
    try:
        for g in GROUPS:
            for k, v in _maps_statistics(_pipeline(student, (g,)), N_ALONE, rng).items():
                out[f"{g}/{k}"] = v
    except Exception:   # noqa: BLE001 - the diagnosis is optional; the full run already worked
        pass
    return out


@photon_maps.judge
def _(out, seed, ctx):
    scene, ref, ref_c = scenes.box_references()
    p = homogeneity_pvalue(out["first"], ref["first"])
    ctx.require(p, lambda: (f"the global map's photons are first stored elsewhere than the reference's (p = {p:.2g}): "
                            f"{describe_voxels(out['first'], ref['first'], scene, 'photons')}; "
                            f"{_suspects(out, ref, ref_c)}"), "global first")
    pc = homogeneity_pvalue(out["count"], ref["count"])

    def why_count():
        k = np.arange(len(out["count"]))
        mine = (out["count"] * k).sum() / out["count"].sum()
        theirs = (ref["count"] * k).sum() / ref["count"].sum()
        return (f"each emitted photon is stored {mine:.2f} times on average where the reference stores {theirs:.2f} "
                f"(p = {pc:.2g}); {_suspects(out, ref, ref_c)}")

    ctx.require(pc, why_count, "global count")
    pe, ratio = _energy_p(out, ref)
    ctx.require(pe, lambda: (f"the global map holds {ratio:.3f} times the reference's energy (p = {pe:.2g}); "
                             f"{_suspects(out, ref, ref_c)}"), "global energy")
    pk = homogeneity_pvalue(out["caustic"], ref_c["first"])
    ctx.require(pk, lambda: (f"the caustics map differs from the reference's (p = {pk:.2g}): "
                             f"{describe_voxels(out['caustic'], ref_c['first'], scene, 'caustic photons')}; "
                             f"{_suspects(out, ref, ref_c)}"), "caustic first")
    return f"both maps as the reference's (p = {p:.2g}, {pc:.2g}, {pe:.2g}, {pk:.2g})"


# ----------------------------------------------------------------------- the render

@SUITE.test("the Box rendered from your photon maps: the indirect light as bright as the reference's", points=4,
            uses=ALL, stats=1, timeout=40)
def rendering(student, seed):
    means, indirect = render_box(_pipeline(student), seed)
    return {"means": means, "indirect": indirect}


@rendering.judge
def _(out, seed, ctx):
    from ...render.renderer import TERMS

    data = load_render_reference()
    ref = data["means"]
    mine = out["means"]
    psnr, ssim = image_scores(data["indirect"], out["indirect"])
    lo_psnr, lo_ssim = data["scores"].min(axis=0)
    images = (f"its indirect image scores PSNR {psnr:.1f} dB and SSIM {ssim:.2f} against the reference's mean "
              f"(one reference rendering scores at least {lo_psnr:.1f} dB and {lo_ssim:.2f})")
    mu, sd = ref.mean(axis=0), ref.std(axis=0, ddof=1)
    # The direct term does not depend on the photon maps, and the caustics and specular
    # terms of so small an image are noisy (13% and 40%): the test is on the indirect term,
    # final gathering from the global map (1.6% from rendering to rendering).
    lit = ref[:, 4]
    mine_lit = mine[4]
    score, p = render_checks.t_test(mine_lit, lit)
    p = float(p)

    def why():
        parts = []
        for i, term in enumerate(TERMS, start=1):
            if sd[i] > 0 and abs(mine[i] - mu[i]) > 4 * sd[i]:
                parts.append(f"the {term} term is {mine[i] / mu[i]:.2f} times the reference's")
        hint = {"indirect": "the global map carries the wrong power (lessons 03 and 04: the power scale of roulette "
                            "and the BRDF; lesson 01: Φ/N)",
                "caustics": "the caustics map is wrong (lesson 02: reflection, refraction, Fresnel; lesson 05: the "
                            "caustic rule)",
                "specular": "what the mirror and the glass show is wrong (the photon maps seen through them)"}
        named = [hint[t] for t in ("indirect", "caustics", "specular")
                 if sd[TERMS.index(t) + 1] > 0 and abs(mine[TERMS.index(t) + 1] - mu[TERMS.index(t) + 1])
                 > 4 * sd[TERMS.index(t) + 1]]
        detail = "; ".join(parts) if parts else "no single term stands out"
        return (f"the indirect light of the Box rendered from your global map is "
                f"{mine_lit / lit.mean():.3f} times the reference's on average "
                f"(t = {score:.2f}, p = {p:.2g}): {detail}" + (f" — {named[0]}" if named else "")
                + f"; {images}")

    ctx.require(p, why, "render mean")
    return f"as bright as the reference's (indirect light {mine_lit / lit.mean():.3f} times, p = {p:.2g}); {images}"


# ------------------------------------------------------------- the whole domain (hidden)

N_THREE = 60_000


@SUITE.test("the Box lit by three lights -- its square light, a point light and a tilted parallelogram on a wall: "
            "the global map as the reference's", points=2, uses=ALL, stats=3, visibility="hidden", timeout=40)
def three_lights(student, seed):
    rng = np.random.default_rng(seed)
    keys = ("first", "count", "energy_sum", "energy_sumsq", "n")
    g = scenes.run_experiment("box_three_lights_global", _pipeline(student), N_THREE, rng)
    out = {k: g[k] for k in keys}
    try:
        # For the diagnosis: lesson 01's emission alone in the reference pipeline.
        alone = scenes.run_experiment("box_three_lights_global", _pipeline(student, ("01_emission",)), N_ALONE, rng)
        out.update({f"alone/{k}": alone[k] for k in keys})
    except Exception:   # noqa: BLE001 - the diagnosis is optional; the full run already worked
        pass
    return out


def _three_suspect(out, ref):
    """Whether lesson 01's emission alone already changes the three-light Box (no level)."""
    alone = {k[6:]: v for k, v in out.items() if k.startswith("alone/")}
    if not alone:
        return ""
    ps = [homogeneity_pvalue(alone["first"], ref["first"]), _energy_p(alone, ref)[0]]
    if min(ps) < 1e-6:
        return ("; with only lesson 01's emission yours the scene already differs: check point_emission and "
                "square_emission with several lights, any parallelogram, and the power Φ/N of each")
    return ("; with only lesson 01's emission yours this scene is traced as the reference does, so the difference "
            "comes from the later stages (the photon_maps test names which)")


@three_lights.judge
def _(out, seed, ctx):
    scene = scenes.experiment_scene("box_three_lights_global")
    ref = scenes.load_reference("box_three_lights_global", scene)
    p = homogeneity_pvalue(out["first"], ref["first"])
    ctx.require(p, lambda: (f"with three lights (the Box's square light, a point light, and a parallelogram of "
                            f"unequal edges on the left wall facing +x) the photons are first stored elsewhere than "
                            f"the reference's (p = {p:.2g}): {describe_voxels(out['first'], ref['first'], scene)}"
                            f"{_three_suspect(out, ref)}"), "three first")
    pc = homogeneity_pvalue(out["count"], ref["count"])
    ctx.require(pc, lambda: (f"with three lights each photon is stored another number of times than the reference's "
                             f"(p = {pc:.2g}){_three_suspect(out, ref)}"), "three count")
    pe, ratio = _energy_p(out, ref)
    ctx.require(pe, lambda: (f"with three lights the global map holds {ratio:.3f} times the reference's energy "
                             f"(p = {pe:.2g}){_three_suspect(out, ref)}"), "three energy")
    return f"the reference's map with three lights (p = {p:.2g}, {pc:.2g}, {pe:.2g})"
