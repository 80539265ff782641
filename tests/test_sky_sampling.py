"""The sky's tabulated directions (:mod:`photonlab.stages.sky_sampling`) and the sky's
irradiance estimated with them (``SkyLight.direct_irradiance``)."""

import numpy as np

from photonlab.scenes.model import SkyLight
from photonlab.scenes.procedural.sky import PreethamSky
from photonlab.stages.sky_sampling import sky_table_pdf, sky_table_sample, tabulate_sky
from photonlab.stats import chi2_directions


def _evening_sky(up=(0.0, 1.0, 0.0)):
    """Preetham's sky with the sun 9° high (the Mies house at 6 pm), about ``up``."""
    up = np.asarray(up, dtype=float)
    side = np.array([1.0, 0.0, 0.0]) if abs(up[0]) < 0.9 else np.array([0.0, 0.0, 1.0])
    side -= (side @ up) * up
    to_sun = np.cos(np.radians(9.0)) * side / np.linalg.norm(side) + np.sin(np.radians(9.0)) * up
    return PreethamSky(to_sun, 2.2, up)


def test_table_samples_follow_its_pdf(rng):
    sky = _evening_sky(up=(0.0, 0.0, 1.0))    # local frame = world frame for the test
    table = tabulate_sky(sky, sky.up, n_u=16, n_phi=32)
    d, p = sky_table_sample(table, *rng.random((2, 100_000)))
    assert np.allclose(np.linalg.norm(d, axis=1), 1.0) and (d[:, 2] >= 0).all()
    assert np.array_equal(p, sky_table_pdf(table, d))
    result = chi2_directions(d, lambda local: sky_table_pdf(table, local), (0.0, 0.0, 1.0), n_theta=16, n_phi=32)
    assert result.passed(1e-3), result.p_value
    # A density over the hemisphere: E[1 / p] is its solid angle.
    assert abs((1 / p).mean() / (2 * np.pi) - 1) < 0.02
    # Most of the table's rays go where the sky is bright (towards the low sun).
    assert (d @ sky.to_sun > 0.5).mean() > 0.4


def _light(sky):
    return SkyLight(sky.uniform_equivalent(), sky.up, distribution=sky)


def _open(origin, direction, distance):
    return np.ones(len(origin), dtype=bool)


def test_sky_irradiance_is_unbiased_and_less_noisy_than_cosine_rays(rng):
    """On a horizontal and a vertical (sun-facing and shaded) open surface the estimate
    averages to the sky's integral; its spread is below cosine-weighted rays'."""
    sky = _evening_sky()
    light = _light(sky)
    facing = -np.array([sky.to_sun[0], 0.0, sky.to_sun[2]]) / np.hypot(sky.to_sun[0], sky.to_sun[2])
    normals = np.array([[0.0, 1.0, 0.0], -facing, facing])
    # The reference: a fine midpoint rule over the upper hemisphere.
    th = (np.arange(128) + 0.5) / 128 * np.pi / 2
    ph = (np.arange(512) + 0.5) / 512 * 2 * np.pi
    tt, pp = (a.ravel() for a in np.meshgrid(th, ph, indexing="ij"))
    d = np.stack([np.sin(tt) * np.cos(pp), np.cos(tt), np.sin(tt) * np.sin(pp)], axis=1)
    w = np.sin(tt) * (np.pi / 2 / 128) * (2 * np.pi / 512)
    lum = np.array([0.2126, 0.7152, 0.0722])
    radiance = sky(d) @ lum
    reference = [(radiance * np.maximum(d @ n, 0) * w).sum() for n in normals]
    reps = 400
    point = np.zeros((len(normals) * reps, 3))
    normal = np.repeat(normals, reps, axis=0)
    e = light.direct_irradiance(point, normal, _open, 16, rng, None, None, None) @ lum
    e = e.reshape(len(normals), reps)
    assert np.allclose(e.mean(axis=1), reference, rtol=0.03), (e.mean(axis=1), reference)
    # Cosine-weighted rays alone (the uniform sky's estimator) on the same surfaces.
    from photonlab.stages.sampling import cosine_hemisphere, to_world

    u = rng.random((len(normal) * 16, 2))
    dc = to_world(cosine_hemisphere(u[:, 0], u[:, 1]), np.repeat(normal, 16, axis=0))
    cos_only = (np.pi * (sky(dc) @ lum) * (dc[:, 1] > 0)).reshape(len(normals), reps, 16).mean(axis=2)
    assert (e.std(axis=1) < 0.8 * cos_only.std(axis=1)).all(), (e.std(axis=1), cos_only.std(axis=1))


def test_stratified_grid_gives_every_sample_a_stratum(rng):
    from photonlab.stages.sampling import stratified_grid, stratified_square

    g = stratified_grid(500, 8, rng)                     # 2 × 4 strata
    cell = np.floor(g * [2, 4]).astype(int)
    ids = cell[..., 0] * 4 + cell[..., 1]
    assert (np.sort(ids, axis=1) == np.arange(8)).all()
    # A square count draws what stratified_square draws.
    a = stratified_grid(4, 16, np.random.default_rng(3))
    assert np.array_equal(a, stratified_square(4, 16, np.random.default_rng(3)))
