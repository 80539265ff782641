"""Every sampler against its analytic density (chi-square, pooled bins, Šidák level).

All chi-square tests of this module together reject a correct sampler with probability
ALPHA; each is held to the Šidák-corrected level.
"""

import numpy as np
import pytest

from photonlab.stages import emission, sampling
from photonlab.stages.aiming import _cones, aim_at_spheres
from photonlab.stages.brdf import sample_brdf
from photonlab.stats import chi_square, expected_sphere_bins, sidak, sphere_bins

ALPHA = 1e-3
N_CHI2_TESTS = 13
LEVEL = sidak(ALPHA, N_CHI2_TESTS)
N = 200_000


def check_directions(directions, pdf, axis=None, n_theta=16, n_phi=32, resolution=8, cos_range=(-1, 1)):
    observed = sphere_bins(directions, n_theta, n_phi, axis=axis, cos_range=cos_range)
    assert observed.sum() == len(directions), "samples outside the binned range"
    expected = expected_sphere_bins(pdf, len(directions), n_theta, n_phi, resolution, cos_range)
    result = chi_square(observed, expected)
    assert result.passed(LEVEL), f"chi-square p = {result.p_value:.3g} < {LEVEL:.3g} (dof {result.dof})"
    return result


def test_rejection_sphere_is_uniform(rng):
    d = sampling.rejection_sphere(N, rng)
    assert np.allclose(np.linalg.norm(d, axis=1), 1)
    check_directions(d, lambda w: np.full(len(w), 1 / (4 * np.pi)))


def test_point_emission_directions_and_power(rng):
    flux = np.array([3.0, 2.0, 1.0])
    o, d, p = emission.point_emission(np.array([1.0, 2.0, 3.0]), flux, N, rng)
    assert np.allclose(o, [1, 2, 3]) and np.allclose(p, flux / N)
    check_directions(d, lambda w: np.full(len(w), 1 / (4 * np.pi)))


def test_cosine_hemisphere_is_cosine_weighted(rng):
    u, v = rng.random((2, N))
    check_directions(sampling.cosine_hemisphere(u, v), lambda w: np.maximum(w[:, 2], 0) / np.pi)


def test_square_emission_directions_positions_and_power(rng):
    corner, eu, ev = np.array([0.0, 5.0, 0.0]), np.array([2.0, 0, 0]), np.array([0, 0, 1.0])
    flux = np.array([1.0, 1.0, 1.0])
    o, d, p = emission.square_emission(corner, eu, ev, flux, N, rng)
    normal = np.cross(eu, ev)  # (0, -2, 0): emits downwards
    check_directions(d, lambda w: np.maximum(w[:, 2], 0) / np.pi, axis=normal)
    assert np.allclose(p.sum(axis=0), flux)
    h, _, _ = np.histogram2d(o[:, 0], o[:, 2], bins=(10, 10), range=((0, 2), (0, 1)))
    r = chi_square(h, np.full_like(h, N / 100))
    assert r.passed(LEVEL), f"positions not uniform on the square (p = {r.p_value:.3g})"
    assert np.allclose(o[:, 1], 5.0)


def test_spot_emission_is_uniform_in_its_cone(rng):
    axis, cutoff = np.array([0.0, -1.0, 0.0]), 30.0
    cos_c = np.cos(np.radians(cutoff))
    _, d, _ = emission.spot_emission(np.zeros(3), axis, cutoff, np.ones(3), N, rng)
    check_directions(d, lambda w: np.full(len(w), 1 / (2 * np.pi * (1 - cos_c))), axis=axis,
                     cos_range=(cos_c, 1.0))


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
    check_directions(d, lambda w: (exponent + 1) / (2 * np.pi) * np.maximum(w[:, 2], 0) ** exponent,
                     n_theta=32)


def test_brdf_diffuse_component_is_cosine_about_the_normal(rng):
    normal = np.tile([0.0, 1.0, 0.0], (N, 1))
    incoming = np.tile(np.array([1.0, -1.0, 0.0]) / np.sqrt(2), (N, 1))
    albedo = np.tile([0.5, 0.5, 0.5], (N, 1))
    d, scale, spec = sample_brdf(incoming, normal, albedo, 0 * albedo, np.tile([1.0, 0.0], (N, 1)),
                                 np.full(N, np.inf), rng)
    assert not spec.any() and np.allclose(scale, 1.0)
    check_directions(d, lambda w: np.maximum(w[:, 2], 0) / np.pi, axis=[0, 1, 0])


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
    check_directions(d, lambda w: np.full(len(w), q[0]), axis=center[0], cos_range=(cos_max, 1.0))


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
