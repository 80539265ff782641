"""Every sampler against its own pdf (chi-square, pooled bins, Šidák level).

Each warp of :mod:`photonlab.stages.sampling`, each light's emission and the BRDF sampler
stand beside a ``*_pdf`` function; :func:`photonlab.stats.chi2_direction_test` (the test the
grader uses too) draws from the sampler and bins against that pdf. All chi-square tests of
this module together reject a correct sampler with probability ALPHA; each is held to the
Šidák-corrected level.
"""

import numpy as np
import pytest

from photonlab.stages import emission, sampling
from photonlab.stages.aiming import _cones, aim_at_spheres
from photonlab.stages.brdf import sample_brdf, sample_brdf_pdf
from photonlab.stats import chi2_direction_test, chi2_directions, chi_square, sidak

ALPHA = 1e-3
N_CHI2_TESTS = 14  # the chi-square tests below, parametrised ones counted once each
LEVEL = sidak(ALPHA, N_CHI2_TESTS)
N = 200_000


def _passes(result):
    assert result.passed(LEVEL), f"chi-square p = {result.p_value:.3g} < {LEVEL:.3g} (dof {result.dof})"
    return result


def check_sampler(sample, pdf, rng, **bins):
    """``sample(n, rng)`` against ``pdf(local directions)``, the shared chi-square test."""
    return _passes(chi2_direction_test(sample, pdf, N, rng, **bins))


def check_directions(directions, pdf, axis=(0.0, 0.0, 1.0), **bins):
    """Directions already drawn (with origins and powers) against ``pdf`` about ``axis``."""
    return _passes(chi2_directions(directions, pdf, axis, **bins))


def warp(f, *args):
    """A sampler ``(n, rng) -> (n, 3)`` of a warp of two uniform numbers."""
    def sample(n, rng):
        u, v = rng.random((2, n))
        return f(u, v, *args)
    return sample


def test_rejection_sphere_is_uniform(rng):
    assert np.allclose(np.linalg.norm(sampling.rejection_sphere(1000, rng), axis=1), 1)
    check_sampler(sampling.rejection_sphere, lambda w: sampling.rejection_sphere_pdf(w[:, 2]), rng)


def test_uniform_cone_matches_its_pdf(rng):
    cos_max = np.cos(np.radians(50.0))
    check_sampler(warp(sampling.uniform_cone, cos_max), lambda w: sampling.uniform_cone_pdf(w[:, 2], cos_max), rng,
                  cos_range=(cos_max, 1.0))


@pytest.mark.parametrize("pdf, args", [
    (lambda z: sampling.cosine_hemisphere_pdf(z), ()),
    (lambda z: sampling.uniform_cone_pdf(z, 0.3), (0.3,)),
    (lambda z: sampling.uniform_cone_pdf(z, -1.0), (-1.0,)),
    (lambda z: sampling.phong_lobe_pdf(z, 20.0), (20.0,)),
    (lambda z: sampling.rejection_sphere_pdf(z), ()),
], ids=["cosine", "cone", "sphere-cone", "phong", "sphere"])
def test_warp_pdfs_integrate_to_one(pdf, args):
    # ∫ p dω = 2π ∫ p(cos θ) d(cos θ): a midpoint rule fine enough for cos^20.
    z = -1 + (np.arange(200_000) + 0.5) * (2 / 200_000)
    assert abs(2 * np.pi * pdf(z).sum() * (2 / 200_000) - 1) < 1e-3


def test_stratified_square_fills_its_strata_and_has_unit_density(rng):
    pts = sampling.stratified_square(50, 9, rng)
    cells = (pts[:, :9] * 3).astype(int)
    assert all(len(set(map(tuple, c))) == 9 for c in cells)
    assert np.all(sampling.stratified_square_pdf(pts) == 1.0)
    assert sampling.stratified_square_pdf(np.array([1.5, 0.5])) == 0.0


def test_point_emission_directions_and_power(rng):
    flux = np.array([3.0, 2.0, 1.0])
    o, d, p = emission.point_emission(np.array([1.0, 2.0, 3.0]), flux, N, rng)
    assert np.allclose(o, [1, 2, 3]) and np.allclose(p, flux / N)
    check_directions(d, emission.point_emission_pdf)


def test_cosine_hemisphere_is_cosine_weighted(rng):
    check_sampler(warp(sampling.cosine_hemisphere), lambda w: sampling.cosine_hemisphere_pdf(w[:, 2]), rng)


def test_square_emission_directions_positions_and_power(rng):
    corner, eu, ev = np.array([0.0, 5.0, 0.0]), np.array([2.0, 0, 0]), np.array([0, 0, 1.0])
    flux = np.array([1.0, 1.0, 1.0])
    o, d, p = emission.square_emission(corner, eu, ev, flux, N, rng)
    normal = np.cross(eu, ev)  # (0, -2, 0): emits downwards
    check_directions(d, lambda w: sampling.cosine_hemisphere_pdf(w[:, 2]), axis=normal)
    # The light's own pdf, in world directions, is the warp's about its normal.
    assert np.allclose(emission.square_emission_pdf(d, eu, ev), -d[:, 1] / np.pi)
    assert np.allclose(p.sum(axis=0), flux)
    h, _, _ = np.histogram2d(o[:, 0], o[:, 2], bins=(10, 10), range=((0, 2), (0, 1)))
    r = chi_square(h, np.full_like(h, N / 100))
    assert r.passed(LEVEL), f"positions not uniform on the square (p = {r.p_value:.3g})"
    assert np.allclose(o[:, 1], 5.0)


def test_spot_emission_is_uniform_in_its_cone(rng):
    axis, cutoff = np.array([0.0, -1.0, 0.0]), 30.0
    cos_c = np.cos(np.radians(cutoff))
    _, d, _ = emission.spot_emission(np.zeros(3), axis, cutoff, np.ones(3), N, rng)
    check_directions(d, lambda w: sampling.uniform_cone_pdf(w[:, 2], cos_c), axis=axis, cos_range=(cos_c, 1.0))
    assert np.allclose(emission.spot_emission_pdf(d, axis, cutoff), 1 / (2 * np.pi * (1 - cos_c)))
    assert emission.spot_emission_pdf(-axis[None], axis, cutoff)[0] == 0.0


def test_sky_emission_is_uniform_over_the_lower_hemisphere(rng):
    up = np.array([0.0, 1.0, 0.0])
    _, d, _ = emission.sky_emission(np.ones(3), up, np.zeros(3), 10.0, N, rng)
    check_directions(d, lambda w: sampling.uniform_cone_pdf(w[:, 2], 0.0), axis=-up, cos_range=(0.0, 1.0))
    assert np.allclose(emission.sky_emission_pdf(d, up), 1 / (2 * np.pi))


def test_sun_emission_positions_uniform_on_disk(rng):
    direction = np.array([0.0, -1.0, 0.0])
    o, d, p = emission.sun_emission(direction, np.array([2.0, 2.0, 2.0]), np.zeros(3), 10.0, N, rng)
    assert np.allclose(d, direction)
    assert np.allclose(p.sum(axis=0), 2.0 * np.pi * 100)
    r2 = (o[:, 0] ** 2 + o[:, 2] ** 2) / 100
    h, _ = np.histogram(r2, bins=20, range=(0, 1))
    assert chi_square(h, np.full(20, N / 20)).passed(LEVEL)


@pytest.mark.parametrize("exponent", [1.0, 20.0])
def test_phong_lobe_density(rng, exponent):
    u, v = rng.random((2, N))
    d = sampling.phong_lobe(u, v, np.full(N, exponent))
    check_directions(d, lambda w: sampling.phong_lobe_pdf(w[:, 2], exponent), n_theta=32)


def test_brdf_diffuse_component_is_cosine_about_the_normal(rng):
    normal = np.tile([0.0, 1.0, 0.0], (N, 1))
    incoming = np.tile(np.array([1.0, -1.0, 0.0]) / np.sqrt(2), (N, 1))
    albedo = np.tile([0.5, 0.5, 0.5], (N, 1))
    d, scale, spec = sample_brdf(incoming, normal, albedo, 0 * albedo, np.tile([1.0, 0.0], (N, 1)),
                                 np.full(N, np.inf), rng)
    assert not spec.any() and np.allclose(scale, 1.0)
    check_directions(d, lambda w: sampling.cosine_hemisphere_pdf(w[:, 2]), axis=[0, 1, 0])


def test_brdf_glossy_mixture_matches_its_pdf(rng):
    # Normal +z, so local directions about the default axis are world directions; the
    # lobe leans off the normal and partly below the surface, where the pdf still counts it.
    normal = np.tile([0.0, 0.0, 1.0], (N, 1))
    incoming = np.tile(np.array([1.0, 0.0, -1.0]) / np.sqrt(2), (N, 1))
    albedo = np.tile([0.4, 0.4, 0.4], (N, 1))
    weights, exponent = np.tile([0.6, 0.4], (N, 1)), np.full(N, 8.0)

    def sample(n, rng):
        return sample_brdf(incoming, normal, albedo, albedo, weights, exponent, rng)[0]

    def pdf(w):
        k = len(w)
        return sample_brdf_pdf(w, np.broadcast_to(incoming[0], (k, 3)), np.broadcast_to(normal[0], (k, 3)),
                               np.broadcast_to(weights[0], (k, 2)), np.full(k, exponent[0]))

    check_sampler(sample, pdf, rng, n_theta=32)


def test_brdf_mixture_chooses_by_weights_and_keeps_expectation(rng):
    n = N
    normal = np.tile([0.0, 0.0, 1.0], (n, 1))
    incoming = np.tile([0.0, 0.0, -1.0], (n, 1))
    a_d, a_s = np.tile([0.3, 0.2, 0.1], (n, 1)), np.tile([0.2, 0.2, 0.2], (n, 1))
    w = np.tile([0.7, 0.3], (n, 1))
    d, scale, spec = sample_brdf(incoming, normal, a_d, a_s, w, np.full(n, np.inf), rng)
    k = spec.sum()
    # Binomial count of specular choices: within 4.5 standard deviations of n·w2/(w1+w2).
    assert abs(k - 0.3 * n) < 4.5 * np.sqrt(n * 0.3 * 0.7)
    assert np.allclose(d[spec], [0, 0, 1])
    # E[scale] over the component choice is A_i / (A_d + A_s) summed: one per channel.
    mean = scale.mean(axis=0)
    sd = scale.std(axis=0) / np.sqrt(n)
    assert np.all(np.abs(mean - 1.0) < 5 * sd)


def test_aimed_directions_fill_one_cone_uniformly(rng):
    center, radius = np.array([[1.0, 2.0, 5.0]]), np.array([1.5])
    d, q = aim_at_spheres(np.zeros((N, 3)), center, radius, rng)
    cos_max = np.sqrt(1 - radius[0] ** 2 / (center[0] @ center[0]))
    assert np.allclose(q, 1 / (2 * np.pi * (1 - cos_max)))
    check_directions(d, lambda w: sampling.uniform_cone_pdf(w[:, 2], cos_max), axis=center[0],
                     cos_range=(cos_max, 1.0))


def test_aimed_density_is_right_where_cones_overlap(rng):
    # E_q[1 / q(ω)] is the solid angle of the union of the cones; estimate that union
    # independently with uniform directions and compare within both standard errors.
    centers = np.array([[0.0, 0.0, 5.0], [2.0, 0.0, 4.5]])
    radii = np.array([1.5, 1.0])
    _, q = aim_at_spheres(np.zeros((N, 3)), centers, radii, rng)
    est = (1 / q).mean()
    se = (1 / q).std() / np.sqrt(N)
    u = sampling.rejection_sphere(4 * N, rng)
    axis, cos_max = _cones(np.zeros((len(u), 3)), centers, radii)
    inside = (np.einsum("nkj,nj->nk", axis, u) >= cos_max).any(axis=1)
    union = 4 * np.pi * inside.mean()
    se_union = 4 * np.pi * np.sqrt(inside.mean() * (1 - inside.mean()) / len(u))
    assert abs(est - union) < 4.5 * np.hypot(se, se_union)
