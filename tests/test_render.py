"""The rendering pass against analytic results and against the path tracer.

- the radiance estimate on photons of known density, with every filter;
- the furnace: inside a closed diffuse sphere lit by a point light at its centre the
  irradiance is the same everywhere, E = Φ / (4π R² (1 − ρ)), so every pixel of a camera
  inside sees L = ρ E / π, by photon mapping and by path tracing alike;
- a point light over a plane: direct light by shadow rays, E = Φ h / (4π (h² + r²)^{3/2});
- ambient occlusion at the foot of a wall: exactly one half;
- the four terms add up, and each alone is what the full render holds.
"""

import numpy as np
import pytest
from conftest import plane_with_point_light

from photonlab.photonmap import PhotonMap
from photonlab.render.estimate import filter_weights, irradiance_estimate
from photonlab.scenes import parse_scene


def furnace(albedo=0.5, radius=100.0, flux=(40.0, 40.0, 40.0)):
    return parse_scene({
        "name": "furnace",
        "materials": {"inside": {"type": "diffuse", "reflectance": [albedo] * 3}},
        "spheres": [{"center": [0, 0, 0], "radius": radius, "material": "inside"}],
        "lights": [{"type": "point", "position": [0, 0, 0], "flux": list(flux)}],
        "camera": {"position": [0, 0, -50], "direction": [0, 0, 1], "up": [0, 1, 0], "fov_deg": 60},
    })


def furnace_radiance(albedo=0.5, radius=100.0, flux=40.0):
    return albedo / np.pi * flux / (4 * np.pi * radius**2 * (1 - albedo))


@pytest.mark.parametrize("kind,cone_k", [("none", 1), ("cone", 1), ("cone", 2), ("cone", 1.5), ("gaussian", 1)])
def test_estimate_of_a_uniform_photon_density_is_unbiased(rng, kind, cone_k):
    # Photons uniform on the unit square of z = 0, total power P: irradiance P / area.
    n, total = 400_000, 2.0
    pos = np.column_stack([rng.random(n), rng.random(n), np.zeros(n)])
    direction = np.tile([0.0, 0.0, -1.0], (n, 1))
    pm = PhotonMap(pos, direction, np.full((n, 3), total / n))
    q = np.column_stack([0.25 + 0.5 * rng.random(400), 0.25 + 0.5 * rng.random(400), np.zeros(400)])
    e, r = irradiance_estimate(pm, q, np.tile([0.0, 0.0, 1.0], (400, 1)), k=100, filter=kind, cone_k=cone_k)
    # Each estimate has relative sd about 1/sqrt(k); the mean of 400 of them is far tighter
    # (they overlap little), but the k-th-neighbour radius biases the plain estimate by a
    # factor k/(k-1) at most (the k-th photon sits on the disc's edge).
    mean = e[:, 0].mean()
    assert abs(mean / total - 1) < 0.03, mean


def test_unbiased_estimate_leaves_out_the_photon_the_disc_was_drawn_to(rng):
    """On a uniform density Jensen's sum of all k photons is k / (k − 1) times the irradiance
    (the k-th always lies on the rim); without the k-th, the mean is the irradiance. With k =
    20 the two differ by 5.3 %; 4 000 discs too small to overlap give the mean to 1/√(k·4000)
    ≈ 0.35 % (σ), and the test allows 5σ."""
    n, total, k, m = 400_000, 2.0, 20, 4000
    pos = np.column_stack([rng.random(n), rng.random(n), np.zeros(n)])
    pm = PhotonMap(pos, np.tile([0.0, 0.0, -1.0], (n, 1)), np.full((n, 3), total / n))
    q = np.column_stack([0.05 + 0.9 * rng.random(m), 0.05 + 0.9 * rng.random(m), np.zeros(m)])
    up = np.tile([0.0, 0.0, 1.0], (m, 1))
    sigma = 1.0 / np.sqrt(k * m)
    jensen = irradiance_estimate(pm, q, up, k)[0][:, 0].mean() / total
    unbiased, r = irradiance_estimate(pm, q, up, k, unbiased=True)
    assert abs(unbiased[:, 0].mean() / total - 1) < 5 * sigma
    assert abs(jensen - k / (k - 1)) < 5 * sigma
    # A disc of max_radius that holds fewer than k photons keeps them all.
    small = irradiance_estimate(pm, q[:5], up[:5], 10_000, max_radius=0.01, unbiased=True)[0]
    assert np.allclose(small, irradiance_estimate(pm, q[:5], up[:5], 10_000, max_radius=0.01)[0])


def test_cone_filter_normalisation_holds_for_every_k():
    # ∫ w dA / (π r²) over the disc must be 1 for the normalised weights.
    r = np.linspace(0, 1, 200_001)
    for k in (1.0, 1.1, 2.0, 5.0):
        w = filter_weights(r[None] ** 2, np.ones(1), "cone", k)[0]
        integral = np.trapezoid(w * 2 * r, r)
        assert abs(integral - 1) < 1e-4, (k, integral)
    w = filter_weights(r[None] ** 2, np.ones(1), "gaussian")[0]
    assert abs(np.trapezoid(w * 2 * r, r) - 1) < 0.01


def test_estimate_ignores_photons_from_behind(rng):
    n = 10_000
    pos = np.column_stack([rng.random(n), rng.random(n), np.zeros(n)])
    down = np.tile([0.0, 0.0, -1.0], (n, 1))
    pm = PhotonMap(pos, np.where((np.arange(n) % 2 == 0)[:, None], down, -down), np.full((n, 3), 1.0 / n))
    q = np.array([[0.5, 0.5, 0.0]])
    e_up, _ = irradiance_estimate(pm, q, np.array([[0.0, 0.0, 1.0]]), k=2000)
    e_down, _ = irradiance_estimate(pm, q, np.array([[0.0, 0.0, -1.0]]), k=2000)
    assert np.isclose(e_up[0, 0], e_down[0, 0], rtol=0.1)
    assert e_up[0, 0] < 0.6  # half the photons only, not all of them


def test_estimate_recovers_the_point_light_irradiance():
    from photonlab.tracer import trace_photons

    h, flux = 100.0, 4 * np.pi
    scene = plane_with_point_light(h, [flux] * 3, half_size=2000.0)
    g = trace_photons(scene, 400_000, rng=9).global_map
    pm = PhotonMap(g.position, g.direction, g.power)
    r = np.linspace(0, 120, 7)
    q = np.column_stack([r, np.zeros_like(r), np.zeros_like(r)])
    e, radius = irradiance_estimate(pm, q, np.tile([0.0, 1.0, 0.0], (len(r), 1)), k=400)
    analytic = flux * h / (4 * np.pi * (h**2 + r**2) ** 1.5)
    # Relative sd of a k-photon estimate is about 1/sqrt(k) = 5 %; the disc (radius ≈ 10 % of
    # h) adds a bias of under 1 % where the irradiance curves.
    assert np.all(np.abs(e[:, 0] / analytic - 1) < 4.5 / np.sqrt(400) + 0.01), e[:, 0] / analytic


def test_direct_light_of_a_point_light_over_a_plane_is_exact(rng):
    from photonlab.render.direct import irradiance_direct

    h, flux = 100.0, 4 * np.pi
    scene = plane_with_point_light(h, [flux] * 3, half_size=2000.0)
    r = np.linspace(0, 300, 13)
    p = np.column_stack([r, np.zeros_like(r), np.zeros_like(r)])
    e = irradiance_direct(scene, p, np.tile([0.0, 1.0, 0.0], (len(r), 1)), rng)
    assert np.allclose(e[:, 0], flux * h / (4 * np.pi * (h**2 + r**2) ** 1.5), rtol=1e-9)


def test_ambient_occlusion_at_the_foot_of_a_wall_is_one_half(rng):
    from photonlab.render.ao import scene_ambient_occlusion as ambient_occlusion

    scene = parse_scene({
        "name": "wall",
        "materials": {"w": {"type": "diffuse", "reflectance": [0.5] * 3}},
        "quads": [{"vertices": [[-1e4, 0, -1e4], [-1e4, 0, 1e4], [1e4, 0, 1e4], [1e4, 0, -1e4]], "material": "w"},
                  {"vertices": [[-1e4, 0, 0], [1e4, 0, 0], [1e4, 1e4, 0], [-1e4, 1e4, 0]], "material": "w"}],
        "lights": [{"type": "point", "position": [0, 1, -1], "flux": [1, 1, 1]}],
    })
    n = 50_000
    ao = ambient_occlusion(scene, np.tile([0.0, 1e-3, -1e-3], (1, 1)), np.array([[0.0, 1.0, 0.0]]), rng,
                           n_rays=n, max_distance=1e5)
    assert abs(ao[0] - 0.5) < 4.5 * np.sqrt(0.25 / n)
    open_ao = ambient_occlusion(scene, np.array([[0.0, 1e-3, -5e3]]), np.array([[0.0, 1.0, 0.0]]), rng,
                                n_rays=256, max_distance=10.0)
    assert open_ao[0] == 1.0


@pytest.mark.parametrize("method", ["photon", "path"])
def test_furnace_every_pixel_sees_the_analytic_radiance(method):
    from photonlab.render.renderer import render, settings_for

    expected = furnace_radiance()
    settings = settings_for("draft", width=24, height=24, spp=4, method=method, n_global=100_000, n_caustic=0)
    img = render(furnace(), settings).image
    # The path tracer is unbiased: its mean over 24·24·4 paths is within a few standard
    # errors (paths of a grey furnace have relative sd below 1). The photon map is biased
    # only by the estimate's blur, which a uniform irradiance does not have.
    assert abs(img[..., 0].mean() / expected - 1) < 0.03, img[..., 0].mean() / expected
    if method == "photon":
        assert np.abs(img[..., 0] / expected - 1).max() < 0.1


def test_terms_add_up_and_each_alone_matches():
    from photonlab.render.renderer import render, settings_for

    s = settings_for("draft", width=32, height=32, n_global=20_000, n_caustic=5_000, workers=1)
    full = render("box", s)
    assert set(full.terms) == {"direct", "specular", "caustics", "indirect"}
    assert np.allclose(full.image, sum(full.terms.values()), atol=1e-6)
    direct = render("box", s, terms=("direct",), maps=full.maps)
    assert np.allclose(direct.image, full.terms["direct"], rtol=1e-5, atol=1e-7)
    # The specular term lives on the two balls only: nothing of it on the back wall's pixels.
    assert full.terms["specular"][:8].max() == 0
    assert full.terms["caustics"].max() > 0 and full.terms["indirect"].min() >= 0


def test_global_method_and_ao_render():
    from photonlab.render.renderer import render, settings_for

    g = render("cornell", settings_for("draft", width=24, height=24, method="global", n_global=20_000))
    assert g.image.mean() > 0 and np.isfinite(g.image).all()
    ao = render("cornell", settings_for("draft", width=24, height=24, method="ao"))
    assert 0 < ao.image.mean() <= 1


def test_black_scene_warns_instead_of_hanging():
    from photonlab.render.renderer import render, settings_for

    dark = parse_scene({
        "name": "dark",
        "materials": {"f": {"type": "diffuse", "reflectance": [0.5] * 3}},
        "quads": [{"vertices": [[-1, 0, -1], [-1, 0, 1], [1, 0, 1], [1, 0, -1]], "material": "f"}],
        "lights": [{"type": "spot", "position": [0, 1, 0], "direction": [0, 1, 0], "cutoff_deg": 10,
                    "flux": [1, 1, 1]}],
        "camera": {"position": [0, 2, -3], "direction": [0, -0.5, 1], "up": [0, 1, 0], "fov_deg": 50},
    })
    with pytest.warns(RuntimeWarning, match="black"):
        r = render(dark, settings_for("draft", width=16, height=16, n_global=1000, n_caustic=0))
    assert r.image.max() == 0


@pytest.mark.parametrize("w,h,spp", [(512, 512, 256), (4096, 3, 70), (7, 5, 1000), (64, 64, 1)])
def test_path_tracing_tasks_are_bounded_and_cover_every_sample(w, h, spp):
    """Path tracing runs in tasks of at most PATH_RAYS_PER_TASK eye paths (bounded memory at
    any size and spp), and together they give every pixel exactly spp samples."""
    from photonlab.render.integrators.path import PATH_RAYS_PER_TASK, PathTracing
    from photonlab.render.renderer import RenderSettings

    s = RenderSettings(width=w, height=h, spp=spp, method="path").validated()
    tasks = PathTracing(None, s, None).tasks(np.random.SeedSequence(0))
    per_row = np.zeros(h, dtype=int)
    for t in tasks:
        assert (t.stop - t.start) * w * t.samples <= max(PATH_RAYS_PER_TASK, w)
        per_row[t.start:t.stop] += t.samples
    assert (per_row == spp).all()


def test_path_render_progress_counts_samples(monkeypatch):
    """The path tracer's progress bar advances by samples, to width x height x spp."""
    import photonlab.render.integrators.path as path
    import photonlab.render.renderer as renderer

    monkeypatch.setattr(path, "PATH_RAYS_PER_TASK", 256)
    seen = []

    class Bar:
        def __init__(self, total, **kw):
            seen.append(total)

        def update(self, n=1):
            seen.append(n)

        def close(self):
            pass

    import tqdm.auto

    monkeypatch.setattr(tqdm.auto, "tqdm", Bar)
    r = renderer.render("cornell", renderer.settings_for("draft", width=16, height=8, spp=6, method="path"),
                        progress=True, workers=1)
    assert r.image.max() > 0
    assert seen[0] == 16 * 8 * 6 and sum(seen[1:]) == seen[0] and len(seen) > 3


def test_precomputed_irradiance_is_the_same_on_any_number_of_workers(rng):
    from photonlab.render.gather import PrecomputedIrradiance
    from photonlab.render.parallel import map_forked
    from photonlab.tracer import StoredPhotons

    assert map_forked(lambda x: x * x, list(range(7)), 3) == [x * x for x in range(7)]
    n = 12_000
    stored = StoredPhotons(np.column_stack([rng.random((n, 2)), np.zeros(n)]), np.tile([0.0, 0.0, -1.0], (n, 1)),
                           rng.random((n, 3)) / n, n, normal=np.tile([0.0, 0.0, 1.0], (n, 1)),
                           bounces=np.ones(n, int), surface=np.zeros(n, int))
    one, two = (PrecomputedIrradiance(stored, 30, 0.2, 1, workers=w) for w in (1, 2))
    assert np.array_equal(one.irradiance, two.irradiance) and np.array_equal(one.radius, two.radius)
    assert one.irradiance.mean() > 0


def test_precomputed_irradiance_in_a_scene_corrects_edges_and_gathers_in_creases():
    """In the Cornell box: the discs that reach past the open front are corrected without a
    gather, those that meet a wall are gathered, and the result, shadow rays, probes and crease
    gathers included, is the same on one and on two workers."""
    from photonlab.render.gather import PrecomputedIrradiance
    from photonlab.scenes import load_scene
    from photonlab.tracer import trace_photons

    scene = load_scene("cornell")
    g = trace_photons(scene, 20_000, 0, rng=3).global_map
    kw = dict(k=50, max_radius=0.1 * scene.scale, stride=8, scene=scene, light_samples=4, rng=5, coverage_probes=16,
              crease_rays=16)
    one, two = (PrecomputedIrradiance(g, workers=w, **kw) for w in (1, 2))
    assert np.array_equal(one.irradiance, two.irradiance) and np.array_equal(one.crease, two.crease)
    front = one.points[:, 2] < 0.5 * one.radius
    assert (one.coverage[front] < 1).all() and not one.crease[front & (one.points[:, 0] > 100)
                                                             & (one.points[:, 0] < 450)
                                                             & (one.points[:, 1] > 100)
                                                             & (one.points[:, 1] < 450)].any()
    assert one.crease.any() and (one.coverage[~one.crease & ~front] <= 1).all()
    plain = PrecomputedIrradiance(g, workers=1, **{**kw, "coverage_probes": 0})
    assert (plain.coverage == 1).all() and not plain.crease.any()
    # Corrected, the front's points are brighter than the whole-disc estimate.
    assert one.irradiance[front].sum() > plain.irradiance[front].sum()
