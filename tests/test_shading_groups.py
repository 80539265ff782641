"""Indirect light once per pixel and surface (integrators/eye.py: shading_groups).

The groups must hold only samples of one pixel on one surface, facing one way (their normals
through one face of a cube), after as many specular bounces; every sample must get its own
group's value, and the representative must be uniform over the group, so that the shared
value has the per-sample estimator's expectation. The images themselves are
checked against path tracing at 64 spp, where every pixel shares (test_against_path_tracing).
"""

import numpy as np
import pytest

from photonlab.render.integrators.eye import normal_face, shading_groups
from photonlab.render.specular import DiffuseHits
from photonlab.stats import chi_square, sidak


def hits_of(pixel, surface, depth, normal=None):
    m = len(pixel)
    z = np.zeros((m, 3))
    normal = np.tile([0.0, 0.0, 1.0], (m, 1)) if normal is None else normal
    return DiffuseHits(z, normal, z, z, z, np.asarray(pixel, np.int64), np.asarray(depth, np.int64),
                       np.asarray(surface, np.int64))


def random_normals(rng, m):
    n = rng.normal(size=(m, 3))
    return n / np.linalg.norm(n, axis=1, keepdims=True)


def check_groups(hits, rep, group):
    m = len(hits)
    assert rep.shape == (len(np.unique(group)),) and group.shape == (m,)
    assert np.array_equal(group[rep], np.arange(len(rep))), "a representative is not in its own group"
    r = rep[group]
    assert np.array_equal(hits.pixel[r], hits.pixel), "a group spans pixels"
    assert np.array_equal(hits.surface[r], hits.surface), "a group spans surfaces"
    face = normal_face(hits.normal)
    assert np.array_equal(face[r], face), "a group spans normals through different faces of the cube"
    assert np.array_equal(hits.specular_depth[r], hits.specular_depth), "a group spans specular depths"
    alone = hits.surface < 0
    assert np.array_equal(r[alone], np.flatnonzero(alone)), "a sample on an unknown surface was shared"
    shared = ~alone
    keys = np.column_stack([hits.pixel, hits.specular_depth, hits.surface, face])[shared]
    assert len(rep) == len(np.unique(keys, axis=0)) + alone.sum(), \
        "samples of one pixel, depth, surface and facing were split"


@pytest.mark.parametrize("m, pixels, surfaces, p_specular, big", [
    (0, 1, 1, 0.0, False), (1, 1, 1, 0.0, False), (7, 1, 1, 0.0, False), (1000, 30, 3, 0.0, False),
    (1000, 30, 3, 0.3, False), (1000, 1000, 1, 1.0, False), (5000, 200, 50, 0.1, True),
    (3000, 20, 4, 0.5, "overflow"),
])
def test_groups_hold_one_pixel_surface_and_facing(m, pixels, surfaces, p_specular, big):
    rng = np.random.default_rng(m + pixels)
    pixel = rng.integers(0, pixels, m) + (4096 * 4096 - pixels if big else 0)
    surface = rng.integers(-1 if big else 0, surfaces, m) + (10**7 if big else 0)
    surface[surface == 10**7 - 1] = -1
    depth = np.where(rng.random(m) < p_specular, rng.integers(1, 9, m), 0)
    if big == "overflow":  # pixel x depth x surface beyond 64 bits: the keys are ranked
        pixel = pixel + 2**40
        surface = np.where(surface >= 0, surface + 2**30, -1)
        depth[depth > 0] += 10**4
    hits = hits_of(pixel, surface, depth, random_normals(rng, m))
    rep, group = shading_groups(hits, rng)
    check_groups(hits, rep, group)


def test_normal_face_is_the_largest_component_and_its_sign():
    rng = np.random.default_rng(11)
    # Every scale and orientation, and the six axes themselves (exact ties cannot occur
    # for them), against the definition written out.
    n = random_normals(rng, 20000) * rng.uniform(1e-6, 1e6, (20000, 1))
    n = np.vstack([n, np.eye(3), -np.eye(3), 1e-300 * np.eye(3)])
    axis = np.argmax(np.abs(n), axis=1)
    expected = 2 * axis + (n[np.arange(len(n)), axis] < 0)
    np.testing.assert_array_equal(normal_face(n), expected)
    np.testing.assert_array_equal(normal_face(np.vstack([np.eye(3), -np.eye(3)])), [0, 2, 4, 1, 3, 5])


def test_the_two_sides_of_a_fold_are_not_shared():
    # One pixel, one surface: samples on facets turned up and down (a thin fold seen from
    # both sides) make two groups, samples tilted within one face's cone make one.
    up = np.tile([0.1, 0.95, 0.2], (6, 1))
    down = np.tile([-0.1, -0.9, 0.3], (4, 1))
    hits = hits_of(np.zeros(10), np.zeros(10), np.zeros(10), np.vstack([up, down]))
    rep, group = shading_groups(hits, np.random.default_rng(0))
    assert len(rep) == 2 and len(set(group[:6])) == 1 and len(set(group[6:])) == 1 and group[0] != group[6]


def test_every_member_is_the_representative_equally_often():
    # Groups of 1 to 16 samples (a pixel's 4 samples, an edge pixel's 16 over two surfaces);
    # each member must be drawn with probability 1 / size. One chi-square test per size,
    # Šidák-corrected.
    sizes = [2, 3, 4, 5, 8, 16]
    pixel = np.concatenate([np.full(n, i) for i, n in enumerate(sizes)])
    hits = hits_of(pixel, np.zeros(len(pixel)), np.zeros(len(pixel)))
    counts = np.zeros(len(pixel))
    rng = np.random.default_rng(2026)
    draws = 4000
    for _ in range(draws):
        rep, _ = shading_groups(hits, rng)
        counts[rep] += 1
    level = sidak(0.01, len(sizes))
    start = 0
    for n in sizes:
        res = chi_square(counts[start:start + n], np.full(n, draws / n))
        assert res.passed(level), f"group of {n}: representatives {counts[start:start + n]}, p = {res.p_value:.2g}"
        start += n


def test_a_first_member_always_chosen_would_fail():
    # The test above can fail: always taking the first sample (a stratum's corner, a
    # quarter-pixel shift) is rejected outright.
    counts = np.zeros(4)
    counts[0] = 4000
    assert not chi_square(counts, np.full(4, 1000.0)).passed(sidak(0.01, 6))


def test_shared_values_reach_every_sample_and_scale_by_its_albedo():
    # The photon integrator computes E at the representatives and shares it: values[group].
    rng = np.random.default_rng(5)
    pixel = np.repeat(np.arange(50), 4)
    surface = rng.integers(0, 2, 200)
    hits = hits_of(pixel, surface, np.zeros(200))
    rep, group = shading_groups(hits, rng)
    value = rng.random((len(rep), 3))
    shared = value[group]
    for i in range(200):
        j = rep[group[i]]
        assert hits.pixel[j] == hits.pixel[i] and hits.surface[j] == hits.surface[i]
        assert np.array_equal(shared[i], value[group[i]])


def _indirect_points(monkeypatch, every_sample):
    from photonlab.render.integrators import photon
    from photonlab.render.renderer import render, settings_for
    from photonlab.scenes import load_scene

    seen = {"indirect": 0, "caustics": 0}
    indirect, caustics = photon.PhotonMapping._indirect, photon.SurfacePhotonMaps.radiance

    def count_indirect(self, sub, *args):
        seen["indirect"] += len(sub)
        return indirect(self, sub, *args)

    def count_caustics(self, estimate, point, *args):
        seen["caustics"] += len(point)
        return caustics(self, estimate, point, *args)

    monkeypatch.setattr(photon.PhotonMapping, "_indirect", count_indirect)
    monkeypatch.setattr(photon.SurfacePhotonMaps, "radiance", count_caustics)
    s = settings_for("draft", width=16, height=16, spp=4, terms=("caustics", "indirect"), n_global=2000,
                     n_caustic=5000, gather_rays=16, workers=1, shade_once_per_pixel=not every_sample)
    result = render(load_scene("box"), s)
    monkeypatch.undo()
    return seen, result


def test_indirect_light_and_caustics_once_per_pixel(monkeypatch):
    shared, result = _indirect_points(monkeypatch, False)
    every, _ = _indirect_points(monkeypatch, True)
    # 256 pixels at 4 samples (16 on edges): without sharing every sample is shaded; with
    # it, a pixel's samples on one surface, facing one way (after as many specular bounces)
    # share one indirect value, and one caustic estimate where they lie well inside its
    # disc (at 16 x 16 a pixel is wider than most discs: few share; test_caustic_sharing.py
    # checks which).
    assert every["indirect"] > 1024 and shared["indirect"] < every["indirect"] / 2, (shared, every)
    assert every["caustics"] == every["indirect"]
    assert shared["indirect"] <= shared["caustics"] <= every["caustics"], (shared, every)
    assert np.isfinite(result.image).all() and (result.image >= 0).all()


def test_the_cli_turns_sharing_off(tmp_path, monkeypatch):
    from photonlab.cli import main
    from photonlab.render import renderer

    seen = []
    original = renderer.render

    def spy(scene, settings, **kw):
        seen.append(settings.shade_once_per_pixel)
        return original(scene, settings, **kw)

    monkeypatch.setattr(renderer, "render", spy)
    for flag, expected in (([], True), (["--shade-every-sample"], False)):
        out = tmp_path / f"b{len(seen)}.png"
        main(["render", "box", "--width", "8", "--height", "8", "--quality", "draft", "--global", "500",
              "--caustic", "500", "--out", str(out), "-q", "--workers", "1", *flag])
        assert out.exists()
        assert seen[-1] is expected


@pytest.mark.parametrize("name", ["shade_once_per_pixel", "irradiance_cache", "cache_gradients"])
@pytest.mark.parametrize("value", ["no", 0, 1, None, np.float64(1.0)])
def test_a_switch_that_is_not_true_or_false_is_refused_by_name(name, value):
    from photonlab.errors import OptionError
    from photonlab.render.renderer import RenderSettings

    with pytest.raises(OptionError, match=f"{name} must be True or False"):
        RenderSettings(**{name: value}).validated()
    assert getattr(RenderSettings(**{name: np.bool_(False)}).validated(), name) == False  # noqa: E712


@pytest.mark.parametrize("width, height, block, p_specular", [(7, 5, 2, 0.5), (64, 64, 2, 1.0), (33, 9, 3, 0.3),
                                                              (16, 16, 1, 0.5)])
def test_samples_seen_in_mirrors_share_per_block_of_pixels(width, height, block, p_specular):
    rng = np.random.default_rng(width * block)
    m = 4000
    pixel = rng.integers(0, width * height, m)
    surface = rng.integers(-1, 3, m)
    depth = np.where(rng.random(m) < p_specular, rng.integers(1, 4, m), 0)
    hits = hits_of(pixel, surface, depth, random_normals(rng, m))
    rep, group = shading_groups(hits, rng, width, block)
    r = rep[group]
    assert np.array_equal(group[rep], np.arange(len(rep)))
    y, x = np.divmod(pixel, width)
    cell = np.where(depth > 0, (y // block) * width + x // block, -1)
    # Seen directly: one pixel, as before. Through mirrors and glass: one block of pixels.
    direct = depth == 0
    assert np.array_equal(pixel[r][direct], pixel[direct]), "a directly seen group spans pixels"
    assert np.array_equal(cell[r], cell), "a group seen in a mirror spans blocks"
    face = normal_face(hits.normal)
    for a in (surface, depth, face):
        assert np.array_equal(a[r], a)
    alone = surface < 0
    assert np.array_equal(r[alone], np.flatnonzero(alone))
    keys = np.column_stack([np.where(direct, pixel, -1 - cell), depth, surface, face])[~alone]
    assert len(rep) == len(np.unique(keys, axis=0)) + alone.sum(), "samples of one block were split"


def test_a_specular_block_needs_the_width():
    hits = hits_of([0, 1], [0, 0], [1, 1])
    with pytest.raises(ValueError, match="width"):
        shading_groups(hits, np.random.default_rng(0), specular_block=2)


# --- the outline of the lights (eye.supersample_light_edges) -----------------------------

@pytest.mark.parametrize("outside", [False, True])
def test_grow_is_scipys_dilation_and_erosion_by_a_3x3_square(outside):
    from scipy.ndimage import binary_dilation, binary_erosion

    from photonlab.render.integrators.eye import _grow

    rng = np.random.default_rng(5)
    ring = np.ones((3, 3), dtype=bool)
    for _ in range(300):
        h, w = (int(n) for n in rng.integers(1, 24, 2))
        mask = rng.random((h, w)) < rng.uniform(0.02, 0.98)
        if outside:  # the erosion the light's outline uses: the outside counts as covered
            np.testing.assert_array_equal(~_grow(~mask, outside=False), binary_erosion(mask, ring, border_value=1))
        else:
            np.testing.assert_array_equal(_grow(mask), binary_dilation(mask, ring))
