"""The procedural scenes: fractal Box, Little Matterhorn, Mies house, and the solar model."""

import datetime as dt
import functools
import json
import math

import numpy as np
import pytest

from photonlab.errors import SceneError
from photonlab.geometry import scene_geometry
from photonlab.scenes import load_scene
from photonlab.scenes import generators
from photonlab.scenes.procedural import fractal, fractal_box, matterhorn, mies, solar
from photonlab import tracing_cost
from photonlab.tracer import trace_photons

PLANO = dict(latitude=41.63, longitude=-88.54, utc_offset=-5.0)


# --- fractal building blocks -------------------------------------------------------------

def test_grid_faces_cover_the_grid_with_the_quad_winding():
    faces = fractal.grid_faces(3, 2)
    assert faces.shape == (12, 3)
    assert faces.min() == 0 and faces.max() == 4 * 3 - 1
    quad = np.array([[0.0, 0, 0], [3, 0, 0], [3, 0, 2], [0, 0, 2]])
    v, f = fractal.displaced_patch(quad, 3, 2, np.zeros((4, 3)))
    tri = v[f]
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    quad_n = np.cross(quad[1] - quad[0], quad[2] - quad[0])
    assert np.all(n @ quad_n > 0)
    assert np.isclose(0.5 * np.linalg.norm(n, axis=1).sum(), 6.0)


def test_resample_is_bilinear_interpolation_from_corner_to_corner():
    from scipy.ndimage import map_coordinates

    rng = np.random.default_rng(11)
    for _ in range(200):
        h = rng.standard_normal(rng.integers(1, 40, 2)) * 10.0 ** rng.uniform(-3, 3)
        shape = tuple(int(n) for n in rng.integers(1, 90, 2))
        r = np.linspace(0, h.shape[0] - 1, shape[0])
        c = np.linspace(0, h.shape[1] - 1, shape[1])
        want = map_coordinates(h, np.meshgrid(r, c, indexing="ij"), order=1, mode="nearest")
        got = fractal.resample(h, shape)
        assert got.shape == shape
        np.testing.assert_allclose(got, want, rtol=0, atol=4e-15 * np.abs(h).max())
    h = rng.standard_normal((9, 5))
    assert fractal.resample(h, (9, 5)) is not h and np.array_equal(fractal.resample(h, (9, 5)), h)
    # corners stay put, and a plane is reproduced exactly up to rounding
    big = fractal.resample(h, (33, 17))
    assert big[0, 0] == h[0, 0] and big[-1, -1] == h[-1, -1]
    # (9, 13) points over a (5, 7) grid: every other one is a grid point, the rest halfway
    y, x = np.mgrid[0:5, 0:7]
    fine_y, fine_x = np.mgrid[0:9, 0:13] / 2.0
    np.testing.assert_allclose(fractal.resample(2.0 * y + 3.0 * x, (9, 13)), 2.0 * fine_y + 3.0 * fine_x, atol=1e-12)


def test_diamond_square_is_seeded_and_normalized():
    a = fractal.diamond_square(6, 0.55, 3)
    b = fractal.diamond_square(6, 0.55, 3)
    c = fractal.diamond_square(6, 0.55, 4)
    assert a.shape == (65, 65)
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    assert np.isclose(np.abs(a).max(), 1.0) and abs(a.mean()) < 1e-12
    # Rougher means more energy in the finest level: larger neighbour differences.
    smooth = np.abs(np.diff(fractal.diamond_square(6, 0.4, 3), axis=0)).mean()
    rough = np.abs(np.diff(fractal.diamond_square(6, 0.8, 3), axis=0)).mean()
    assert rough > smooth


def test_box_mesh_is_closed_and_outward():
    v, f = fractal.box_mesh([0, 0, 0], [1, 2, 3])
    tri = v[f]
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    out = tri.mean(axis=1) - [0.5, 1, 1.5]
    assert np.all(np.einsum("ij,ij->i", n, out) > 0)
    assert _is_closed(f)


def _is_closed(faces):
    edges = np.sort(np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]), axis=1)
    _, counts = np.unique(edges, axis=0, return_counts=True)
    return bool(np.all(counts == 2))


# --- fractal Box --------------------------------------------------------------------------

def test_fractal_box_is_the_box_with_100k_rough_triangles():
    scene = load_scene("fractal_box")
    box = load_scene("box")
    assert len(scene.triangles) >= 100_000
    assert len(scene.lights) == len(box.lights) == 1
    np.testing.assert_array_equal(scene.lights[0].vertices, box.lights[0].vertices)
    np.testing.assert_array_equal(scene.sphere_center, box.sphere_center)
    assert scene.materials.names == box.materials.names
    np.testing.assert_array_equal(scene.camera.position, box.camera.position)
    np.testing.assert_array_equal(scene.camera.direction, box.camera.direction)
    assert scene.camera.fov_x_deg == box.camera.fov_x_deg
    lo, hi = box.bounds
    size = (hi - lo).max()
    # Strongly fractal (hills and valleys of several cm), within the 10 % amplitude.
    assert np.all(scene.triangles.reshape(-1, 3) > lo - 0.101 * size)
    assert np.all(scene.triangles.reshape(-1, 3) < hi + 0.101 * size)
    floor = scene.triangles[scene.triangle_object == scene.objects.index("floor")]
    assert np.ptp(floor[:, :, 1]) > 0.04 * size
    # Every wall strongly fractal: hills and valleys of several cm, the ceiling's too.
    # The ceiling only rises: nothing of it hangs below the light.
    ceiling = scene.triangles[scene.triangle_object == scene.objects.index("ceiling")]
    assert ceiling[:, :, 1].min() >= hi[1] - 1e-9
    across = {"floor": 1, "ceiling": 1, "back": 2, "right_green": 0, "left_red": 0}
    for wall, axis in across.items():
        tri = scene.triangles[scene.triangle_object == scene.objects.index(wall)]
        assert np.ptp(tri[:, :, axis]) > 0.08 * size, wall


def test_fractal_box_light_is_not_buried_and_spheres_are_free():
    tree = generators.scene_tree("fractal_box", resolution=64)
    mesh = {m["name"]: m for m in tree["meshes"]}
    light = np.asarray(tree["light"]["quad"])
    lo, hi = light.min(axis=0) - 1.0, light.max(axis=0) + 1.0
    v = mesh["ceiling"]["vertices"]
    over = (v[:, 0] > lo[0]) & (v[:, 0] < hi[0]) & (v[:, 2] > lo[2]) & (v[:, 2] < hi[2])
    assert over.any() and np.all(v[over, 1] > light[0, 1])
    for m in tree["meshes"]:
        for s in tree["spheres"]:
            d = np.linalg.norm(m["vertices"] - np.asarray(s["center"]), axis=1)
            assert d.min() >= s["radius"] - 1e-9, m["name"]


@pytest.mark.parametrize("resolution", [10, 32, 100, 200])
def test_fractal_box_triangles_stay_out_of_the_spheres(resolution):
    # The mesh is flat between its vertices: a triangle around the point where a sphere
    # rests on the floor could rise through the sphere while every corner stays out (at
    # resolution 100 photons got into the mirror ball that way and bounced there 370 times).
    # Points spread over each triangle near a sphere (corners, edge midpoints, centre and
    # more) are checked, not only the vertices.
    tree = fractal_box.build(**fractal_box.options({"resolution": resolution}))
    w = np.array([(a, b, 8 - a - b) for a in range(9) for b in range(9 - a)], dtype=float) / 8
    for m in tree["meshes"]:
        tri = m["vertices"][m["faces"]]
        for s in tree["spheres"]:
            c, r = np.asarray(s["center"], float), float(s["radius"])
            near = np.linalg.norm(tri.mean(axis=1) - c, axis=1) < r + 100.0
            pts = np.einsum("kj,tjd->tkd", w, tri[near]).reshape(-1, 3)
            assert np.all(np.linalg.norm(pts - c, axis=-1) >= r - 1e-9), (m["name"], resolution)


def test_fractal_box_ceiling_is_gentle_near_the_light():
    # No recess around the light and nothing hanging next to it: the ceiling's relief is
    # under height · smoothstep(d / light_margin) at distance d from the light's rectangle,
    # within a millimetre of the ceiling's plane 1 cm from the light.
    o = fractal_box.options({"resolution": 64})
    tree = fractal_box.build(**o)
    lo, hi = np.min(tree["light"]["quad"], axis=0), np.max(tree["light"]["quad"], axis=0)
    v = {m["name"]: m for m in tree["meshes"]}["ceiling"]["vertices"]
    d = np.hypot(np.maximum(np.maximum(lo[0] - v[:, 0], v[:, 0] - hi[0]), 0),
                 np.maximum(np.maximum(lo[2] - v[:, 2], v[:, 2] - hi[2]), 0))
    plane = lo[1] + 0.1
    t = np.clip(d / o["light_margin"], 0, 1)
    height = o["amplitude"] * 559.2
    assert np.all(np.abs(v[:, 1] - plane) <= height * t * t * (3 - 2 * t) + 1e-9)
    assert np.all(np.abs(v[d <= 10, 1] - plane) < 1.5)
    assert np.ptp(v[d > o["light_margin"], 1]) > 0.05 * height


def test_fractal_box_walls_meet_along_the_box_edges():
    tree = generators.scene_tree("fractal_box", resolution=32)
    quads = {q["name"]: np.asarray(q["vertices"], float) for q in fractal_box.box_tree()["quads"]}
    for m in tree["meshes"]:
        grid = m["vertices"].reshape(33, 33, 3)
        border = np.concatenate([grid[0], grid[-1], grid[:, 0], grid[:, -1]])
        q = quads[m["name"]]
        # Every border vertex lies on one of the quad's four edges.
        dist = np.full(len(border), np.inf)
        for a, b in zip(q, np.roll(q, -1, axis=0)):
            t = np.clip((border - a) @ (b - a) / ((b - a) @ (b - a)), 0, 1)
            dist = np.minimum(dist, np.linalg.norm(border - (a + t[:, None] * (b - a)), axis=1))
        assert dist.max() < 1e-9, m["name"]


def test_fractal_box_resolution_option_and_tracing():
    scene = load_scene("fractal_box", resolution=20)
    assert len(scene.triangles) == 5 * 2 * 20 * 20 + 2
    maps = trace_photons(scene, 3000, 500, rng=1)
    assert len(maps.global_map) == 3000 and len(maps.caustic_map) == 500
    # Photons land on all five rough walls.
    idx = scene_geometry(scene).intersect(maps.global_map.position - 1e-3 * maps.global_map.direction,
                          maps.global_map.direction).primitive
    walls = {scene.objects[o] for o in scene.triangle_object[idx[(idx >= 0) & (idx < len(scene.triangles))]]}
    assert set(fractal_box.WALLS) <= walls


def test_generated_scenes_are_deterministic_and_cached():
    a = fractal_box.build(**fractal_box.options({"resolution": 24}))
    b = fractal_box.build(**fractal_box.options({"resolution": 24}))
    for ma, mb in zip(a["meshes"], b["meshes"]):
        assert np.array_equal(ma["vertices"], mb["vertices"]) and np.array_equal(ma["faces"], mb["faces"])
    c = fractal_box.build(**fractal_box.options({"resolution": 24, "seed": 8}))
    assert not np.array_equal(a["meshes"][0]["vertices"], c["meshes"][0]["vertices"])
    assert load_scene("fractal_box", resolution=24) is load_scene("fractal_box", resolution=24.0)
    assert load_scene("mies", time="15:00") is load_scene("mies")


def test_photon_cost_benchmark_rows():
    rows = tracing_cost.photon_cost_by_triangles(resolutions=(4,), n_photons=1500, repeats=1)
    # The Box's 10 wall triangles and the 2 of its light's quad; 10·4² fractal triangles + 2.
    assert [r["triangles"] for r in rows] == [12, 4 * 4 * 10 + 2]
    for r in rows:
        assert r["seconds"] > 0 and r["bounces"] > 1500 and r["bounces_per_s"] > 0
        # the Box is open at the front: some photons leave it, so rays outnumber bounces
        assert r["rays"] > r["bounces"]
        assert r["us_per_ray"] == pytest.approx(1e6 * r["seconds"] / r["rays"])
    table = tracing_cost.format_cost_table(rows)
    assert "triangles" in table and "us/ray" in table


def test_bench_scenes_rows_and_figure(tmp_path):
    from photonlab.bench import bench_scenes
    from photonlab.figures.procedural import make_fractal_box_cost

    scenes, sweep = bench_scenes(repeats=1, n_photons=1500, resolutions=(4, 8), scenes=("box", "cornell"))
    assert [r["scene"] for r in scenes] == ["box", "cornell"]
    assert [r["triangles"] for r in sweep] == [12, 162, 642]
    assert all(r["photons"] == 1500 and r["repeats"] == 1 for r in sweep)
    # both boxes are open at the front: photons leave, so there are more rays than bounces
    assert all(r["rays"] > r["bounces"] > 1500 for r in scenes)
    out = tmp_path / "cost.png"
    record = make_fractal_box_cost(out, "draft", rows=sweep, others=scenes)
    assert out.stat().st_size > 10_000 and [r["triangles"] for r in record["rows"]] == [12, 162, 642]


# --- Little Matterhorn --------------------------------------------------------------------

@functools.lru_cache(maxsize=None)
def _matterhorn():
    """The built-in Matterhorn (250 000 triangles, seconds to generate), made once for this
    module's tests; they only read it."""
    return load_scene("matterhorn")


def test_matterhorn_is_a_big_sunlit_peak_seen_from_its_foot():
    scene = _matterhorn()
    assert len(scene.triangles) >= 250_000
    albedo = scene.materials.diffuse[scene.triangle_material]
    y = scene.triangles[:, :, 1]
    peak = scene.triangles.reshape(-1, 3)[np.argmax(y)]
    assert np.hypot(peak[0], peak[2]) < 1000 and y.max() > 1500
    # Snow high up, green low down: the blend follows altitude.
    yc = y.mean(axis=1)
    high, low = yc > 0.75 * y.max(), yc < 0.1 * y.max()
    assert albedo[high].mean() > 0.5 and albedo[low].mean() < 0.25
    assert (albedo[low, 1] > albedo[low, 0]).mean() > 0.8 and (albedo[low, 1] > albedo[low, 2]).mean() > 0.8
    sun = [lt for lt in scene.lights if type(lt).__name__ == "SunLight"][0]
    assert sun.direction[1] < -0.3
    cam = scene.camera
    # The camera stands above the ground and looks up at the summit.
    down = scene_geometry(scene).intersect(cam.position[None], np.array([[0.0, -1.0, 0.0]]))
    assert down.hit[0] and 10 < down.t[0] < 1000
    to_peak = (peak - cam.position) / np.linalg.norm(peak - cam.position)
    assert to_peak @ cam.direction > np.cos(np.radians(20)) and cam.direction[1] > 0


def test_matterhorn_palette_seeding_draws_in_proportion_to_squared_distance():
    # k-means++: the first centre is uniform over the colours, the next one is colour j with
    # probability d²(j, nearest centre) / Σ d². Here k = 2 over 5 colours, 3 000 seeds, so
    # (first, second) has an exact joint law: chi-square over its 25 cells (pooled below
    # 5 expected), one test at 1 %.
    from photonlab.stats import chi_square

    colors = np.array([[0.0, 0, 0], [1, 0, 0], [0, 2, 0], [0, 0, 0.5], [1, 1, 1]])
    index = {tuple(c): i for i, c in enumerate(colors)}
    counts = np.zeros((5, 5))
    for seed in range(3000):
        first, second = matterhorn._kmeans_pp(colors, 2, seed)
        counts[index[tuple(first)], index[tuple(second)]] += 1
    d2 = ((colors[:, None] - colors[None]) ** 2).sum(axis=2)
    expected = 3000 / 5 * d2 / d2.sum(axis=1, keepdims=True)
    assert chi_square(counts, expected).p_value > 0.01
    # Seeded, and every centre one of the colours.
    a, b = matterhorn._kmeans_pp(colors, 4, 7), matterhorn._kmeans_pp(colors, 4, 7)
    assert np.array_equal(a, b) and all(tuple(c) in index for c in a)


def test_matterhorn_covers_blend_smoothly():
    # The two triangles of a grid cell share an edge: their reflectances differ by little
    # (no per-triangle blocks of forest or snow), and the palette uses many materials.
    scene = load_scene("matterhorn", resolution=120)
    tree = generators.scene_tree("matterhorn", resolution=120)
    assert len(tree["materials"]) >= 32
    from photonlab.scenes.procedural import matterhorn

    terrain = matterhorn.Terrain(4478, 2200.0)
    ax = matterhorn._grid_axis(360)
    zz, xx = np.meshgrid(ax, ax, indexing="ij")
    v = np.stack([xx, terrain(xx, zz), zz], axis=-1).reshape(-1, 3)
    from photonlab.scenes.procedural import fractal

    w = matterhorn.cover_weights(terrain, v, fractal.grid_faces(360, 360), 2200.0, grid=zz.shape)
    total = sum(w.values())
    assert np.allclose(total, 1.0) and all((x >= 0).all() for x in w.values())
    step = np.abs(np.diff(np.stack(list(w.values()), axis=1)[::1].reshape(-1, 2, 4), axis=1))
    # Sharing two of three vertices bounds a step by 1/3; blurred over the grid, at the
    # default 360² grid the steps are far smaller (measured: 95th percentile 0.042, 99th
    # 0.069, largest 0.11; without the blur 0.057, 0.13 and 0.33).
    assert np.percentile(step, 95) < 0.05 and np.percentile(step, 99) < 0.08 and step.max() < 0.15
    assert len(scene.triangles) == 2 * 120 * 120
    # One terrain: the photons and the caches serve it across the seams of its materials.
    assert scene.objects == ("terrain",) and len({m["object"] for m in tree["meshes"]}) == 1


def test_daylight_scenes_have_the_preetham_sky():
    from photonlab.scenes.procedural.sky import PreethamSky

    for name in ("matterhorn", "mies"):
        scene = load_scene(name, **({"resolution": 40} if name == "matterhorn" else {}))
        sky = [lt for lt in scene.lights if type(lt).__name__ == "SkyLight"]
        assert len(sky) == 1 and isinstance(sky[0].distribution, PreethamSky)
        # Blue at the zenith; brighter towards the sun than away from it.
        zen = sky[0].radiance_towards(np.array([[0.0, 1.0, 0.0]]))[0]
        assert zen[2] > zen[1] > zen[0] > 0
        to_sun = sky[0].distribution.to_sun
        near = to_sun + np.array([0.0, 0.05, 0.0])
        away = np.array([-to_sun[0], 0.3, -to_sun[2]])
        assert (sky[0].radiance_towards(near[None] / np.linalg.norm(near))[0].sum()
                > 2 * sky[0].radiance_towards(away[None] / np.linalg.norm(away))[0].sum())


def test_matterhorn_traces():
    scene = _matterhorn()
    maps = trace_photons(scene, 2000, rng=0)
    assert len(maps.global_map) == 2000


# --- Mies house ---------------------------------------------------------------------------

def test_mies_house_has_closed_glass_panes_and_traces():
    tree = generators.scene_tree("mies", sky=False)
    glass = [m for m in tree["meshes"] if m["material"] == "glass"]
    assert len(glass) >= 8 and tree["materials"]["glass"]["ior"] == 1.5
    for m in glass:
        assert _is_closed(m["faces"])
        ext = np.ptp(m["vertices"], axis=0)
        assert np.isclose(ext.min(), mies.GLASS_THICKNESS) and ext[1] > 3.0  # floor to ceiling
    scene = load_scene("mies")
    assert {"onyx", "ebony", "water", "glass"} <= set(scene.materials.names)
    maps = trace_photons(scene, 2000, 300, rng=0)
    assert len(maps.global_map) == 2000
    # The camera is outside, at eye height, looking at the house.
    cam = scene.camera
    assert 1.4 < cam.position[1] < 2.0 and cam.position[2] > mies.PODIUM[3]
    hit = scene_geometry(scene).intersect(cam.position[None], cam.direction[None])
    assert hit.hit[0] and hit.t[0] < 25


def test_mies_evening_sun_is_lower_warmer_and_casts_longer_shadows():
    afternoon = load_scene("mies", time="15:00", sky=False)
    evening = load_scene("mies", time="18:00", sky=False)
    sun_a, sun_e = afternoon.lights[0], evening.lights[0]
    assert -sun_e.direction[1] < -sun_a.direction[1]            # lower
    ratio = [s.irradiance[0] / s.irradiance[2] for s in (sun_a, sun_e)]
    assert ratio[1] > ratio[0] * 1.2                               # redder
    assert sun_e.irradiance.sum() < sun_a.irradiance.sum()         # dimmer
    from photonlab.render.direct import shadowed_fraction

    f_a, f_e = (shadowed_fraction(mies.sun_only(s), *mies.ground_points()) for s in (afternoon, evening))
    assert 0.0 < f_a < f_e and f_e > 1.5 * f_a                     # longer shadows


def test_mies_evening_light_on_the_front_is_warmer_and_dimmer():
    """The house faces the evening sun: on the glass front and the columns' west faces the
    6 pm sun still shines (cos θ > 0.3), so sun and sky together are redder there than at
    3 pm, and no brighter; facing due south the front only grazed the 6 pm sun."""
    lum = np.array([0.2126, 0.7152, 0.0722])
    faces = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0]])
    light = {}
    for t in ("15:00", "18:00"):
        day = solar.daylight("2026-09-22", solar_hours(t), 41.63, -88.54, -5.0, 2.2, z_azimuth=200.0)
        cos = np.maximum(faces @ -day.direction, 0.0)
        assert (cos > 0.3).all()
        # Sun plus half the uniform-equivalent sky on a wall.
        light[t] = cos[:, None] * day.irradiance + np.pi * day.sky_radiance / 2
    warm = {t: e[:, 0] / e[:, 2] for t, e in light.items()}
    assert (warm["18:00"] > 1.25 * warm["15:00"]).all(), warm
    dim = light["18:00"] @ lum / (light["15:00"] @ lum)
    assert dim[0] < 0.5 and dim[1] < 1.0, dim
    south = solar.daylight("2026-09-22", 18.0, 41.63, -88.54, -5.0, 2.2)
    assert -south.direction[2] < 0.15
    assert load_scene("mies").camera is not None and mies.DEFAULTS["facing"] == 200.0


def solar_hours(clock):
    h, m = clock.split(":")
    return int(h) + int(m) / 60


# --- solar model --------------------------------------------------------------------------

@pytest.mark.parametrize("latitude", [0.0, 30.0, 41.63, 52.5, -33.9])
def test_solar_noon_at_equinox(latitude):
    day = dt.date(2026, 3, 20)
    _, noon, _ = solar.sunrise_sunset(day, latitude, 10.0, 1.0)
    pos = solar.solar_position(day, noon, latitude, 10.0, 1.0)
    assert abs(pos.elevation_deg - (90 - abs(latitude))) < 1.0
    assert abs(pos.hour_angle_deg) < 0.1
    if latitude > 1:
        assert abs(pos.azimuth_deg - 180) < 1.0
    elif latitude < -1:
        assert min(pos.azimuth_deg, 360 - pos.azimuth_deg) < 1.0


def test_solar_declination_and_equation_of_time():
    june = solar.solar_position("2026-06-21", 12, 0, 0, 0)
    december = solar.solar_position("2026-12-21", 12, 0, 0, 0)
    assert abs(june.declination_deg - 23.44) < 0.15 and abs(december.declination_deg + 23.44) < 0.15
    # The equation of time's extremes: about -14.2 min in mid-February, +16.4 in early November.
    assert abs(solar.solar_position("2026-02-11", 12, 0, 0, 0).equation_of_time_min + 14.2) < 0.5
    assert abs(solar.solar_position("2026-11-03", 12, 0, 0, 0).equation_of_time_min - 16.4) < 0.5


def test_sunrise_and_sunset_are_plausible():
    rise, noon, set_ = solar.sunrise_sunset("2026-06-21", **PLANO)
    # NOAA's calculator: Plano, IL, on the solstice, sunrise 5:19 and sunset 20:32 CDT.
    assert abs(rise - (5 + 19 / 60)) < 6 / 60 and abs(set_ - (20 + 32 / 60)) < 6 / 60
    assert 12.5 < noon < 13.3
    rise, _, set_ = solar.sunrise_sunset("2026-09-22", **PLANO)
    assert 12.0 < set_ - rise < 12.4                 # a little over 12 h at the equinox
    assert solar.solar_position("2026-09-22", rise, **PLANO).elevation_deg == pytest.approx(-0.83, abs=0.2)
    assert math.isnan(solar.sunrise_sunset("2026-12-21", 80.0, 0.0, 0.0)[0])   # polar night


def test_sun_colour_reddens_and_dims_with_air_mass():
    assert solar.air_mass(90) == pytest.approx(1.0, abs=1e-3)
    assert solar.air_mass(30) == pytest.approx(1.995, abs=0.01)
    assert 35 < solar.air_mass(0) < 40
    high, low = solar.sun_irradiance(60), solar.sun_irradiance(5)
    assert np.all(low < high)
    assert low[0] / low[2] > 2 * high[0] / high[2]
    assert np.all(solar.sun_irradiance(-1) == 0)
    d = solar.sun_direction(30, 270)                 # sun in the west, 30° up
    assert np.allclose(d, [np.cos(np.radians(30)), -0.5, 0], atol=1e-12)
    sky = solar.sky_radiance(50)
    assert sky[2] > sky[0] > 0


# --- files and errors ---------------------------------------------------------------------

@pytest.mark.parametrize("name, opts", [("fractal_box", {"resolution": 12}), ("mies", {"time": "17:30"}),
                                        ("matterhorn", {"resolution": 24})])
def test_written_scene_reloads_to_the_same_triangles(tmp_path, name, opts):
    # The Matterhorn's terrain is one mesh per cover material (96), each of a few dozen
    # triangles at this resolution: a low threshold still sends some of them to files.
    path = generators.write_scene(name, tmp_path / "out", inline_faces=16, **opts)
    assert path.name == f"{name}.json"
    data = json.loads(path.read_text())
    files = [m["file"] for m in data["meshes"] if "file" in m]
    assert files
    for f in files:
        assert (path.parent / f).exists() and not f.startswith("/")
    written = load_scene(str(path))
    memory = load_scene(name, **opts)
    assert np.array_equal(written.triangles, memory.triangles)
    assert np.array_equal(written.triangle_material, memory.triangle_material)
    assert written.objects == memory.objects
    assert [type(lt) for lt in written.lights] == [type(lt) for lt in memory.lights]
    for a, b in zip(written.lights, memory.lights):
        for k, v in vars(a).items():
            assert np.array_equal(v, getattr(b, k))


@pytest.mark.parametrize("name, opts, fragment", [
    ("mies", {"time": "25:00"}, "not a time of day"),
    ("mies", {"time": "noon"}, "HH:MM"),
    ("mies", {"time": "03:00"}, "below the horizon"),
    ("mies", {"date": "2026-13-01"}, "YYYY-MM-DD"),
    ("mies", {"latitude": 100}, "latitude"),
    ("mies", {"colour": "red"}, "no option 'colour'"),
    ("mies", {"facing": 400}, "facing"),
    ("fractal_box", {"resolution": 0}, "resolution"),
    ("fractal_box", {"amplitude": 0.5}, "amplitude"),
    ("matterhorn", {"resolution": "high"}, "whole number"),
])
def test_bad_options_are_scene_errors(name, opts, fragment):
    with pytest.raises(SceneError, match=fragment):
        load_scene(name, **opts)
