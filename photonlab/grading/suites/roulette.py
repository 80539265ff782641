"""Lesson 03, Russian roulette: event frequencies, the survivors' power, and the energy
stored in a closed box, Φ/(1 − ρ)."""

import numpy as np

from .. import scenes
from ..checks import bernoulli_hint, bernoulli_pvalue, mean_pvalue, z_pvalue
from ..domain import declare_xi_test
from ..framework import Fail, Suite
from ...stages.color import LUMINANCE

SUITE = Suite("03_roulette")
N = 200_000
ABSORB, REFLECT, TRANSMIT = 0, 1, 2


def _roulette(student, refl, trans, xi, keys=("event", "scale")):
    """The student's roulette on these inputs: the outputs named in ``keys``."""
    event, scale = student.russian_roulette(refl, trans, xi)
    return {k: v for k, v in (("event", event), ("scale", scale)) if k in keys}


def _freq(event, which, mask):
    return float((event[mask] == which).mean()) if mask.any() else float("nan")


def _probability_hint(reflect, prob, others):
    """Which wrong survival probability the reflections follow, if one fits."""
    hint = bernoulli_hint(reflect, others)
    if hint:
        return hint
    lo = prob < np.quantile(prob, 0.2)
    hi = prob > np.quantile(prob, 0.8)
    return (f"photons reflect with the wrong probability: where P_R ≈ {prob[lo].mean():.2f} they reflect "
            f"{100 * reflect[lo].mean():.1f}% of the time, where P_R ≈ {prob[hi].mean():.2f}, "
            f"{100 * reflect[hi].mean():.1f}%")


# ---------------------------------------------------------------------------- grey

def _grey(seed):
    rng = np.random.default_rng(seed)
    r = rng.uniform(0.05, 0.95, N)
    r[:1000] = 0.5                           # the slide's example
    return np.repeat(r[:, None], 3, axis=1), np.zeros((N, 3)), rng.random(N)


@SUITE.test("grey surface: a photon reflects with probability R", points=2, uses=("russian_roulette",), stats=1)
def grey_probability(student, seed):
    return _roulette(student, *_grey(seed), keys=("event",))


@grey_probability.judge
def _(out, seed, ctx):
    refl, _, _ = _grey(seed)
    r = refl[:, 0]
    event = out["event"]
    if (event == TRANSMIT).any():
        raise Fail(f"{int((event == TRANSMIT).sum())} photons were transmitted by an opaque surface (T = 0)")
    if (event == REFLECT).all():
        raise Fail("no photon is absorbed: that is 'the simple way' (reflect every photon with power R·Φ). "
                   "Russian roulette reflects with probability R and absorbs the rest")
    reflect = event == REFLECT
    p = bernoulli_pvalue(reflect, r)
    ctx.require(p, lambda: _probability_hint(reflect, r, [
        ("photons reflect with probability 1 − R: reflect when ξ < R (and absorb otherwise)", 1 - r),
        ("photons reflect with probability 1/2 whatever the reflectance: reflect when ξ < R",
         np.full(len(r), 0.5)),
    ]), "grey frequencies")
    return f"reflects with probability R (p = {p:.2g})"


@SUITE.test("grey surface: a surviving photon keeps its power", points=1, uses=("russian_roulette",))
def grey_power(student, seed):
    return _roulette(student, *_grey(seed))


@grey_power.judge
def _(out, seed, ctx):
    s = out["event"] == REFLECT
    if not s.any():
        raise Fail("no photon survived, so none kept its power")
    scale = out["scale"][s]
    if np.allclose(scale, 1.0, atol=1e-9):
        return "survivors keep their power"
    refl, _, _ = _grey(seed)
    if np.allclose(scale, refl[s], atol=1e-9):
        raise Fail("survivors' power was multiplied by R: with a grey reflectance P_R = R and the survivor keeps "
                   "its power, R/P_R = 1 ('reflect 100 photons of 2 W instead of 200 photons of 1 W')")
    raise Fail(f"survivors of a grey surface must keep their power (power_scale = R/P_R = 1); yours range from "
               f"{scale.min():.3g} to {scale.max():.3g}")


# -------------------------------------------------------------------------- colour

def _colour(seed):
    rng = np.random.default_rng(seed)
    refl = rng.uniform(0.0, 0.9, (N, 3)) * rng.uniform(0.2, 1.0, (N, 1))
    refl[:1000] = [0.63, 0.065, 0.05]        # the Box's red wall
    return refl, np.zeros((N, 3)), rng.random(N)




@SUITE.test("coloured surface: a photon survives with probability P_R = max(R_r, R_g, R_b)", points=2,
            uses=("russian_roulette",), stats=1)
def colour_probability(student, seed):
    return _roulette(student, *_colour(seed), keys=("event",))


@colour_probability.judge
def _(out, seed, ctx):
    refl, _, _ = _colour(seed)
    event = out["event"]
    if (event == TRANSMIT).any():
        raise Fail(f"{int((event == TRANSMIT).sum())} photons were transmitted by an opaque surface (T = 0)")
    reflect = event == REFLECT
    prob = refl.max(axis=1)
    p = bernoulli_pvalue(reflect, prob)
    ctx.require(p, lambda: _probability_hint(reflect, prob, [
        ("photons survive with the mean of the channels, (R_r + R_g + R_b)/3: use the largest channel, "
         "P_R = max(R_r, R_g, R_b), so that no channel's power grows (R_c/P_R ≤ 1)", refl.mean(axis=1)),
        ("photons survive with the red channel's reflectance only: use P_R = max(R_r, R_g, R_b)", refl[:, 0]),
        ("photons survive with the luminance of R: use P_R = max(R_r, R_g, R_b)", refl @ LUMINANCE),
        ("photons survive with probability 1 − max(R): reflect when ξ < P_R", 1 - prob),
    ]), "colour frequencies")
    return f"survives with probability max(R) (p = {p:.2g})"


@SUITE.test("coloured surface: the expected reflected power is R·Φ per channel, with the right variance",
            points=2, uses=("russian_roulette",), stats=2)
def colour_power(student, seed):
    return _roulette(student, *_colour(seed))


@colour_power.judge
def _(out, seed, ctx):
    refl, _, _ = _colour(seed)
    scale = np.where((out["event"] == ABSORB)[:, None], 0.0, out["scale"])
    prob = refl.max(axis=1)
    survived = out["event"] == REFLECT

    def why(kind):
        s = survived & (prob > 0)
        got = scale[s]
        if np.allclose(got, refl[s], atol=1e-9):
            return ("survivors' power was multiplied by R instead of R/P_R: dividing by the probability of "
                    "surviving is what keeps the expectation, E{X} = p·0 + (1 − p)·E{X}/(1 − p)")
        if np.allclose(got, 1.0, atol=1e-9):
            return ("survivors keep all their power, so a coloured surface reflects white light: multiply each "
                    "channel by R_c/P_R")
        ratio = (scale.mean(axis=0) / refl.mean(axis=0))
        return (f"the {kind} of the reflected power is off: on average the survivors carry {np.round(ratio, 3)} "
                "times R·Φ per channel; each channel must be multiplied by R_c/P_R")

    diff = (scale - refl).sum(axis=1)
    p = mean_pvalue(diff, 0.0)
    ctx.require(p, lambda: why("mean"), "colour mean")
    # E[s_c²] = R_c² / P_R for a survivor chosen with P_R and scaled by R_c / P_R.
    with np.errstate(divide="ignore", invalid="ignore"):
        second = np.where(prob[:, None] > 0, refl**2 / prob[:, None], 0.0)
    p2 = mean_pvalue((scale**2 - second).sum(axis=1), 0.0)
    ctx.require(p2, lambda: why("variance"), "colour variance")
    return f"E[power] = R·Φ (p = {p:.2g}), variance as expected (p = {p2:.2g})"


# ----------------------------------------------------------------------------- glass

def _glass(seed):
    rng = np.random.default_rng(seed)
    f = rng.uniform(0.02, 0.98, N)
    refl = np.repeat(f[:, None], 3, axis=1)
    trans = 1 - refl
    # Half the photons hit a partly absorbing surface, R + T < 1.
    half = np.arange(N) >= N // 2
    refl[half] *= 0.5
    trans[half] *= 0.6
    return refl, trans, rng.random(N)


@SUITE.test("glass: reflect with probability R, transmit with T, absorb the rest", points=2,
            uses=("russian_roulette",), stats=2)
def glass_events(student, seed):
    return _roulette(student, *_glass(seed))


@glass_events.judge
def _(out, seed, ctx):
    refl, trans, _ = _glass(seed)
    event = out["event"]
    pr, pt = refl[:, 0], trans[:, 0]
    lossless = np.arange(N) < N // 2
    overlap = ("photons transmit only when ξ < P_T, an interval that overlaps the reflection's ξ < P_R: "
               "transmit when P_R ≤ ξ < P_R + P_T")
    if (event == TRANSMIT).any() and bernoulli_pvalue(event == TRANSMIT, np.maximum(pt - pr, 0)) > 1e-6:
        raise Fail(overlap)
    if (event[lossless] == ABSORB).any():
        raise Fail(f"{int((event[lossless] == ABSORB).sum())} photons were absorbed at glass, where R + T = 1 "
                   "leaves nothing to absorb: transmit when P_R ≤ ξ < P_R + P_T")
    if not (event == TRANSMIT).any():
        raise Fail("no photon was transmitted: transmit when P_R ≤ ξ < P_R + P_T")
    p = bernoulli_pvalue(event == REFLECT, pr)
    ctx.require(p, lambda: _probability_hint(event == REFLECT, pr, []), "glass reflect")
    pt_value = bernoulli_pvalue(event == TRANSMIT, pt)

    def why():
        return (f"photons are transmitted {100 * (event == TRANSMIT).mean():.1f}% of the time where "
                f"{100 * pt.mean():.1f}% is expected (probability P_T)")

    ctx.require(pt_value, why, "glass transmit")
    t = event == TRANSMIT
    if not np.allclose(out["scale"][t], 1.0, atol=1e-9):
        raise Fail("a transmitted photon of a grey surface keeps its power (T/P_T = 1)")
    return f"reflect (p = {p:.2g}) and transmit (p = {pt_value:.2g}) as often as expected"


# -------------------------------------------------------------------------- closed box

ALBEDO = np.array([0.8, 0.5, 0.2])
N_BOX = 20_000


def _closed():
    return scenes.closed_box(ALBEDO)


def expected_second_moment(albedo, p_survive, terms=400):
    """E[S²] of the power stored per unit emitted power in a closed box.

    A photon is stored at every bounce, its power multiplied by a = ρ/P at each survival
    (probability P): S = Σ_{k<K} a^k with P(K > k) = P^k, so E[S²] = Σ_j Σ_k a^(j+k) P^max(j,k).
    """
    a = albedo / p_survive
    j, k = np.meshgrid(np.arange(terms), np.arange(terms), indexing="ij")
    return (a ** (j + k) * p_survive ** np.maximum(j, k)).sum()


@SUITE.test("a closed box: the stored energy is Φ/(1 − ρ), each photon stored 1/(1 − P) times", points=3,
            uses=("russian_roulette",), stats=4)
def closed_box(student, seed):
    from ...pipeline import Pipeline

    scene = _closed()
    # 200 bounces: a correct roulette ends a path sooner with probability 1 − 0.8^200.
    pos, power, photon = scenes.trace_indexed(scene, Pipeline(roulette=student.russian_roulette), N_BOX,
                                              np.random.default_rng(seed), max_bounces=200)
    flux = scene.lights[0].flux
    per = np.stack([np.bincount(photon, weights=power[:, c], minlength=N_BOX) for c in range(3)], axis=1)
    return {"energy": per * N_BOX / flux, "count": np.bincount(photon, minlength=N_BOX)}


@closed_box.judge
def _(out, seed, ctx):
    p_survive = ALBEDO.max()
    count = out["count"].astype(float)
    mean_k, var_k = 1 / (1 - p_survive), p_survive / (1 - p_survive) ** 2
    pk = z_pvalue(count.mean(), mean_k, np.sqrt(var_k / len(count)))
    ctx.require(pk, lambda: (f"each emitted photon was stored {count.mean():.3f} times on average, where a photon "
                             f"that survives with P = max(ρ) = {p_survive} is stored 1/(1 − P) = {mean_k:.3f} times"),
                "closed box count")
    energy = out["energy"]
    for c, name in enumerate("RGB"):
        rho = ALBEDO[c]
        var = expected_second_moment(rho, p_survive) - (1 / (1 - rho)) ** 2
        pe = z_pvalue(energy[:, c].mean(), 1 / (1 - rho), np.sqrt(var / len(energy)))
        ctx.require(pe, lambda: (f"in a closed box of albedo ρ = {tuple(ALBEDO.tolist())} the stored power of channel {name} "
                                 f"is {energy[:, c].mean():.3f}·Φ where Φ/(1 − ρ) = {1 / (1 - rho):.3f}·Φ is "
                                 "expected: Russian roulette must keep the expected power"), f"closed box {name}")
    return f"Φ/(1 − ρ) in every channel, {count.mean():.2f} stores per photon"


# ------------------------------------------------------------------------ hidden tests

@SUITE.test("P_R + P_T > 1: both probabilities scaled down together", points=1, uses=("russian_roulette",),
            stats=1, visibility="hidden")
def over_one(student, seed):
    rng = np.random.default_rng(seed)
    refl = np.tile([0.9, 0.6, 0.3], (N, 1))
    trans = np.tile([0.5, 0.5, 0.5], (N, 1))
    return _roulette(student, refl, trans, rng.random(N))


@over_one.judge
def _(out, seed, ctx):
    event = out["event"]
    if (event == ABSORB).any():
        raise Fail("with P_R + P_T > 1 nothing is absorbed: scale both down to sum to one")
    scale = np.where((event == ABSORB)[:, None], 0.0, out["scale"])
    diff = (scale - np.array([1.4, 1.1, 0.8])).sum(axis=1)
    p = mean_pvalue(diff, 0.0)
    ctx.require(p, "the expected power (R + T)·Φ is not kept when P_R + P_T > 1", "over one")
    return f"expectation kept (p = {p:.2g})"


@SUITE.test("the Box: your roulette makes the reference's caustics", points=1, uses=("russian_roulette",),
            stats=2, visibility="hidden", timeout=20)
def box_caustics(student, seed):
    from ...pipeline import Pipeline

    stats = scenes.run_experiment("box_caustic", Pipeline(roulette=student.russian_roulette), 100_000,
                                  np.random.default_rng(seed))
    return {k: stats[k] for k in ("first", "energy_sum", "energy_sumsq", "n")}


@box_caustics.judge
def _(out, seed, ctx):
    from .scattering import judge_caustics

    return judge_caustics(out, ctx, "with your roulette")


# ------------------------------------------------------------- the whole domain (hidden)

def _domain(seed, n=N):
    """Coloured reflectance and transmittance per channel; a third with R + T over one in
    some channel sum (P_R + P_T > 1), some opaque (T = 0), some black (R = 0)."""
    rng = np.random.default_rng(seed)
    refl = rng.uniform(0.0, 1.0, (n, 3)) * rng.uniform(0.1, 1.0, (n, 1))
    trans = rng.uniform(0.0, 1.0, (n, 3)) * rng.uniform(0.1, 1.0, (n, 1))
    kind = rng.integers(0, 4, n)
    trans[kind == 0] = 0.0                               # opaque
    refl[kind == 1] *= 0.0                               # black and transparent
    # kind 2: as drawn (often P_R + P_T > 1); kind 3: a lossy dielectric, R + T < 1.
    refl[kind == 3] *= 0.4
    trans[kind == 3] *= 0.4
    return refl, trans, rng.random(n)


def _domain_probabilities(refl, trans):
    pr, pt = refl.max(axis=1), trans.max(axis=1)
    over = np.maximum(pr + pt, 1.0)
    return pr / over, pt / over


def _scale_feedback(i, scale, comp, other, name, sym, pr, pt):
    """Raise the feedback for survivors whose power scale is not C/P_C (C = R or T)."""
    got, c, o = scale[i], comp[i], other[i]
    tiny = 1e-300
    candidates = [
        (f"where P_R + P_T > 1 a {name} photon's power was divided by max({sym}) instead of the scaled-down "
         f"P_{sym} = max({sym})/(P_R + P_T): divide by the probability you chose the event with", c.max(axis=1)),
        (f"a {name} photon's power was divided by the mean of {sym}'s channels: P_{sym} = max({sym}_r, {sym}_g, "
         f"{sym}_b), and each channel gets {sym}_c/P_{sym}",
         c.mean(axis=1) / np.maximum(c.mean(axis=1) + o.max(axis=1), 1.0)),
        (f"a {name} photon's power was divided by the mean of {sym}'s channels: P_{sym} = max({sym}_r, {sym}_g, "
         f"{sym}_b), and each channel gets {sym}_c/P_{sym}", c.mean(axis=1)),
        (f"a {name} photon's power was divided by the red channel of {sym}: P_{sym} = max({sym}_r, {sym}_g, {sym}_b)",
         c[:, 0] / np.maximum(c[:, 0] + o.max(axis=1), 1.0)),
    ]
    for message, prob in candidates:
        if np.allclose(got, c / np.maximum(prob, tiny)[:, None], rtol=1e-6):
            raise Fail(message)
    if np.allclose(got, 1.0):
        raise Fail(f"a {name} photon of a coloured {sym} kept its power: multiply each channel by {sym}_c/P_{sym}")
    if np.allclose(got, c, rtol=1e-6):
        raise Fail(f"a {name} photon's power was multiplied by {sym} instead of {sym}/P_{sym}: dividing by the "
                   "probability of the event is what keeps the expected power")
    k = i[0]
    want = c[0] / (pr if sym == "R" else pt)[k]
    raise Fail(f"a {name} photon with {sym} = {np.round(c[0], 3)} (P_R = {pr[k]:.3f}, P_T = {pt[k]:.3f}) got "
               f"power_scale {np.round(got[0], 3)}, where {sym}/P_{sym} = {np.round(want, 3)}")


@SUITE.test("coloured reflectance and transmittance, P_R + P_T above and below one: events and power per channel",
            points=2, uses=("russian_roulette",), stats=2, visibility="hidden")
def domain_events(student, seed):
    return _roulette(student, *_domain(seed))


@domain_events.judge
def _(out, seed, ctx):
    refl, trans, _ = _domain(seed)
    pr, pt = _domain_probabilities(refl, trans)
    event, scale = out["event"], out["scale"]
    if not np.isin(event, (ABSORB, REFLECT, TRANSMIT)).all():
        raise Fail(f"events must be ABSORB (0), REFLECT (1) or TRANSMIT (2); got {sorted(set(event.tolist()) - {0, 1, 2})[:5]}")
    r, t = event == REFLECT, event == TRANSMIT
    if (r & (pr == 0)).any():
        raise Fail("a photon reflected off a surface of reflectance zero (P_R = 0)")
    if (t & (pt == 0)).any():
        raise Fail("a photon was transmitted by an opaque surface (T = 0)")
    # Given the event, the power scale is exact: R/P_R or T/P_T, per channel.
    with np.errstate(divide="ignore", invalid="ignore"):
        want_r = refl / pr[:, None]
        want_t = trans / pt[:, None]
    bad_r = r & ~np.all(np.isclose(scale, want_r, rtol=1e-6, atol=1e-12), axis=1)
    bad_t = t & ~np.all(np.isclose(scale, want_t, rtol=1e-6, atol=1e-12), axis=1)
    for bad, comp, other, name, sym in ((bad_t, trans, refl, "transmitted", "T"), (bad_r, refl, trans, "reflected", "R")):
        if bad.any():
            _scale_feedback(np.flatnonzero(bad), scale, comp, other, name, sym, pr, pt)
    p_r = bernoulli_pvalue(r, pr)
    ctx.require(p_r, lambda: _probability_hint(r, pr, [
        ("photons reflect with max(R), not scaled down where P_R + P_T > 1: divide both by P_R + P_T",
         np.clip(refl.max(axis=1), 0, 1)),
    ]), "domain reflect")
    p_t = bernoulli_pvalue(t, pt)

    def why_t():
        hints = [("photons are transmitted with probability max(T) where P_R + P_T > 1: divide both "
                  "probabilities by P_R + P_T", np.clip(np.minimum(trans.max(axis=1), 1 - pr), 0, 1)),
                 ("photons are transmitted with the mean of T's channels: P_T = max(T_r, T_g, T_b)",
                  np.minimum(trans.mean(axis=1) / np.maximum(refl.max(axis=1) + trans.mean(axis=1), 1), 1 - pr)),
                 ("photons are transmitted with the red channel of T only: P_T = max(T_r, T_g, T_b)",
                  np.minimum(trans[:, 0] / np.maximum(refl.max(axis=1) + trans[:, 0], 1), 1 - pr))]
        return bernoulli_hint(t, hints) or (
            f"photons are transmitted {100 * t.mean():.2f}% of the time where {100 * pt.mean():.2f}% is expected "
            "(P_T = max(T), both probabilities divided by P_R + P_T where that is over one)")

    ctx.require(p_t, why_t, "domain transmit")
    return f"reflect (p = {p_r:.2g}) and transmit (p = {p_t:.2g}) with the right probabilities, power exact"


def _xi_call(student, xi):
    n = len(xi)
    refl = np.tile([0.5, 0.3, 0.2], (n, 1))
    trans = np.tile([0.1, 0.3, 0.2], (n, 1))
    return _roulette(student, refl, trans, xi)


declare_xi_test(SUITE, "xi_stream", "the events are chosen with the xi given", ("russian_roulette",), _xi_call)
