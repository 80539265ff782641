"""Physics against closed-form answers in scenes made to hurt (issue 11).

Every scene here has an exact answer: a closed room lit from outside is black inside; a
closed room lit from inside absorbs exactly the light's flux (energy closure); a glass slab
passes a known fraction of the light whatever its triangles' winding; a light on a wall
sends all its flux into the open side. Tolerances come from the estimator's standard
deviation σ, stated in each test, with fixed seeds.
"""

import numpy as np
import pytest

from photonlab.render.renderer import render, settings_for
from photonlab.scenes import parse_scene
from photonlab.tracer import trace_photons

CUBE = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]], float)
# Quads of the unit cube, every one wound so that its normal points out of the cube.
OUTWARD = [(0, 3, 2, 1), (4, 5, 6, 7), (0, 1, 5, 4), (3, 7, 6, 2), (0, 4, 7, 3), (1, 2, 6, 5)]


def cube_faces(lo, size, wind="out"):
    """Triangles (12, 3, 3) of an axis-aligned cube, wound out, in, or mixed."""
    c = np.asarray(lo, float) + size * CUBE
    tris = []
    for i, (a, b, cc, d) in enumerate(OUTWARD):
        q = [(a, b, cc), (a, cc, d)]
        if wind == "in" or (wind == "mixed" and i % 2):
            q = [(x, z, y) for x, y, z in q]
        tris += [[c[j] for j in t] for t in q]
    return np.array(tris)


def mesh(tris, material, name):
    v = tris.reshape(-1, 3)
    return {"name": name, "material": material, "vertices": v.tolist(),
            "faces": np.arange(len(v)).reshape(-1, 3).tolist()}


def room_lit_from_outside(scale=1.0):
    """A closed diffuse cube (one mesh) on a larger ground, a point light and the sun outside,
    the camera inside."""
    s = scale
    h = 4 * s
    ground = np.array([[[-h, -0.01 * s, -h], [-h, -0.01 * s, h], [h, -0.01 * s, h]],
                       [[-h, -0.01 * s, -h], [h, -0.01 * s, h], [h, -0.01 * s, -h]]])
    return parse_scene({
        "name": "room_lit_from_outside",
        "materials": {"wall": {"type": "diffuse", "reflectance": [0.6] * 3},
                      "ground": {"type": "diffuse", "reflectance": [0.8] * 3}},
        "meshes": [mesh(cube_faces([0, 0, 0], s), "wall", "room"), mesh(ground, "ground", "ground")],
        "lights": [{"type": "point", "position": [0.5 * s, 3 * s, 0.5 * s], "flux": [100.0 * s * s] * 3},
                   {"type": "sun", "direction": [0.3, -1.0, 0.2], "irradiance": [2.0] * 3}],
        "camera": {"position": [0.5 * s, 0.5 * s, 0.5 * s], "direction": [0, -0.3, 1], "up": [0, 1, 0],
                   "fov_deg": 120},
    })


@pytest.mark.parametrize("scale", [1e-3, 1.0, 1e3])
def test_room_lit_from_outside_is_black_inside(scale):
    """No photon lands on the inside of the walls, and every term of every method renders
    exactly zero there: the answer is 0 with no noise, so the test is exact."""
    scene = room_lit_from_outside(scale)
    maps = trace_photons(scene, 20_000, 0, rng=1)
    g = maps.global_map
    on_room = np.all((g.position > -1e-9 * scale) & (g.position < scale * (1 + 1e-9)), axis=1)
    inward = np.einsum("ij,ij->i", g.normal, 0.5 * scale - g.position) > 0
    assert len(g) == 20_000 and not (on_room & inward).any()
    for method in ("photon", "global", "path"):
        with pytest.warns(RuntimeWarning, match="the image is black"):
            r = render(scene, settings_for("draft", width=12, height=12, method=method, spp=1, seed=2),
                       maps=maps if method != "path" else None, workers=1)
        for term, img in r.terms.items():
            assert img.max() == 0.0, f"{method}/{term}: light inside a room lit only from outside"


SUN_DEG = 50.0  # beyond the critical angle of 1.5 seen from inside (41.8°): a flipped slab is black


def slab_scene(wind, scale=1.0, floor_half=6.0, thickness=0.05):
    """A glass slab (ior 1.5, a closed box mesh wound ``wind``) 0.5 above a diffuse floor,
    under a sun 50° from the zenith."""
    s = scale
    slab = cube_faces([0, 0, 0], 1.0, wind) * np.array([10.0, thickness, 10.0]) + np.array([-5.0, 0.5, -5.0])
    h = floor_half
    floor = np.array([[[-h, 0, -h], [-h, 0, h], [h, 0, h]], [[-h, 0, -h], [h, 0, h], [h, 0, -h]]])
    a = np.radians(SUN_DEG)
    return parse_scene({
        "name": f"slab_{wind}",
        "materials": {"glass": {"type": "glass", "ior": 1.5}, "floor": {"type": "diffuse", "reflectance": [0.5] * 3}},
        "meshes": [mesh(slab * s, "glass", "slab"), mesh(floor * s, "floor", "floor")],
        "lights": [{"type": "sun", "direction": [np.sin(a), -np.cos(a), 0.0], "irradiance": [1.0, 1.0, 1.0]}],
        "camera": {"position": [0.0, 3.0 * s, -8.0 * s], "direction": [0, -0.35, 1], "up": [0, 1, 0], "fov_deg": 50},
    })


def slab_transmittance():
    """``(1 − F)/(1 + F)``: the fraction of light a slab passes, all internal reflections
    summed (F is the same at both faces for the same angle)."""
    from photonlab.stages.scattering import fresnel

    f = float(fresnel(np.array([np.cos(np.radians(SUN_DEG))]), np.array([1 / 1.5]))[0])
    return (1 - f) / (1 + f)


def caustic_irradiance(maps, half, scale=1.0):
    """Mean irradiance of the caustic photons on the floor square |x|, |z| < half, and σ.

    Each emitted photon stores at most one caustic photon, so with y_i its power over the
    area (0 if not stored) the estimate is Σ y_i and ``σ² = Σ y_i² − (Σ y_i)² / N``."""
    c = maps.caustic_map
    inside = (np.abs(c.position[:, 0]) < half * scale) & (np.abs(c.position[:, 2]) < half * scale)
    y = c.power[inside, 0] / (2 * half * scale) ** 2
    total = y.sum()
    return total, np.sqrt(max((y**2).sum() - total**2 / c.emitted, 0.0))


@pytest.mark.parametrize("wind,floor,thickness", [("out", 6.0, 0.05), ("in", 6.0, 0.05), ("mixed", 6.0, 0.05),
                                                   ("out", 1000.0, 0.01), ("in", 1000.0, 1e-3)])
def test_glass_slab_passes_the_same_light_whatever_its_winding(wind, floor, thickness):
    """Under the slab's middle the caustic irradiance is E cos θ (1 − F)/(1 + F), held to 4σ
    (σ from the photons themselves: 0.53 % with 60 000 photons). The square |x|, |z| < 3.5
    sees only light that entered the top face and left the bottom one: the light shifts
    0.63 sideways on its way down, and light that enters a side face stays in the slab by
    total internal reflection. Over a floor 2 km wide a slab 1 cm or 1 mm thick must pass
    the same light: ray offsets do not grow with the scene."""
    maps = trace_photons(slab_scene(wind, floor_half=floor, thickness=thickness), 0, 60_000, rng=3)
    e, sigma = caustic_irradiance(maps, 3.5)
    expected = np.cos(np.radians(SUN_DEG)) * slab_transmittance()
    assert sigma < 0.01 * expected
    assert abs(e - expected) < 4 * sigma, f"{wind}: {e:.5f} vs {expected:.5f} (σ {sigma:.5f})"


def test_path_traced_slab_is_identical_for_either_winding():
    """Glass decisions come from the medium, not the normal: same seed, same image."""
    images = [render(slab_scene(w), settings_for("draft", width=16, height=12, method="path", spp=2, seed=4),
                     workers=1).image for w in ("out", "in")]
    assert images[0].max() > 0
    np.testing.assert_allclose(images[0], images[1], rtol=1e-9, atol=1e-12)


RHO = 0.5


def closed_room(size, lo=(0.0, 0.0, 0.0), light=None, ground=None):
    """A closed grey cube of the given size (a box of sizes (3,)) at ``lo``, a point light
    of flux 1 inside, optionally a large ground far below (a large scene around it)."""
    size = np.broadcast_to(np.asarray(size, float), (3,))
    lo = np.asarray(lo, float)
    tris = cube_faces([0, 0, 0], 1.0) * size + lo
    meshes = [mesh(tris, "wall", "room")]
    if ground is not None:
        g, y = ground
        meshes.append(mesh(np.array([[[-g, y, -g], [-g, y, g], [g, y, g]], [[-g, y, -g], [g, y, g], [g, y, -g]]]),
                           "wall", "ground"))
    light = lo + size * np.array([0.3, 0.55, 0.45]) if light is None else light
    return parse_scene({
        "name": "closed_room",
        "materials": {"wall": {"type": "diffuse", "reflectance": [RHO] * 3}},
        "meshes": meshes,
        "lights": [{"type": "point", "position": light.tolist(), "flux": [1.0] * 3}],
    })


def closed_sphere(radius, center=(0.0, 0.0, 0.0)):
    center = np.asarray(center, float)
    return parse_scene({
        "name": "closed_sphere",
        "materials": {"wall": {"type": "diffuse", "reflectance": [RHO] * 3}},
        "spheres": [{"material": "wall", "center": center.tolist(), "radius": float(radius)}],
        "lights": [{"type": "point", "position": (center + radius * np.array([0.2, -0.5, 0.1])).tolist(),
                    "flux": [1.0] * 3}],
    })


def assert_energy_closure(scene, inside, n=40_000, seed=7):
    """Every photon stays in the room, and the flux stored on its walls is ``Φ / (1 − ρ)``.

    With survival probability ρ and unchanged power a photon is stored K times, K
    geometric with mean ``1 / (1 − ρ)`` and variance ``ρ / (1 − ρ)²``; the stored flux of N
    emitted photons then has ``σ = Φ √ρ / ((1 − ρ) √N)``: 0.5 % here. Held to 4σ.
    """
    g = trace_photons(scene, n, 0, rng=seed).global_map
    assert inside(g.position, g.normal).all(), "photons stored outside the room: light left it"
    stored = g.power[:, 0].sum()
    sigma = np.sqrt(RHO) / (1 - RHO) / np.sqrt(g.emitted)
    assert abs(stored - 1 / (1 - RHO)) < 4 * sigma, f"stored {stored:.4f}, expected {1 / (1 - RHO):.4f} ± {sigma:.4f}"


def in_box(lo, size):
    lo, hi = np.asarray(lo, float), np.asarray(lo, float) + size
    center = 0.5 * (lo + hi)
    slack = 1e-12 * (np.abs(lo).max() + np.abs(hi).max())

    def inside(position, normal):
        within = np.all((position >= lo - slack) & (position <= hi + slack), axis=1)
        return within & (np.einsum("ij,ij->i", normal, center - position) > 0)

    return inside


@pytest.mark.parametrize("scale", [1e-3, 1.0, 1e3])
def test_energy_closure_in_closed_rooms_at_every_scale(scale):
    assert_energy_closure(closed_room(scale), in_box([0, 0, 0], scale))


@pytest.mark.parametrize("scale", [1e-3, 1.0, 1e3])
def test_energy_closure_in_a_closed_sphere_at_every_scale(scale):
    center = np.array([1.0, 2.0, -0.5]) * scale

    def inside(position, normal):
        r = position - center
        return (np.abs(np.linalg.norm(r, axis=1) / scale - 1) < 1e-9) & (np.einsum("ij,ij->i", normal, r) < 0)

    assert_energy_closure(closed_sphere(scale, center), inside)


@pytest.mark.parametrize("height", [5e-3, 1e-4])
def test_thin_room_in_a_large_scene_keeps_its_energy(height):
    """A room 1 m × ``height`` × 1 m, 1 km from the origin, in a scene 2 km across."""
    lo, size = np.array([1000.0, 0.0, 1000.0]), np.array([1.0, height, 1.0])
    assert_energy_closure(closed_room(size, lo, ground=(1000.0, -1.0)), in_box(lo, size))


@pytest.mark.parametrize("where", ["floor", "edge", "corner"])
def test_point_light_on_a_wall_emits_only_into_the_room(where):
    """A light exactly on the floor (or on an edge, or in a corner, of the room): every photon
    stays in the room and the stored flux is still Φ / (1 − ρ) (σ 0.5 %, 4σ)."""
    light = {"floor": [0.5, 0.0, 0.5], "edge": [0.0, 0.0, 0.5], "corner": [0.0, 0.0, 0.0]}[where]
    assert_energy_closure(closed_room(1.0, light=np.array(light)), in_box([0, 0, 0], 1.0))


def test_point_light_on_the_floor_lights_the_ceiling_with_twice_its_intensity():
    """All of Φ goes into the half space: ``E = Φ / (2π h²)`` straight above (exact, no
    noise: a point light's direct term has none); nothing below the floor."""
    from photonlab.render.direct import irradiance_direct

    scene = closed_room(1.0, light=np.array([0.5, 0.0, 0.5]))
    e = irradiance_direct(scene, np.array([[0.5, 1.0, 0.5], [0.5, -1e-3, 0.5]]),
                          np.array([[0.0, -1.0, 0.0], [0.0, 1.0, 0.0]]), np.random.default_rng(0))
    np.testing.assert_allclose(e[0], 1 / (2 * np.pi), rtol=1e-12)
    assert (e[1] == 0).all()


WEDGE = np.array([[0.0, 0.0], [1.0, 0.0], [0.5, np.sqrt(0.75)]])  # A, B, C of an equilateral triangle


def wedge_room(light):
    """A closed prism, 1 deep in z, over the equilateral triangle ABC: its floor AB and its
    wall AC meet at 60° along the edge through A, where no mirror image of the open wedge
    tiles the sphere (mirroring is exact only for planes at right angles)."""
    a, b, c = (np.array([x, y, 0.0]) for x, y in WEDGE)
    z = np.array([0.0, 0.0, 1.0])
    quads = [(a, b), (b, c), (c, a)]
    tris = []
    for p, q in quads:
        tris += [[p, q, q + z], [p, q + z, p + z]]
    tris += [[a, b, c], [a + z, b + z, c + z]]
    return parse_scene({
        "name": "wedge_room",
        "materials": {"wall": {"type": "diffuse", "reflectance": [RHO] * 3}},
        "meshes": [mesh(np.array(tris), "wall", "prism")],
        "lights": [{"type": "point", "position": list(map(float, light)), "flux": [1.0] * 3}],
    })


def in_wedge(position, normal):
    """Inside the prism (its triangle and 0 ≤ z ≤ 1, to rounding) with the normal facing in."""
    (ax, ay), (bx, by), (cx, cy) = WEDGE
    x, y = position[:, 0], position[:, 1]
    tol = 1e-9
    inside = (y >= -tol) & (np.sqrt(3) * x - y >= -tol) & (np.sqrt(3) * (1 - x) - y >= -tol)
    inside &= (position[:, 2] >= -tol) & (position[:, 2] <= 1 + tol)
    centroid = np.array([0.5, np.sqrt(0.75) / 3, 0.5])
    return inside & (np.einsum("ij,ij->i", normal, centroid - position) > 0)


def test_point_light_on_a_60_degree_edge_keeps_its_energy():
    """A point light on the 60° edge of a closed prism sends its flux into the open sixth of
    the sphere (f = 1/6), each photon there carrying Φ / (f N): every photon stays in the room
    and the stored flux is Φ / (1 − ρ). A photon now adds K / f with probability f, so
    ``σ = Φ √((1 + ρ) / f − 1) / ((1 − ρ) √N)`` (1.6 % at N = 40 000), held to 4σ."""
    from photonlab.geometry import scene_geometry
    from photonlab.scenes.walls import isotropic_density, open_fraction

    scene = wedge_room([0.0, 0.0, 0.5])
    f = open_fraction(scene, scene_geometry(scene), np.array([0.0, 0.0, 0.5]), isotropic_density, "isotropic")
    assert abs(f - 1 / 6) < 1e-12, f  # the open share in closed form: 60° / 360°
    g = trace_photons(scene, 40_000, 0, rng=11).global_map
    assert in_wedge(g.position, g.normal).all(), "photons stored outside the prism: light left it"
    stored = g.power[:, 0].sum()
    sigma = np.sqrt((1 + RHO) / f - 1) / (1 - RHO) / np.sqrt(g.emitted)
    assert abs(stored - 1 / (1 - RHO)) < 4 * sigma, f"stored {stored:.4f}, expected {1 / (1 - RHO):.4f} ± {sigma:.4f}"


def test_point_light_on_a_60_degree_edge_lights_the_far_wall_with_six_times_its_intensity():
    """Direct term (no noise: exact to rounding): a point on the far wall BC straight across
    from the light gets ``E = Φ / (f 4π d²)``, d = √3/2, and nothing lands beyond the planes.
    Photons (N = 200 000 emitted): the flux they carry to the far wall is Φ Ω / (4π f), with
    Ω the solid angle of the 1 × 1 wall from its centre's normal at distance d; each emitted
    photon adds Φ / (f N) with probability p = Ω / (4π), so ``σ = Φ √(p (1 − p) / N) / f``
    (0.4 % here), held to 4σ."""
    from photonlab.render.direct import irradiance_direct
    from photonlab.tracer import emit_photons

    light = np.array([0.0, 0.0, 0.5])
    scene = wedge_room(light)
    d = np.sqrt(0.75)
    out = np.array([np.sqrt(0.75), 0.5, 0.0])  # BC's normal out of the prism
    foot = np.array([0.75, np.sqrt(0.75) / 2, 0.5])
    behind = np.array([[0.5, -1e-3, 0.5], [-0.3, 0.3, 0.5]])
    e = irradiance_direct(scene, np.vstack([foot, behind]), np.array([-out, [0, -1, 0], [-0.866, 0.5, 0]]),
                          np.random.default_rng(0))
    np.testing.assert_allclose(e[0], 6 / (4 * np.pi * d * d), rtol=1e-12)
    assert (e[1:] == 0).all()

    from photonlab.pipeline import Pipeline

    n = 200_000
    o, w, power = emit_photons(scene, Pipeline(), n, np.random.default_rng(5), False)
    live = power[:, 0] > 0
    assert (w[live] @ np.array([0.0, 1.0, 0.0]) > 0).all() and (w[live] @ np.array([np.sqrt(0.75), -0.5, 0]) > 0).all()
    t = d / (w @ out)
    hit = live & (t > 0)
    p_hit = o[hit] + t[hit, None] * w[hit]
    on_wall = np.abs(p_hit[:, 2] - 0.5) <= 0.5
    along = (p_hit - foot) @ np.array([-0.5, np.sqrt(0.75), 0.0])
    on_wall &= np.abs(along) <= 0.5
    flux = power[hit][on_wall, 0].sum()
    a = b = 0.5
    omega = 4 * np.arcsin(a * b / np.sqrt((a * a + d * d) * (b * b + d * d)))
    p = omega / (4 * np.pi)
    expected = p * 6
    sigma = np.sqrt(p * (1 - p) / n) * 6
    assert abs(flux - expected) < 4 * sigma, f"{flux:.4f} vs {expected:.4f} (σ {sigma:.4f})"


def mirror_box(reflectance):
    return {
        "name": "mirror_box",
        "materials": {"mirror": {"type": "mirror", "reflectance": [reflectance] * 3}},
        "meshes": [mesh(cube_faces([0, 0, 0], 1.0), "mirror", "box")],
        "lights": [{"type": "point", "position": [0.4, 0.5, 0.6], "flux": [1.0] * 3}],
    }


def test_reflectance_one_is_warned_about_with_the_field_named():
    with pytest.warns(RuntimeWarning, match=r"materials\.mirror\.reflectance: the reflectance is 1"):
        parse_scene(mirror_box(1.0))


def test_reflectance_above_one_is_refused_with_the_field_named():
    from photonlab.errors import SceneError
    from photonlab.scenes import Materials

    with pytest.raises(SceneError, match=r"materials\.hot\.reflectance"):
        Materials(("hot",), ("diffuse",), np.array([[1.2, 0.5, 0.5]]), np.zeros((1, 3)), np.array([[1.0, 0.0]]),
                  np.array([np.inf]), np.array([0.0]))


def test_a_closed_box_of_perfect_mirrors_ends_in_bounded_time_with_a_warning():
    """Photons in a closed box of reflectance 1 never end and never land on a diffuse
    surface: the tracer stops at its ray budget (2000 per photon asked for + 5 M) and says
    why, naming the material."""
    import time

    with pytest.warns(RuntimeWarning, match="reflectance is 1"):
        scene = parse_scene(mirror_box(1.0))
    t0 = time.perf_counter()
    with pytest.warns(RuntimeWarning) as caught:
        maps = trace_photons(scene, 400, 0, rng=0)
    assert time.perf_counter() - t0 < 60
    assert len(maps.global_map) == 0 and maps.rays <= 2000 * 400 + 5_000_000 + 50_000
    text = " ".join(str(w.message) for w in caught)
    assert "still bouncing" in text and "mirror" in text


MIRROR_W, MIRROR_H, MIRROR_R = 20.0, 1.0, 0.9


def mirror_under_sky():
    """A vertical mirror (x = 0, |z| < 10, 0 < y < 1) standing on a diffuse floor under a
    uniform sky of radiance 1."""
    w, h = MIRROR_W / 2, MIRROR_H
    return parse_scene({
        "name": "mirror_under_sky",
        "materials": {"mirror": {"type": "mirror", "reflectance": [MIRROR_R] * 3},
                      "floor": {"type": "diffuse", "reflectance": [0.5] * 3}},
        "quads": [{"name": "mirror", "material": "mirror",
                   "vertices": [[0, 0, -w], [0, h, -w], [0, h, w], [0, 0, w]]},
                  {"name": "floor", "material": "floor",
                   "vertices": [[-10, 0, -10], [-10, 0, 10], [10, 0, 10], [10, 0, -10]]}],
        "lights": [{"type": "sky", "radiance": [1.0, 1.0, 1.0], "up": [0, 1, 0]}],
        "camera": {"position": [3.0, 1.5, 0.0], "direction": [-1.0, -0.6, 0.0], "up": [0, 1, 0], "fov_deg": 60},
    })


def mirror_form_factor(x, z):
    """Form factor from a floor point (distance x from the mirror, z along it) to the
    upright mirror rectangle: two corner rectangles of widths W/2 ∓ z, each
    ``(1/2π)[atan(a/x) − x/√(x²+H²) · atan(a/√(x²+H²))]``."""
    s = np.sqrt(x**2 + MIRROR_H**2)
    total = 0.0
    for a in (MIRROR_W / 2 - z, MIRROR_W / 2 + z):
        total = total + (np.arctan(a / x) - x / s * np.arctan(a / s)) / (2 * np.pi)
    return total


def test_sky_reaches_the_floor_by_way_of_a_mirror():
    """The caustic map holds the sky seen in the mirror: on the floor beside it the
    irradiance is ``π R L F`` for the mirror's form factor F, averaged over the strip
    0.1 < x < 1.5, |z| < 5, held to 4σ (σ from the photons, 1.0 %)."""
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")  # every photon ends: none is cut, no map runs short
        maps = trace_photons(mirror_under_sky(), 0, 60_000, rng=5)
    c = maps.caustic_map
    x0, x1, z0 = 0.1, 1.5, 5.0
    sel = (c.position[:, 0] > x0) & (c.position[:, 0] < x1) & (np.abs(c.position[:, 2]) < z0)
    y = c.power[sel, 0] / ((x1 - x0) * 2 * z0)
    e, sigma = y.sum(), np.sqrt(max((y**2).sum() - y.sum() ** 2 / c.emitted, 0.0))
    xs = x0 + (x1 - x0) * (np.arange(400) + 0.5) / 400
    zs = z0 * (2 * (np.arange(200) + 0.5) / 200 - 1)
    expected = np.pi * MIRROR_R * mirror_form_factor(xs[:, None], zs[None, :]).mean()
    assert sigma < 0.015 * expected
    assert abs(e - expected) < 4 * sigma, f"{e:.5f} vs {expected:.5f} (σ {sigma:.5f})"


def _gather_directions(normal, strata, seed):
    from photonlab.stages.sampling import stratified_square
    from photonlab.stages.sampling import cosine_hemisphere, to_world

    s2 = strata * strata
    st = stratified_square(1, s2, np.random.default_rng(seed)).reshape(-1, 2)
    return to_world(cosine_hemisphere(st[:, 0], st[:, 1]), np.repeat(normal[None], s2, axis=0))


def test_rotational_gradient_of_a_linear_sky():
    """Under radiance ``L(ω) = c + a·ω`` the irradiance is ``E(n) = cπ + (2π/3) a·n``, so
    ``∇_r E = (2π/3) n × a``. Over 8 seeds the estimate's mean is held to 4σ of its spread."""
    from photonlab.render.gradients import irradiance_gradients

    n = np.array([0.3, 0.8, -0.2]) / np.linalg.norm([0.3, 0.8, -0.2])
    a = np.array([0.5, -0.2, 0.7])
    est = []
    for seed in range(8):
        d = _gather_directions(n, 32, seed)
        L = np.repeat((1.0 + d @ a)[:, None], 3, axis=1)
        est.append(irradiance_gradients(L[None], np.ones((1, len(d))), n[None], 32)[0][0, :, 0])
    est = np.array(est)
    expected = 2 * np.pi / 3 * np.cross(n, a)
    sigma = est.std(axis=0, ddof=1) / np.sqrt(len(est)) + 1e-3 * np.abs(expected).max()
    assert (np.abs(est.mean(axis=0) - expected) < 4 * sigma).all(), (est.mean(axis=0), expected)


@pytest.mark.parametrize("x,h", [(1.0, 1.0), (0.5, 2.0), (2.0, 0.5)])
def test_translational_gradient_beside_a_bright_wall(x, h):
    """A floor point at distance x from a bright wall (radiance 1, height h, endless): the
    irradiance ``E = (π/2)(1 − x/√(x²+h²))`` grows towards the wall at the rate
    ``(π/2) h² / (x²+h²)^{3/2}``. With boundary distances taken on the hit planes the
    estimate (32² cells, mean of 5 seeds) reads +1 %, +5 %, +2 % here, where Ward and
    Heckbert's nearer-hit distance reads +8 %, +31 %, +8 %; it is held to 10 %, and its
    sideways part to 5 % of the slope."""
    from photonlab.render.gradients import irradiance_gradients

    n = np.array([0.0, 1.0, 0.0])
    est = []
    for seed in range(5):
        d = _gather_directions(n, 32, seed)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.where(d[:, 0] < 0, x / -d[:, 0], np.inf)
        hit = np.isfinite(t) & (t * d[:, 1] < h)
        L = np.repeat(hit[:, None].astype(float), 3, axis=1)
        wall = np.where(hit[:, None], np.array([1.0, 0.0, 0.0]), 0.0)
        est.append(irradiance_gradients(L[None], np.where(hit, t, np.inf)[None], n[None], 32, d[None],
                                        wall[None])[1][0, :, 0])
    est = np.array(est).mean(axis=0)
    expected = -0.5 * np.pi * h**2 / (x**2 + h**2) ** 1.5  # d/dx, and x grows away from the wall
    assert abs(est[0] / expected - 1) < 0.10, est[0] / expected
    assert abs(est[2]) < 0.05 * abs(expected) and est[1] == 0.0


@pytest.mark.slow
def test_irradiance_cache_with_gradients_is_unbiased_on_the_box():
    """The cache (a = 0.2, gradients) against final gathering at every point, with the same
    precomputed irradiance, at the Box's directly seen points (128², 8 repeats): the mean
    indirect irradiance agrees to within 4σ, σ from the repeats' spread (measured 0.02 %;
    required below 0.035 %, so that 4σ is about 0.1 %), and to 0.1 % (measured −0.02 %).
    ``python -m photonlab.render.cache_study`` prints the whole table."""
    from photonlab.render.cache_study import run

    (_, _, records, bias, sigma, _), = run(size=128, n_global=200_000, bounds=(0.2,), repeats=8, rms=False,
                                          modes=(True,))
    assert sigma < 0.00035, f"σ {sigma:.3%}: too noisy to hold the bias to 0.1 %"
    assert abs(bias) < 4 * sigma and abs(bias) < 0.001, f"bias {bias:+.3%} ± {sigma:.3%}"
