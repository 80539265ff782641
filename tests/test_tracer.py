"""The tracing pass against analytic results: energy bookkeeping, a point light over a
plane, and the bookkeeping of emitted photons."""

import warnings

import numpy as np
import pytest
from conftest import closed_box, plane_with_point_light

from photonlab.scenes import parse_scene
from photonlab.stats import chi_square
from photonlab.tracer import trace_photons


def expected_second_moment(albedo, p_survive, terms=400):
    """E[S²] for the stored power per emitted photon of unit power in a closed box.

    A photon is stored at every bounce, its power multiplied by a = ρ / P at each survival
    (probability P): S = Σ_{k<K} a^k with P(K > k) = P^k. Then
    E[S²] = Σ_j Σ_k a^(j+k) P^max(j,k).
    """
    a = albedo / p_survive
    j, k = np.meshgrid(np.arange(terms), np.arange(terms), indexing="ij")
    return (a ** (j + k) * p_survive ** np.maximum(j, k)).sum()


@pytest.mark.parametrize("albedo", [(0.5, 0.5, 0.5), (0.8, 0.5, 0.2)])
def test_closed_box_stores_flux_over_one_minus_albedo(albedo):
    flux = np.array([10.0, 20.0, 30.0])
    light = {"type": "point", "position": [0.5, 0.5, 0.5], "flux": flux.tolist()}
    scene = closed_box(albedo, light)
    maps = trace_photons(scene, 60_000, rng=7)
    n_emitted = maps.global_map.emitted
    rho = np.array(albedo)
    expected = flux / (1 - rho)
    # Per emitted photon the stored power is Φ/N · S; its variance follows from E[S²].
    p = rho.max()
    var = np.array([expected_second_moment(r, p) for r in rho]) - (1 / (1 - rho)) ** 2
    sd = flux * np.sqrt(var / n_emitted)
    total = maps.global_map.power.sum(axis=0)
    assert np.all(np.abs(total - expected) < 4.5 * sd), (total, expected, sd)
    # Nothing escapes a closed box: every ray cast ends in a bounce.
    assert maps.rays == maps.bounces > 0


def test_point_light_over_a_plane_gives_the_analytic_irradiance():
    h, flux = 100.0, np.array([4.0, 4.0, 4.0]) * np.pi
    scene = plane_with_point_light(h, flux, half_size=2000.0)
    maps = trace_photons(scene, 200_000, rng=3)
    g = maps.global_map
    # A lone plane: photons reflected from it escape, so every stored photon is a direct hit.
    assert np.allclose(g.position[:, 1], 0, atol=1e-6)
    # Half the light goes up, and every photon the plane reflects flies off: rays that make
    # no bounce.
    assert maps.rays > 1.4 * maps.bounces
    r = np.hypot(g.position[:, 0], g.position[:, 2])
    edges = np.linspace(0, 400, 21)
    counts, _ = np.histogram(r, bins=edges)
    # Fraction of the light's photons landing in each annulus: ∫ E dA / Φ.
    frac = 0.5 * (h / np.hypot(h, edges[:-1]) - h / np.hypot(h, edges[1:]))
    result = chi_square(counts, g.emitted * frac)
    assert result.p_value > 1e-3, result
    # The irradiance estimate E = Σ Φ_p / area at the annuli, against Φ h / (4π (h² + r²)^{3/2}).
    power, _ = np.histogram(r, bins=edges, weights=g.power[:, 0])
    area = np.pi * (edges[1:] ** 2 - edges[:-1] ** 2)
    mid = 0.5 * (edges[1:] + edges[:-1])
    analytic = flux[0] * frac * g.emitted / g.emitted / area  # bin-averaged E
    assert np.allclose(analytic, flux[0] * h / (4 * np.pi * (h**2 + mid**2) ** 1.5), rtol=0.02)
    se = power / np.sqrt(np.maximum(counts, 1))
    assert np.all(np.abs(power / area - analytic) < 4.5 * se / area)


def test_same_seed_same_maps_and_power_follows_emitted():
    a = trace_photons("box", 5000, 2000, rng=11)
    b = trace_photons("box", 5000, 2000, rng=11)
    for m, n in ((a.global_map, b.global_map), (a.caustic_map, b.caustic_map)):
        assert np.array_equal(m.position, n.position) and np.array_equal(m.power, n.power)
    assert len(a.global_map) == 5000 and len(a.caustic_map) == 2000
    c = trace_photons("box", 5000, 2000, rng=12)
    assert not np.array_equal(a.global_map.position, c.global_map.position)
    # Direct hits carry Φ / N_emitted exactly (the light is grey-free RGB; check one channel ratio).
    from photonlab.scenes import load_scene

    flux = load_scene("box").lights[0].flux
    assert a.global_map.power[:, 0].max() <= flux[0] / a.global_map.emitted * (1 + 1e-9)
    assert np.isclose(a.global_map.power[0, 0], flux[0] / a.global_map.emitted)


def test_no_caustic_photons_asked_or_possible_returns_at_once():
    maps = trace_photons("box", 1000, 0, rng=0)
    assert len(maps.caustic_map) == 0 and maps.caustic_map.emitted == 0
    maps = trace_photons("cornell", 1000, 50_000, rng=0)
    assert len(maps.caustic_map) == 0


def test_light_that_reaches_nothing_warns_instead_of_hanging():
    scene = parse_scene({
        "name": "dark",
        "materials": {"floor": {"type": "diffuse", "reflectance": [0.5, 0.5, 0.5]}},
        "quads": [{"vertices": [[-1, 0, -1], [-1, 0, 1], [1, 0, 1], [1, 0, -1]], "material": "floor"}],
        "lights": [{"type": "spot", "position": [0, 1, 0], "direction": [0, 1, 0], "cutoff_deg": 20,
                    "flux": [1, 1, 1]}],
    })
    with pytest.warns(RuntimeWarning, match="no photon reached"):
        maps = trace_photons(scene, 10_000, rng=0)
    assert len(maps.global_map) == 0


def test_aimed_caustic_photons_are_unbiased():
    # The caustic pass aims at the specular objects and corrects the power; tracing the same
    # L S+ D paths without aiming (global-pass emission, caustic storage rule) must deliver
    # the same caustic power.
    from photonlab.pipeline import Pipeline
    from photonlab.scenes import load_scene
    from photonlab.tracer import emit_photons, trace_batch

    scene = load_scene("box")
    maps = trace_photons(scene, 0, 40_000, rng=5)
    aimed = maps.caustic_map.power.sum(axis=0)
    rng = np.random.default_rng(6)
    n = 400_000
    o, d, p = emit_photons(scene, Pipeline(), n, rng, aimed=False)
    (_, _, pw, *_), _, _ = trace_batch(scene, Pipeline(), o, d, p, rng, True, 1000)
    unaimed = pw.sum(axis=0)
    # Standard error of the unaimed sum: photons carry equal power, count is ~Poisson.
    se = unaimed / np.sqrt(len(pw))
    se_aimed = aimed / np.sqrt(len(maps.caustic_map)) * 2
    assert np.all(np.abs(aimed - unaimed) < 4.5 * np.hypot(se, se_aimed)), (aimed, unaimed)
