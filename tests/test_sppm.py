"""Progressive photon mapping: the update's invariants, the gathering, and the integrator on
a tiny image (the convergence on the Box is measured in lessons/11_progressive/README.md;
the slow test below repeats a short version of it)."""

import numpy as np
import pytest

from photonlab.errors import OptionError
from photonlab.render.integrators.sppm import gather_photons
from photonlab.render.renderer import render
from photonlab.render.specular import DiffuseHits
from photonlab.stages.progressive import sppm_radiance, sppm_update
from photonlab.tracer import StoredPhotons


def test_the_update_keeps_the_photon_density_and_the_flux_density():
    rng = np.random.default_rng(1)
    m = 200
    radius, count = rng.uniform(0.1, 2, m), rng.uniform(0, 50, m)
    flux, new_count = rng.uniform(0, 1, (m, 3)), rng.integers(1, 20, m).astype(float)
    new_flux = rng.uniform(0, 1, (m, 3))
    r, n, f = sppm_update(radius, count, flux, new_count, new_flux, 0.7)
    # N' / R'² = (N + M) / R²: the disk shrinks just enough that the kept photons are as
    # dense as all of them were; the flux density τ / R² goes the same way.
    np.testing.assert_allclose(n / r**2, (count + new_count) / radius**2, rtol=1e-12)
    np.testing.assert_allclose(f / r[:, None] ** 2, (flux + new_flux) / radius[:, None] ** 2, rtol=1e-12)
    assert (r < radius).all() and np.allclose(n, count + 0.7 * new_count)


def test_a_uniform_furnace_is_estimated_exactly_at_every_pass():
    # A flux density of exactly M photons per disk every pass: the estimate is the same
    # after every pass, whatever the radius has shrunk to, and equals the truth.
    radius, count, flux = np.array([1.0]), np.zeros(1), np.zeros((1, 3))
    density, per_pass = 10.0, 1000  # photons per unit area per pass, photons emitted per pass
    for k in range(1, 30):
        m = density * np.pi * radius**2  # the expected count, as a real number
        radius, count, flux = sppm_update(radius, count, flux, m, m[:, None] * np.ones(3), 0.7)
        np.testing.assert_allclose(sppm_radiance(flux, radius, k * per_pass), density / per_pass, rtol=1e-12)
    assert radius[0] < 0.6


def test_a_point_with_no_photon_keeps_its_radius():
    r, n, f = sppm_update(np.ones(2), np.zeros(2), np.zeros((2, 3)), np.array([0.0, 3.0]), np.zeros((2, 3)), 0.5)
    assert r[0] == 1.0 and np.isclose(r[1], np.sqrt(0.5)) and np.isfinite(f).all()


@pytest.mark.parametrize("chunk", [700, 20_000])
def test_gathering_counts_photons_within_the_radius_on_the_points_own_surface_and_side(chunk, monkeypatch):
    import photonlab.render.integrators.sppm as sppm

    monkeypatch.setattr(sppm, "GATHER_CHUNK", chunk)
    rng = np.random.default_rng(0)
    m, n = 50, 3000
    up = np.tile([0.0, 0.0, 1.0], (m, 1))
    points = DiffuseHits(np.column_stack([rng.uniform(0, 1, (m, 2)), np.zeros(m)]), up, np.zeros((m, 3)),
                         np.ones((m, 3)), np.ones((m, 3)), np.arange(m), np.zeros(m, int), np.zeros(m, int))
    pos = np.column_stack([rng.uniform(0, 1, (n, 2)), np.zeros(n)])
    normal = np.tile([0.0, 0.0, 1.0], (n, 1))
    normal[::5] *= -1                      # arrived on the other side
    surface = np.where(np.arange(n) % 7 == 0, 1, 0)   # stored on another object
    power = rng.uniform(0, 1, (n, 3))
    photons = StoredPhotons(pos, -normal, power, n, normal, np.ones(n, np.int32), surface)
    radius = rng.uniform(0.02, 0.1, m)
    count, got = gather_photons(points, radius, photons)
    d = np.linalg.norm(points.point[:, None] - pos[None], axis=2)
    inside = (d < radius[:, None]) & (normal[:, 2] > 0) & (surface == 0)
    np.testing.assert_array_equal(count, inside.sum(axis=1))
    np.testing.assert_allclose(got, inside.astype(float) @ power, rtol=1e-12)


def test_a_furnace_is_lit_half_by_the_shadow_rays_and_half_by_the_photons():
    # A point light in a grey sphere of albedo 1/2: the direct light is exactly half of the
    # radiance everywhere, the photons' bounces the other half.
    from test_render import furnace, furnace_radiance

    r = render(furnace(), method="sppm", width=12, height=12, spp=2, iterations=4, photons_per_iteration=20_000,
               light_samples=1, workers=1)
    expected = furnace_radiance()
    np.testing.assert_allclose(r.terms["direct"][..., 0], expected / 2, rtol=1e-4)
    assert abs(r.terms["photons"][..., 0].mean() / (expected / 2) - 1) < 0.03


def test_sppm_renders_a_tiny_box_with_both_parts():
    r = render("box", method="sppm", width=8, height=8, spp=1, iterations=2, photons_per_iteration=2000,
               light_samples=1, workers=1)
    assert set(r.terms) == {"direct", "photons"}
    assert np.isfinite(r.image).all() and (r.image >= 0).all()
    assert r.terms["photons"].sum() > 0 and r.terms["direct"].sum() > 0


@pytest.mark.parametrize("option, value", [("alpha", 1.0), ("alpha", 0.0), ("iterations", 0),
                                           ("photons_per_iteration", 0), ("initial_radius", -1.0)])
def test_bad_progressive_settings_are_refused(option, value):
    with pytest.raises(OptionError, match=option.replace("_", ".") if option != "photons_per_iteration" else "photons"):
        render("box", method="sppm", width=4, height=4, **{option: value})


@pytest.mark.slow
def test_sppm_approaches_path_tracing_on_the_box():
    path = render("box", method="path", width=16, height=16, spp=256, workers=1)
    sppm = render("box", method="sppm", width=16, height=16, spp=4, iterations=32, workers=1)
    lum = np.array([0.2126, 0.7152, 0.0722])
    assert abs((sppm.image @ lum).mean() / (path.image @ lum).mean() - 1) < 0.03


def _render_args(*argv):
    import argparse

    from photonlab.render import cli as render_cli

    parser = argparse.ArgumentParser()
    render_cli.register(parser.add_subparsers())
    return render_cli, parser.parse_args(["render", "box", *argv])


def test_progressive_options_are_parsed_and_other_methods_say_they_ignore_them():
    render_cli, args = _render_args("--method", "sppm", "--iterations", "8", "--photons-per-iteration", "5000",
                                    "--alpha", "0.6", "--initial-radius", "0.02")
    assert (args.iterations, args.photons_per_iteration, args.alpha, args.initial_radius) == (8, 5000, 0.6, 0.02)
    render_cli, args = _render_args("--method", "path", "--iterations", "8")
    with pytest.warns(UserWarning, match="--iterations ignored"):
        render_cli._warn_unused(args)
    with pytest.raises(SystemExit):
        _render_args("--method", "sppm", "--alpha", "1.5")
