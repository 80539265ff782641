"""Lesson 07, rendering the four terms: direct light from a square light by stratified
shadow rays, and indirect light by final gathering.

The direct estimator is graded against the exact irradiance of a Lambertian polygon
(Lambert's contour integral, ``E = L/2 Σ_i Θ_i n · Γ_i``), the gather against integrals
known in closed form and a furnace. Means are z-tested over independent shading points;
stratification is graded by the estimator's variance against that of independent samples,
a margin of several times, so it needs no statistical level.
"""

import numpy as np

from .. import render_checks
from ..checks import (CosCDF, azimuth_hint, direction_pvalue, grid_counts, hemisphere_hint, known_mistake, mean_pvalue,
                      uniform_pvalue)
from ..domain import declare_stream_test
from ..framework import Fail, Suite

SUITE = Suite("07_four_terms")

# A 0.5 × 0.5 square light at height H facing down (edge_u × edge_v = −z).
H = 1.0
CORNER = np.array([-0.25, 0.25, H])
EDGE_U = np.array([0.5, 0.0, 0.0])
EDGE_V = np.array([0.0, -0.5, 0.0])
L_E = np.array([2.0, 1.0, 0.5])
N_SAMPLES = 16


#: cos θ/π about the normal: P(cos θ ≤ z) = z² for z ≥ 0.
COSINE = CosCDF(lambda z: np.clip(z, 0, 1) ** 2)


def polygon_irradiance(point, normal, vertices, radiance=1.0):
    """Exact irradiance at each point from a Lambertian polygon of radiance 1 (Lambert).

    ``E = ½ Σ_i Θ_i (n · Γ_i)``, Θ_i the angle the i-th edge subtends at the point and Γ_i
    the unit normal of the plane through the point and that edge. Valid while the polygon
    is wholly above the point's tangent plane.
    """
    r = vertices[None, :, :] - point[:, None, :]
    r /= np.linalg.norm(r, axis=2, keepdims=True)
    r2 = np.roll(r, -1, axis=1)
    theta = np.arccos(np.clip(np.einsum("mkj,mkj->mk", r, r2), -1, 1))
    gamma = np.cross(r, r2)
    gamma /= np.linalg.norm(gamma, axis=2, keepdims=True)
    e = 0.5 * np.abs((theta * np.einsum("mkj,mj->mk", gamma, normal)).sum(axis=1))
    return e[:, None] * np.atleast_1d(radiance)[None, :]


def _vertices():
    return np.array([CORNER, CORNER + EDGE_U, CORNER + EDGE_U + EDGE_V, CORNER + EDGE_V])


def quadrature(point, normal, variant="right", n=100):
    """Σ over a fine midpoint grid of the light: the mean of an estimator variant."""
    u = (np.arange(n) + 0.5) / n
    uu, vv = np.meshgrid(u, u, indexing="ij")
    y = CORNER + uu.reshape(-1, 1) * EDGE_U + vv.reshape(-1, 1) * EDGE_V
    area = np.linalg.norm(np.cross(EDGE_U, EDGE_V))
    out = []
    for x, nx in zip(point, normal):
        d = y - x
        dist = np.linalg.norm(d, axis=1)
        w = d / dist[:, None]
        cx = np.clip(w @ nx, 0, None)
        cy = np.clip(w[:, 2], 0, None)
        g = {"right": cx * cy / dist**2, "no cos_y": cx / dist**2, "no cos_x": cy / dist**2,
             "over d": cx * cy / dist, "no area": cx * cy / dist**2 / area,
             "pi": cx * cy / dist**2 / np.pi}[variant]
        out.append(area * g.mean())
    return np.array(out)


def _points(seed, m=600):
    """Shading points under the light: on the floor and on tilted planes, light above them."""
    rng = np.random.default_rng(seed)
    xy = rng.uniform(-0.6, 0.6, (m, 2))
    z = rng.uniform(0.0, 0.6, m)
    point = np.column_stack([xy, z])
    tilt = rng.normal(0, 0.15, (m, 2))
    normal = np.column_stack([tilt, np.ones(m)])
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    # Keep the light wholly above each tangent plane (the exact formula's domain).
    above = np.einsum("mkj,mj->mk", _vertices()[None] - point[:, None], normal).min(axis=1) > 0.05
    return point[above], normal[above]


def _open(origin, direction, distance):
    return np.ones(len(origin), dtype=bool)


def _ratio_feedback(ratio, point, normal, what):
    """Name the mistake whose mean the estimates match, or say how far off they are."""
    exact = polygon_irradiance(point, normal, _vertices())[:, 0]
    known = [("no cos_y", "the cosine at the light, cos θ_y = −ω · n_light, is missing: the light's radiance "
                          "leaves its surface with that cosine, E = (A/N) Σ L_e V cos θ_x cos θ_y / |x − y|²"),
             ("no cos_x", "the cosine at the shading point, cos θ_x = ω · n, is missing"),
             ("over d", "the estimate is divided by the distance |x − y| instead of its square |x − y|²"),
             ("no area", "the estimate is not multiplied by the light's area A: the samples have density 1/A "
                         "over the light, so E = (A/N) Σ ..."),
             ("pi", "the estimate is divided by π: the irradiance is E = (A/N) Σ L_e V cos θ_x cos θ_y / d², "
                    "no π (the BRDF's 1/π comes later, L = ρ/π · E)")]
    for variant, message in known:
        want = quadrature(point, normal, variant)
        if abs(np.mean(ratio * exact / want) - 1) < 0.02:
            return message
    return (f"{what} the estimate is {ratio.mean():.4f} times the exact irradiance on average, where 1 is expected "
            "(E = (A/N) Σ L_e V cos θ_x cos θ_y / |x − y|² over points y on the light)")


def _channels(e, point, normal):
    exact = polygon_irradiance(point, normal, _vertices(), L_E)
    ratio = e / exact
    if not np.allclose(ratio, ratio[:, :1], rtol=1e-6):
        raise Fail("the three channels are not in the ratio of the light's RGB radiance L_e: E_c = L_e,c · (A/N) Σ "
                   "V cos θ_x cos θ_y / d² per channel")
    return ratio[:, 0]


# --------------------------------------------------------------------- direct light

@SUITE.test("direct light: a square light matches Lambert's exact polygon irradiance", points=3,
            uses=("direct_irradiance",), stats=1)
def square_light(student, seed):
    point, normal = _points(seed)
    rng = np.random.default_rng(seed)
    return {"E": student.direct_irradiance(point, normal, CORNER, EDGE_U, EDGE_V, L_E, _open, N_SAMPLES, rng)}


@square_light.judge
def _(out, seed, ctx):
    point, normal = _points(seed)
    ratio = _channels(out["E"], point, normal)
    p = mean_pvalue(ratio, 1.0)
    ctx.require(p, lambda: _ratio_feedback(ratio, point, normal, f"(p = {p:.2g})"), "square light")
    return f"the exact irradiance on average (ratio {ratio.mean():.4f}, p = {p:.2g})"


R_REPEAT = 3000
CLOSE = np.array([[0.3, 0.0, 0.7]])     # near the light's edge: the integrand varies much


@SUITE.test("direct light: stratified samples, less noise than independent ones", points=2,
            uses=("direct_irradiance",))
def stratified(student, seed):
    rng = np.random.default_rng(seed)
    point = np.repeat(CLOSE, R_REPEAT, axis=0)
    normal = np.tile([0.0, 0.0, 1.0], (R_REPEAT, 1))
    return {"E": student.direct_irradiance(point, normal, CORNER, EDGE_U, EDGE_V, L_E, _open, N_SAMPLES, rng)}


def _variances(n=400):
    """Variance of one-sample-per-stratum (4 × 4) and of independent samples, by quadrature."""
    s = int(np.sqrt(N_SAMPLES))
    u = (np.arange(n) + 0.5) / n
    uu, vv = np.meshgrid(u, u, indexing="ij")
    y = CORNER + uu.reshape(-1, 1) * EDGE_U + vv.reshape(-1, 1) * EDGE_V
    d = y - CLOSE[0]
    dist = np.linalg.norm(d, axis=1)
    w = d / dist[:, None]
    area = np.linalg.norm(np.cross(EDGE_U, EDGE_V))
    f = area * np.clip(w[:, 2], 0, None) ** 2 / dist**2      # A · g, normal +z: cos_x = cos_y = w_z
    independent = f.var() / N_SAMPLES
    cell = (np.floor(uu * s) * s + np.floor(vv * s)).astype(int).ravel()
    within = np.array([f[cell == c].var() for c in range(s * s)])
    return within.sum() / N_SAMPLES**2, independent


@stratified.judge
def _(out, seed, ctx):
    e = out["E"][:, 0] / L_E[0]
    strat, indep = _variances()
    v = e.var(ddof=1)
    exact = polygon_irradiance(CLOSE, np.array([[0.0, 0.0, 1.0]]), _vertices())[0, 0]
    if abs(e.mean() / exact - 1) > 0.05:
        raise Fail(f"the estimates' mean is {e.mean() / exact:.3f} times the exact irradiance; get the "
                   "'square light' test right first")
    # Correct stratified sampling has a variance of about strat (a tenth of indep here).
    if v > np.sqrt(strat * indep):
        raise Fail(f"the estimates vary as much as independent samples would (variance {v:.3g}; independent "
                   f"samples give {indep:.3g}, one jittered sample in each cell of a {int(np.sqrt(N_SAMPLES))} × "
                   f"{int(np.sqrt(N_SAMPLES))} grid {strat:.3g}): stratify the samples over the light, sample k in "
                   "cell (k mod s, k div s) of an s × s grid, s = ⌊√N⌋")
    return f"variance {v:.3g}, {indep / v:.1f} times below independent samples'"


def _half_wall(h_wall, extent):
    """Visibility past the half-plane {z = h_wall, x < 0} (with ``extent``: |y| < extent)."""
    calls = []

    def visible(origin, direction, distance):
        o = np.asarray(origin, float)
        d = np.asarray(direction, float)
        d = d / np.linalg.norm(d, axis=1, keepdims=True)
        t = np.asarray(distance, float)
        calls.append(len(o))
        with np.errstate(divide="ignore", invalid="ignore"):
            s = (h_wall - o[:, 2]) / d[:, 2]
        q = o + np.nan_to_num(s, nan=-1.0, posinf=-1.0, neginf=-1.0)[:, None] * d
        blocked = (s > 0) & (s < t) & (q[:, 0] < 0) & (np.abs(q[:, 1]) < extent)
        return ~blocked

    return visible


M_SHADOW = 400


@SUITE.test("shadow rays: an occluder over half the light halves the irradiance; one beyond it does not",
            points=3, uses=("direct_irradiance",), stats=2)
def shadow(student, seed):
    rng = np.random.default_rng(seed)
    point = np.zeros((M_SHADOW, 3))
    normal = np.tile([0.0, 0.0, 1.0], (M_SHADOW, 1))
    half = student.direct_irradiance(point, normal, CORNER, EDGE_U, EDGE_V, L_E, _half_wall(0.5 * H, 10.0),
                                     N_SAMPLES, rng)
    beyond = student.direct_irradiance(point, normal, CORNER, EDGE_U, EDGE_V, L_E, _half_wall(1.5 * H, 10.0),
                                       N_SAMPLES, rng)
    return {"half": half, "beyond": beyond}


@shadow.judge
def _(out, seed, ctx):
    exact = polygon_irradiance(np.zeros((1, 3)), np.array([[0.0, 0.0, 1.0]]), _vertices(), L_E)[0, 0]
    half = out["half"][:, 0] / exact
    beyond = out["beyond"][:, 0] / exact
    p_beyond = mean_pvalue(beyond, 1.0)

    def why_beyond():
        shadowed = ("an occluder beyond the light shadows it: pass visible(x, ω, |x − y|), the distance to the "
                    "light's sample, so that only surfaces between the point and the light block it")
        return known_mistake(beyond.mean(), [(0.5, shadowed)], 0.05) or (
            f"with an occluder beyond the light the irradiance is {beyond.mean():.3f} times the unshadowed one, "
            f"where 1 is expected (p = {p_beyond:.2g})")

    if np.allclose(half, beyond, rtol=1e-9) and abs(half.mean() - 1) < 0.05:
        raise Fail("an occluder over half the light changes nothing: multiply each shadow ray's contribution by "
                   "visible(x, ω, |x − y|), 1 if nothing lies between the point and the light's sample")
    ctx.require(p_beyond, why_beyond, "occluder beyond")
    p = mean_pvalue(half, 0.5)
    ctx.require(p, lambda: (f"with half the light hidden the irradiance is {half.mean():.3f} times the unshadowed "
                            f"one, where 0.5 is expected (p = {p:.2g})"), "half occluded")
    return f"half the light hidden gives {half.mean():.3f} of it; an occluder beyond it changes nothing"


# ------------------------------------------------------------------ final gathering

def _recorder(c=np.array([1.0, 0.5, 0.25])):
    """Incoming radiance L(ω) = c (1 + 3 ω · n) about NORMAL_G, recording the directions."""
    rays = []

    def incoming(origin, direction):
        d = np.asarray(direction, float)
        rays.append(d)
        return (1 + 3 * np.clip(d @ NORMAL_G, 0, None))[:, None] * c[None, :]

    return incoming, rays


NORMAL_G = np.array([1.0, 2.0, 3.0]) / np.linalg.norm([1.0, 2.0, 3.0])
M_GATHER = 2000
N_RAYS = 16


@SUITE.test("final gathering: cosine-weighted gather rays, E = π/N Σ L", points=3,
            uses=("final_gather",), stats=2)
def gather_cosine(student, seed):
    rng = np.random.default_rng(seed)
    incoming, rays = _recorder()
    point = rng.random((M_GATHER, 3))
    normal = np.tile(NORMAL_G, (M_GATHER, 1))
    e = student.final_gather(point, normal, incoming, N_RAYS, rng)
    d = np.concatenate(rays) if rays else np.zeros((0, 3))
    return {"E": e, "directions": d[:200_000]}


@gather_cosine.judge
def _(out, seed, ctx):
    # ∫ (1 + 3 cos θ) cos θ dω = π + 2π = 3π.
    ratio = out["E"][:, 0] / (3 * np.pi)
    d = out["directions"]
    if len(d) == 0:
        raise Fail("final_gather never called incoming(origin, direction): the radiance arriving along each gather "
                   "ray comes from that callable")
    norms = np.linalg.norm(d, axis=1)
    if np.abs(norms - 1).max() > 1e-6:
        raise Fail("the gather directions passed to incoming are not unit vectors")
    cos = d @ NORMAL_G
    if (cos < -1e-9).any():
        raise Fail(f"{100 * (cos < 0).mean():.1f}% of the gather rays point below the surface: they leave in the "
                   "hemisphere about the normal n")
    p_dir = direction_pvalue(d, lambda v: np.where(v[:, 2] > 0, v[:, 2] / np.pi, 0.0), NORMAL_G)

    def why_dir():
        uniform = ("the gather rays are uniform over the hemisphere, not cosine-weighted: E = π/N Σ L needs "
                   "directions of density cos θ / π (the cosine warp of lesson 01)")
        return (hemisphere_hint(d, NORMAL_G, uniform)
                or f"the gather directions are not cosine-weighted about the normal (chi-square p = {p_dir:.2g})")

    ctx.require(p_dir, why_dir, "gather directions")
    p = mean_pvalue(ratio, 1.0)

    def why_mean():
        known = [(1 / np.pi, "the gathered irradiance is π times too small: with cosine-weighted directions "
                             "(pdf cos θ / π) E = π/N Σ L_i"),
                 (2 / 3, "the gathered irradiance is 2/3 of the truth: is cos θ counted twice, π/N Σ L cos θ?")]
        return known_mistake(ratio.mean(), known, 0.02) or (
            f"the gathered irradiance is {ratio.mean():.4f} times ∫ L cos θ dω on average, where 1 is expected "
            f"(p = {p:.2g}): E = π/N Σ L_i over cosine-weighted directions")

    ctx.require(p, why_mean, "gather mean")
    return f"cosine-weighted (p = {p_dir:.2g}), E = ∫ L cos θ dω (ratio {ratio.mean():.4f}, p = {p:.2g})"


RHO = 0.6
FLUX = np.array([30.0, 20.0, 10.0])
R_SPHERE = 2.0


@SUITE.test("the furnace: inside a closed sphere of albedo ρ the four terms add up to Φ / (4πR²(1 − ρ))",
            points=2, uses=("final_gather",))
def furnace(student, seed):
    rng = np.random.default_rng(seed)
    v = rng.standard_normal((200, 3))
    normal = -v / np.linalg.norm(v, axis=1, keepdims=True)     # facing the centre
    point = -R_SPHERE * normal
    # Every wall point has irradiance E = Φ/(4πR²(1 − ρ)), so radiance ρE/π leaves it.
    e_total = FLUX / (4 * np.pi * R_SPHERE**2 * (1 - RHO))

    def incoming(origin, direction):
        return np.tile(RHO * e_total / np.pi, (len(origin), 1))

    return {"E": student.final_gather(point, normal, incoming, 64, rng)}


@furnace.judge
def _(out, seed, ctx):
    direct = FLUX / (4 * np.pi * R_SPHERE**2)                 # the point light at the centre
    indirect = RHO * FLUX / (4 * np.pi * R_SPHERE**2 * (1 - RHO))
    total = direct + out["E"]
    want = FLUX / (4 * np.pi * R_SPHERE**2 * (1 - RHO))
    r = total[:, 0] / want[0]
    if np.allclose(out["E"], indirect, rtol=1e-9):
        return "direct + indirect = Φ / (4πR²(1 − ρ)) at every point of the sphere"
    ratio = out["E"][:, 0] / indirect[0]
    if np.allclose(ratio, 1 / np.pi, rtol=1e-6):
        raise Fail("in the furnace the gathered irradiance is π times too small: with uniform incoming radiance L "
                   "the irradiance is π L, so E = π/N Σ L_i")
    raise Fail(f"in the furnace the direct and gathered irradiance add up to {r.mean():.4f} times Φ / (4πR²(1 − ρ)); "
               "with the same radiance L from every direction E must be exactly π L")


# ---------------------------------------------------------------------- hidden test

@SUITE.test("direct light: 10 samples (not a square number), tilted planes", points=1,
            uses=("direct_irradiance",), stats=1, visibility="hidden")
def not_square(student, seed):
    point, normal = _points(seed, 400)
    rng = np.random.default_rng(seed)
    return {"E": student.direct_irradiance(point, normal, CORNER, EDGE_U, EDGE_V, L_E, _open, 10, rng)}


@not_square.judge
def _(out, seed, ctx):
    point, normal = _points(seed, 400)
    ratio = _channels(out["E"], point, normal)
    p = mean_pvalue(ratio, 1.0)
    ctx.require(p, lambda: (f"with 10 samples the estimate is {ratio.mean():.4f} times the exact irradiance "
                            f"(p = {p:.2g}): stratify the first ⌊√N⌋² samples, draw the rest uniformly"), "ten samples")
    return f"right with 10 samples (p = {p:.2g})"



# ----------------------------------------------------------------- in the real renderer

render_checks.declare_test(SUITE, "render_direct", "direct",
                           "the Box's direct light rendered with your direct_irradiance, as the reference's",
                           "look at the shadow rays' two cosines, the light's area A and that it emits to one side only")

render_checks.declare_test(SUITE, "render_gather", "gather",
                           "the Box's indirect light rendered with your final_gather, as the reference's",
                           "look at the gather directions (cosine-weighted about each point's own normal) and E = π/N Σ L")


# ------------------------------------------------------------- the whole domain (hidden)

N_LIGHTS = 12
M_EACH = 40
R_EACH = 25
SAMPLE_COUNTS = (1, 2, 5, 9, 10, 16)


def _clip(vertices, point, normal):
    """The part of a polygon above the plane through ``point`` with ``normal``
    (Sutherland-Hodgman against one plane)."""
    h = (vertices - point) @ normal
    out = []
    for i in range(len(vertices)):
        a, b, ha, hb = vertices[i], vertices[(i + 1) % len(vertices)], h[i], h[(i + 1) % len(vertices)]
        if ha >= 0:
            out.append(a)
        if (ha >= 0) != (hb >= 0):
            out.append(a + (b - a) * (ha / (ha - hb)))
    return np.array(out)


def exact_direct(point, normal, corner, edge_u, edge_v):
    """Irradiance from a one-sided Lambertian parallelogram of radiance 1 at every point:
    zero behind the light, Lambert's formula on the part above the tangent plane elsewhere."""
    vertices = np.array([corner, corner + edge_u, corner + edge_u + edge_v, corner + edge_v])
    n_light = np.cross(edge_u, edge_v)
    out = np.zeros(len(point))
    for i, (x, n) in enumerate(zip(point, normal)):
        if (x - corner) @ n_light <= 0:
            continue
        poly = _clip(vertices, x, n)
        if len(poly) >= 3:
            out[i] = polygon_irradiance(x[None], n[None], poly)[0, 0]
    return out


def _domain_lights(seed):
    """Parallelogram lights facing every axis sign and tilted ways, sizes 1e-3 to 1e3, with
    shading points in front of them, beside them (the light partly below the tangent plane)
    and behind them, normals along the axes among them."""
    from .. import domain

    rng = np.random.default_rng(seed + 21)
    lights = []
    for i, (nl, s) in enumerate(zip(domain.normals(rng, N_LIGHTS), domain.scales(rng, N_LIGHTS))):
        edge_u, edge_v = domain.parallelogram(rng, nl, s)
        corner = s * rng.uniform(-5, 5, 3)
        centre = corner + 0.5 * (edge_u + edge_v)
        t, b = domain.frame(nl)
        kind = rng.choice(3, M_EACH, p=[0.5, 0.25, 0.25])        # 0 front, 1 beside, 2 behind
        offset = rng.uniform(-1.5, 1.5, (M_EACH, 2))
        height = np.select([kind == 0, kind == 1], [rng.uniform(0.3, 2.0, M_EACH), rng.uniform(0.05, 0.6, M_EACH)],
                           -rng.uniform(0.2, 2.0, M_EACH))
        offset[kind == 1] = np.sign(offset[kind == 1]) * rng.uniform(1.5, 2.5, ((kind == 1).sum(), 2))
        point = centre + s * (offset[:, :1] * t + offset[:, 1:] * b + height[:, None] * nl)
        towards = domain.unit(centre - point)
        normal = domain.unit(towards + 0.7 * rng.standard_normal((M_EACH, 3)))
        axis = domain.AXES[rng.integers(0, 6, M_EACH)]
        axis = np.where((np.einsum("ij,ij->i", axis, towards) < 0)[:, None], -axis, axis)
        normal = np.where((rng.random(M_EACH) < 0.3)[:, None], axis, normal)
        radiance = rng.uniform(0.2, 3.0, 3)
        n_samples = SAMPLE_COUNTS[i % len(SAMPLE_COUNTS)]
        # Some points in front are in full shadow: visible() is False for every ray from them.
        shadowed = (kind != 2) & (rng.random(M_EACH) < 0.2)
        lights.append(dict(corner=corner, edge_u=edge_u, edge_v=edge_v, normal_light=nl, size=s, point=point,
                           normal=normal, kind=kind, radiance=radiance, n_samples=n_samples, shadowed=shadowed))
    return lights


def _light_name(light):
    from .. import domain

    nl = light["normal_light"]
    hit = np.flatnonzero(np.all(np.isclose(domain.AXES, nl, atol=1e-12), axis=1))
    facing = domain.AXIS_NAMES[hit[0]] if len(hit) else "a tilted normal"
    lu, lv = np.linalg.norm(light["edge_u"]), np.linalg.norm(light["edge_v"])
    return (f"a parallelogram light of edges {lu:.3g} and {lv:.3g} facing {facing}, {light['n_samples']} "
            f"sample{'s' if light['n_samples'] > 1 else ''}")


def _direct_variant(light, variant, n=40):
    """The mean of an estimator variant at the light's points, by a midpoint rule."""
    c, eu, ev = light["corner"], light["edge_u"], light["edge_v"]
    u = (np.arange(n) + 0.5) / n
    uu, vv = (g.reshape(-1, 1) for g in np.meshgrid(u, u, indexing="ij"))
    if variant == "edges swapped":
        lu, lv = np.linalg.norm(eu), np.linalg.norm(ev)
        eu, ev = eu / lu * lv, ev / lv * lu
    y = c + uu * eu + vv * ev
    cross = np.cross(light["edge_u"], light["edge_v"])
    area = np.linalg.norm(cross)
    if variant == "area |u||v|":
        area = np.linalg.norm(eu) * np.linalg.norm(ev)
    nl = cross / np.linalg.norm(cross)
    out = []
    for x, nx in zip(light["point"], light["normal"]):
        d = y - x
        dist = np.linalg.norm(d, axis=1)
        w = d / dist[:, None]
        cx, cy = w @ nx, -(w @ nl)
        front = (cx > 0) & (cy > 0)
        g = {"right": np.where(front, cx * cy / dist**2, 0.0),
             "edges swapped": np.where(front, cx * cy / dist**2, 0.0),
             "area |u||v|": np.where(front, cx * cy / dist**2, 0.0),
             "two-sided": np.where(cx > 0, cx * np.abs(cy) / dist**2, 0.0),
             "over d": np.where(front, cx * cy / dist, 0.0),
             "no cos_y": np.where(front, cx / dist**2, 0.0)}[variant]
        out.append(area * g.mean())
    return np.where(light["shadowed"], 0.0, np.array(out))


DIRECT_MISTAKES = [
    ("two-sided", "points behind the light receive light: a square light is one-sided and emits only on the side "
                  "of its normal edge_u × edge_v, so a shadow ray with cos θ_y = −ω · n_light ≤ 0 contributes nothing"),
    ("edges swapped", "the samples cover another parallelogram than the light: each edge's length went with the "
                      "other edge's direction; a point of the light is y = corner + s·edge_u + t·edge_v"),
    ("area |u||v|", "the light's area is taken as |edge_u|·|edge_v|, which is a rectangle's: a parallelogram's area "
                    "is |edge_u × edge_v|"),
    ("over d", "the estimate is divided by the distance |x − y| instead of its square |x − y|² (right only for "
               "lights at distance about 1)"),
    ("no cos_y", "the cosine at the light, cos θ_y = −ω · n_light, is missing"),
]


@SUITE.test("direct light: parallelogram lights facing any way, sizes 1e-3 to 1e3, points in front, beside and "
            "behind, 1 to 16 samples", points=2, uses=("direct_irradiance",), stats=2, visibility="hidden",
            timeout=30)
def direct_domain(student, seed):
    from scipy.spatial import cKDTree

    rng = np.random.default_rng(seed)
    out = {}
    for i, L in enumerate(_domain_lights(seed)):
        point = np.repeat(L["point"], R_EACH, axis=0)
        normal = np.repeat(L["normal"], R_EACH, axis=0)
        samples = []
        tree = cKDTree(L["point"])

        def visible(origin, direction, distance, tree=tree, shadowed=L["shadowed"], size=L["size"], samples=samples):
            # Where the shadow rays end: the student's samples on the light.
            o, d, t = (np.asarray(a, float) for a in (origin, direction, distance))
            samples.append(np.concatenate([o, o + d / np.linalg.norm(d, axis=1, keepdims=True) * t[:, None]], axis=1))
            gap, which = tree.query(o)
            return ~(shadowed[which] & (gap < 1e-3 * size))

        out[f"E{i}"] = student.direct_irradiance(point, normal, L["corner"], L["edge_u"], L["edge_v"],
                                                 L["radiance"], visible, L["n_samples"], rng)
        out[f"y{i}"] = np.concatenate(samples) if samples else np.zeros((0, 6))
    return out


def _sample_uniformity(out, lights, ctx):
    """The shadow rays' ends, in each light's (s, t): on the light, and uniform over it."""
    cells = 6
    counts = np.zeros(cells * cells)
    from scipy.spatial import cKDTree

    for i, L in enumerate(lights):
        rays = out[f"y{i}"]
        # Only the points that see the whole light above their tangent plane: elsewhere an
        # estimator may well skip the samples below it before it casts their shadow rays.
        vertices = np.array([L["corner"], L["corner"] + L["edge_u"], L["corner"] + L["edge_u"] + L["edge_v"],
                             L["corner"] + L["edge_v"]])
        whole = (L["kind"] != 2) & (np.einsum("mkj,mj->mk", vertices[None] - L["point"][:, None],
                                              L["normal"]).min(axis=1) > 0)
        rays = rays[np.isfinite(rays).all(axis=1)]
        if not len(rays) or not whole.any():
            continue
        dist, which = cKDTree(L["point"]).query(rays[:, :3])
        y = rays[whole[which] & (dist < 1e-3 * L["size"]), 3:]
        if not len(y):
            continue
        basis = np.stack([L["edge_u"], L["edge_v"]], axis=1)
        st = np.linalg.lstsq(basis, (y - L["corner"]).T, rcond=None)[0]
        off = np.abs((y - L["corner"]) @ L["normal_light"])
        if off.max() > 1e-6 * L["size"] or (st < -1e-6).any() or (st > 1 + 1e-6).any():
            lu, lv = np.linalg.norm(L["edge_u"]), np.linalg.norm(L["edge_v"])
            swapped = np.stack([L["edge_u"] / lu * lv, L["edge_v"] / lv * lu], axis=1)
            st2 = np.linalg.lstsq(swapped, (y - L["corner"]).T, rcond=None)[0]
            if off.max() <= 1e-6 * L["size"] and (st2 > -1e-6).all() and (st2 < 1 + 1e-6).all():
                raise Fail(f"{_light_name(L)}: {DIRECT_MISTAKES[1][1]}")
            raise Fail(f"{_light_name(L)}: shadow rays end off the light (visible(x, ω, |x − y|) was called with "
                       f"points y up to {off.max():.3g} from its plane, at s, t from {st.min():.3g} to "
                       f"{st.max():.3g}): sample y = corner + s·edge_u + t·edge_v with s, t in [0, 1)")
        counts += grid_counts(st, cells)
    p = uniform_pvalue(counts)

    def why():
        worst = int(np.argmax(np.abs(counts - counts.sum() / cells**2)))
        return (f"the samples do not cover the lights uniformly (chi-square p = {p:.2g}): the cell s, t in "
                f"[{worst // cells / cells:.2f}, {(worst // cells + 1) / cells:.2f}) × [{worst % cells / cells:.2f}, "
                f"{(worst % cells + 1) / cells:.2f}) of the light gets {counts[worst]:.0f} where "
                f"{counts.sum() / cells**2:.0f} are expected. With N samples and s = ⌊√N⌋, stratify the first s² over "
                "an s × s grid and draw the other N − s² uniformly over the whole light")

    ctx.require(p, why, "direct domain samples")
    return p


@direct_domain.judge
def _(out, seed, ctx):
    lights = _domain_lights(seed)
    diffs, per_light = [], []
    # Exact zeros first (shadowed points, points behind the light), then where the shadow
    # rays end, then the means: each check names a mistake only the earlier ones left open.
    for i, L in enumerate(lights):
        e = out[f"E{i}"].reshape(M_EACH, R_EACH, 3)
        ratio = e / L["radiance"]
        if not np.allclose(ratio, ratio[..., :1], rtol=1e-6, atol=1e-12):
            raise Fail(f"{_light_name(L)}: the three channels are not in the ratio of the light's RGB radiance L_e")
        est = ratio[..., 0]
        dark = L["shadowed"]
        if (est[dark] != 0).any():
            raise Fail(f"{_light_name(L)}: points for which visible() is False on every shadow ray got light: each "
                       "point's estimate must sum its own shadow rays only (rays built with np.repeat(point, N, "
                       "axis=0) are reshaped as (m, N); np.tile mixes the points up)")
        if (est[L["kind"] == 2] != 0).any():
            raise Fail(f"{_light_name(L)}: {DIRECT_MISTAKES[0][1]}")
    p_samples = _sample_uniformity(out, lights, ctx)
    for i, L in enumerate(lights):
        est = (out[f"E{i}"].reshape(M_EACH, R_EACH, 3) / L["radiance"])[..., 0]
        exact = exact_direct(L["point"], L["normal"], L["corner"], L["edge_u"], L["edge_v"])
        exact = np.where(L["shadowed"], 0.0, exact)
        below = (exact == 0) & (L["kind"] != 2) & ~L["shadowed"]
        if (est[below] != 0).any():
            raise Fail(f"{_light_name(L)}: points whose tangent plane has the whole light below it receive light: a "
                       "shadow ray with cos θ_x = ω · n ≤ 0 contributes nothing")
        # In units of π L: the irradiance of the whole sky, the same at every scale.
        diffs.append(((est - exact[:, None]) / np.pi).ravel())
        per_light.append((L, est.mean(axis=1), exact))
    diffs = np.concatenate(diffs)
    p = mean_pvalue(diffs, 0.0)

    def why():
        worst = max(per_light, key=lambda x: abs(np.sum(x[1] - x[2])) / (np.abs(x[2]).sum() + 1e-300))
        L, got, exact = worst
        for variant, message in DIRECT_MISTAKES[1:]:
            want = _direct_variant(L, variant)
            right = _direct_variant(L, "right")
            if abs(np.sum(got - want)) < 0.2 * abs(np.sum(got - right)):
                return f"{_light_name(L)}: {message}"
        front = exact > 0
        return (f"{_light_name(L)}: the estimates are {np.sum(got[front]) / np.sum(exact[front]):.4f} times the exact "
                f"irradiance on average (Lambert's formula for the part of the light above each point's tangent "
                f"plane), where 1 is expected (p = {p:.2g} over all lights)")

    ctx.require(p, why, "direct domain")
    return f"samples uniform on every light (p = {p_samples:.2g}), the exact irradiance on average (p = {p:.2g})"


M_GATHER_DOMAIN = 3000
AXIS_A = np.array([0.48, -0.6, 0.64])


def _gather_domain(seed):
    """Shading points of sizes 1e-3 to 1e3 with normals along every axis sign and tilted
    ways, under an incoming radiance that varies from point to point and is zero at a third
    of them."""
    from .. import domain

    rng = np.random.default_rng(seed + 31)
    m = M_GATHER_DOMAIN
    point = rng.uniform(-1, 1, (m, 3)) * domain.scales(rng, m)[:, None]
    normal = domain.normals(rng, m)
    strength = rng.uniform(0.5, 2.0, (m, 3)) * (rng.random((m, 1)) > 1 / 3)
    return point, normal, strength


def _field_incoming(point, strength, rays=None):
    """L(x, ω) = c(x) (2 + ω · a): c(x) the strength of the shading point x the ray leaves."""
    from scipy.spatial import cKDTree

    tree = cKDTree(point)

    def incoming(origin, direction):
        o = np.asarray(origin, float)
        d = np.asarray(direction, float)
        dist, which = tree.query(o)
        if rays is not None:
            rays.append(np.column_stack([which, d]))
        # Rays from nowhere near a shading point see nothing (and are reported by the judge).
        c = np.where((dist <= 1e-6 * (1 + np.abs(point[which]).max(axis=1)))[:, None], strength[which], 0.0)
        return c * (2.0 + d @ AXIS_A)[:, None]

    return incoming


@SUITE.test("final gathering: normals along every axis sign, an incoming radiance that varies from point to point "
            "and is zero at some", points=2, uses=("final_gather",), stats=2, visibility="hidden", timeout=30)
def gather_domain(student, seed):
    point, normal, strength = _gather_domain(seed)
    rays = []
    e = student.final_gather(point, normal, _field_incoming(point, strength, rays), 10, np.random.default_rng(seed))
    r = np.concatenate(rays) if rays else np.zeros((0, 4))
    return {"E": e, "rays": r[:300_000]}


@gather_domain.judge
def _(out, seed, ctx):
    from .. import domain

    point, normal, strength = _gather_domain(seed)
    e, rays = out["E"], out["rays"]
    # ∫ (2 + ω · a) cos θ dω over the hemisphere of n = 2π + (2π/3) n · a.
    exact = strength * (2 * np.pi + 2 * np.pi / 3 * (normal @ AXIS_A))[:, None]
    dark = strength[:, 0] == 0
    if (e[dark] != 0).any():
        frac = (e[dark] != 0).mean()
        raise Fail(f"{100 * frac:.0f}% of the points whose incoming radiance is zero everywhere got light: the "
                   "radiance of another point's rays was averaged into theirs. If the rays are built with "
                   "np.repeat(point, n_rays, axis=0) (each point's rays together), reshape the answers as "
                   "(m, n_rays, 3); np.tile puts them point after point, which mixes the points up")
    if len(rays) == 0:
        raise Fail("final_gather never called incoming(origin, direction)")
    which, d = rays[:, 0].astype(int), rays[:, 1:]
    local = domain.local_directions(d, normal[which], "the gather rays")
    p_dir = direction_pvalue(local, lambda v: np.where(v[:, 2] > 0, v[:, 2] / np.pi, 0.0))
    ctx.require(p_dir, lambda: azimuth_hint(local, COSINE) or (
        f"the gather directions are not cosine-weighted about each point's normal when the normals point along every "
        f"axis and in between (chi-square p = {p_dir:.2g})"), "gather domain directions")
    lit = ~dark
    ratio = e[lit, 0] / exact[lit, 0]
    if not np.allclose(e[lit] / exact[lit], ratio[:, None], rtol=1e-6):
        raise Fail("the three channels of the gathered irradiance are not in the ratio of the incoming radiance's")
    p = mean_pvalue(ratio, 1.0)
    ctx.require(p, lambda: (f"with an incoming radiance that differs from point to point the gathered irradiance is "
                            f"{ratio.mean():.4f} times ∫ L cos θ dω on average, where 1 is expected (p = {p:.2g})"),
                "gather domain mean")
    return f"each point gathers its own radiance (p = {p:.2g}), directions right (p = {p_dir:.2g})"


def _direct_stream(student, rng):
    point, normal = _points(5, 100)
    return {"E": student.direct_irradiance(point, normal, CORNER, EDGE_U, EDGE_V, L_E, _open, 4, rng)}


def _gather_stream(student, rng):
    incoming, _ = _recorder()
    point = np.zeros((100, 3))
    return {"E": student.final_gather(point, np.tile(NORMAL_G, (100, 1)), incoming, 4, rng)}


declare_stream_test(SUITE, "direct_stream", "direct light: random numbers from the rng it is given",
                    ("direct_irradiance",), _direct_stream, what="irradiance")
declare_stream_test(SUITE, "gather_stream", "final gathering: random numbers from the rng it is given",
                    ("final_gather",), _gather_stream, what="irradiance")
