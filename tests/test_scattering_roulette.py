"""Reflection, refraction, Fresnel and Russian roulette against their formulas."""

import numpy as np

from photonlab.stages.roulette import ABSORB, REFLECT, TRANSMIT, russian_roulette
from photonlab.stages.sampling import rejection_sphere
from photonlab.stages.scattering import fresnel, reflect, refract
from photonlab.stats import chi_square


def incoming_and_normals(rng, n=1000):
    normal = rejection_sphere(n, rng)
    d = rejection_sphere(n, rng)
    d = np.where((np.einsum("ij,ij->i", d, normal) > 0)[:, None], -d, d)
    return d, normal


def test_reflect_is_the_slide_formula(rng):
    d, n = incoming_and_normals(rng)
    r = reflect(d, n)
    assert np.allclose(r, -2 * np.einsum("ij,ij->i", d, n)[:, None] * n + d)
    # Angle of reflection equals angle of incidence, on the other side, in the same plane.
    assert np.allclose(np.einsum("ij,ij->i", r, n), -np.einsum("ij,ij->i", d, n))
    assert np.allclose(np.einsum("ij,ij->i", np.cross(d, n), r), 0, atol=1e-12)


def test_refract_obeys_snell(rng):
    d, n = incoming_and_normals(rng)
    eta = np.full(len(d), 1 / 1.5)
    t, tir = refract(d, n, eta)
    assert not tir.any()
    sin_i = np.linalg.norm(np.cross(d, n), axis=1)
    sin_t = np.linalg.norm(np.cross(t, n), axis=1)
    assert np.allclose(sin_i * 1.0, sin_t * 1.5)
    assert (np.einsum("ij,ij->i", t, n) < 0).all(), "refracted ray must cross the surface"
    assert np.allclose(np.linalg.norm(t, axis=1), 1)


def test_total_internal_reflection(rng):
    d, n = incoming_and_normals(rng)
    eta = np.full(len(d), 1.5)
    t, tir = refract(d, n, eta)
    sin_i = np.linalg.norm(np.cross(d, n), axis=1)
    assert np.array_equal(tir, sin_i > 1 / 1.5)
    assert np.allclose(t[tir], reflect(d[tir], n[tir]))
    assert np.allclose(fresnel(np.sqrt(1 - sin_i[tir] ** 2), eta[tir]), 1.0)


def test_fresnel_known_values():
    n = 1.5
    assert np.isclose(fresnel(np.array([1.0]), np.array([1 / n]))[0], ((n - 1) / (n + 1)) ** 2)
    # Brewster's angle: the p-polarised part vanishes, F = r_s² / 2.
    tb = np.arctan(n)
    ct = np.cos(np.arcsin(np.sin(tb) / n))
    rs = (np.cos(tb) - n * ct) / (np.cos(tb) + n * ct)
    assert np.isclose(fresnel(np.array([np.cos(tb)]), np.array([1 / n]))[0], rs**2 / 2)
    assert np.isclose(fresnel(np.array([0.0]), np.array([1 / n]))[0], 1.0)
    # Reciprocity: the same F from either side of the interface.
    ci = np.linspace(0.05, 1, 50)
    ctr = np.sqrt(1 - (1 - ci**2) / n**2)
    assert np.allclose(fresnel(ci, np.full(50, 1 / n)), fresnel(ctr, np.full(50, n)))


def test_roulette_event_frequencies(rng):
    n = 200_000
    refl = np.tile([0.5, 0.3, 0.2], (n, 1))
    trans = np.tile([0.2, 0.2, 0.2], (n, 1))
    event, scale = russian_roulette(refl, trans, rng.random(n))
    counts = np.bincount(event, minlength=3)
    p = np.array([1 - 0.5 - 0.2, 0.5, 0.2])  # absorb, reflect (max channel), transmit
    assert chi_square(counts, n * p).p_value > 1e-4
    assert np.allclose(scale[event == REFLECT], [1.0, 0.6, 0.4])
    assert np.allclose(scale[event == TRANSMIT], 1.0)
    assert np.all(scale[event == ABSORB] == 0)


def test_roulette_keeps_power_for_grey_and_expectation_for_colour(rng):
    n = 100_000
    grey = np.full((n, 3), 0.5)
    event, scale = russian_roulette(grey, np.zeros((n, 3)), rng.random(n))
    assert np.all(scale[event == REFLECT] == 1.0), "grey reflectance: survivors keep their power"
    colour = np.tile([0.63, 0.065, 0.05], (n, 1))
    event, scale = russian_roulette(colour, np.zeros((n, 3)), rng.random(n))
    mean, se = scale.mean(axis=0), scale.std(axis=0) / np.sqrt(n)
    assert np.all(np.abs(mean - colour[0]) < 5 * se), "E[power scale] must equal the reflectance"
