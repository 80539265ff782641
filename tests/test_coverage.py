"""The estimate's disc near the end of its surface (photonlab.render.coverage).

A floor square with an open edge and, along another edge, a wall standing on it. Near either
edge a photon estimate's disc reaches past the floor; the probes must measure the part that
is floor. The expected answer is exact: with the probes at radii ``r √((j + ½) / M)``, each
turned by a uniform random angle, probe j lands beyond a straight edge at distance h with
probability ``acos(h / ρ_j r) / π`` (when ``ρ_j r > h``). Tolerances are 5 standard errors of
the mean over the points (one test of many at 5σ: a false alarm once in ~10⁶ runs).
"""

import numpy as np
import pytest

from photonlab.geometry import scene_geometry
from photonlab.render.coverage import disc_coverage, disc_probes
from photonlab.scenes import parse_scene

PROBES = 16


def rotation(seed):
    """A random rotation matrix (QR of a Gaussian matrix, sign-fixed)."""
    q, r = np.linalg.qr(np.random.default_rng(seed).normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    return q if np.linalg.det(q) > 0 else -q


def floor_and_wall(scale, rot, offset):
    """The unit floor square (y = 0, x and z in [0, 1]) with a wall along x = 1, rotated by
    ``rot`` and moved by ``offset``; the floor's edge z = 0 is open."""
    floor = np.array([[[0, 0, 0], [0, 0, 1], [1, 0, 1]], [[0, 0, 0], [1, 0, 1], [1, 0, 0]]], float)
    wall = np.array([[[1, 0, 0], [1, 0, 1], [1, 1, 1]], [[1, 0, 0], [1, 1, 1], [1, 1, 0]]], float)

    def place(t):
        return (scale * t.reshape(-1, 3) @ rot.T + offset).reshape(t.shape)

    def mesh(t, name):
        v = place(t).reshape(-1, 3)
        return {"name": name, "material": "white", "vertices": v.tolist(),
                "faces": np.arange(len(v)).reshape(-1, 3).tolist()}

    cam = place(np.array([[0.5, 0.5, -1.0]]))[0]
    look = place(np.array([[0.5, 0.0, 0.5]]))[0] - cam
    scene = parse_scene({
        "name": "floor_and_wall",
        "materials": {"white": {"type": "diffuse", "reflectance": [0.5] * 3}},
        "meshes": [mesh(floor, "floor"), mesh(wall, "wall")],
        "lights": [{"type": "point", "position": place(np.array([[0.5, 2.0, 0.5]]))[0].tolist(),
                    "flux": [1.0] * 3}],
        "camera": {"position": cam.tolist(), "direction": look.tolist(), "up": (rot @ [0, 1, 0]).tolist(),
                   "fov_deg": 60},
    })
    return scene, lambda p: scale * np.asarray(p, float) @ rot.T + offset, rot @ [0.0, 1.0, 0.0]


def expected_coverage(h_over_r, probes=PROBES):
    """The probes' exact mean coverage beyond a straight edge at distance h (in units of r)."""
    rho = np.sqrt((np.arange(probes) + 0.5) / probes)
    beyond = np.where(rho > h_over_r, np.arccos(np.minimum(h_over_r / rho, 1.0)) / np.pi, 0.0)
    return 1.0 - beyond.mean()


def segment_coverage(h_over_r):
    """The exact covered fraction of a disc cut by a line at distance h (in units of r)."""
    h = min(h_over_r, 1.0)
    return 1.0 - (np.arccos(h) - h * np.sqrt(1.0 - h * h)) / np.pi


@pytest.mark.parametrize("h", [0.0, 0.05, 0.3, 0.7, 1.0])
def test_the_probes_mean_is_the_discs_covered_fraction(h):
    """The spiral's quadrature of the covered area: within 0.7 % of the disc for every cut."""
    assert abs(expected_coverage(h) - segment_coverage(h)) < 0.007


def test_probes_are_spread_evenly_over_the_unit_disc():
    uv = disc_probes(500, PROBES, np.random.default_rng(0))
    radius = np.linalg.norm(uv, axis=-1)
    assert uv.shape == (500, PROBES, 2) and radius.max() < 1.0
    # Equal-area rings hold one probe each.
    assert np.array_equal(np.floor(radius**2 * PROBES), np.tile(np.arange(PROBES), (500, 1)))


@pytest.mark.parametrize("scale", [1e-3, 1.0, 1e3])
@pytest.mark.parametrize("orientation", [0, 1, 2])
@pytest.mark.parametrize("edge", ["open", "wall"])
def test_coverage_of_a_disc_cut_by_an_edge(scale, orientation, edge):
    rot = rotation(orientation) if orientation else np.eye(3)
    offset = scale * np.array([3.0, -2.0, 5.0]) * orientation
    scene, place, up = floor_and_wall(scale, rot, offset)
    geom = scene_geometry(scene)
    rng = np.random.default_rng(orientation)
    r = 0.05
    n = 2000
    for h in (0.02, 0.5, 0.9, 1.5):
        along = rng.uniform(0.3, 0.7, n)
        # Distance h·r from the open edge z = 0, or from the wall at x = 1.
        local = (np.column_stack([along, np.zeros(n), np.full(n, h * r)]) if edge == "open"
                 else np.column_stack([1.0 - h * r * np.ones(n), np.zeros(n), along]))
        point = place(local)
        normal = np.tile(up, (n, 1))
        c, crease = disc_coverage(geom, point, normal, np.full(n, r * scale), rng, PROBES)
        want = expected_coverage(h)
        sigma = max(c.std(), 1.0 / PROBES) / np.sqrt(n)
        assert abs(c.mean() - want) < 5 * sigma, (h, c.mean(), want)
        if h >= 1.0:
            assert (c == 1.0).all() and not crease.any()
        elif edge == "open":
            # The floor just ends: nothing stands in the disc.
            assert not crease.any()
        else:
            # A probe beyond the wall is hidden behind it: the disc meets another surface.
            assert np.array_equal(crease, c < 1.0)


def test_coverage_is_one_in_the_open_and_for_a_zero_radius():
    scene, place, up = floor_and_wall(1.0, np.eye(3), np.zeros(3))
    geom = scene_geometry(scene)
    point = place([[0.5, 0.0, 0.5], [0.2, 0.0, 0.6], [1.0, 0.0, 0.0]])
    normal = np.tile(up, (3, 1))
    c, crease = disc_coverage(geom, point, normal, np.array([0.1, 0.1, 0.0]), np.random.default_rng(1))
    assert np.array_equal(c, [1.0, 1.0, 1.0]) and not crease.any()
    c, crease = disc_coverage(geom, point[:0], normal[:0], np.zeros(0), np.random.default_rng(1))
    assert c.shape == (0,) and crease.shape == (0,)


def test_a_curved_surface_is_covered_where_its_photons_would_count():
    """On a sphere the disc leaves the surface by (ρ r)² / 2R: within the estimate's slab
    (PLANE_SLOPE · ρ r) for r ≤ 0.2 R, so a small disc is fully covered."""
    scene = parse_scene({
        "name": "ball",
        "materials": {"white": {"type": "diffuse", "reflectance": [0.5] * 3}},
        "spheres": [{"name": "ball", "material": "white", "center": [0, 0, 0], "radius": 1.0}],
        "lights": [{"type": "point", "position": [0, 3, 0], "flux": [1.0] * 3}],
        "camera": {"position": [0, 0, -4], "direction": [0, 0, 1], "up": [0, 1, 0], "fov_deg": 40},
    })
    geom = scene_geometry(scene)
    rng = np.random.default_rng(3)
    normal = rng.normal(size=(500, 3))
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    c, crease = disc_coverage(geom, normal.copy(), normal, np.full(500, 0.15), rng)
    assert (c == 1.0).all() and not crease.any()
    c, _ = disc_coverage(geom, normal.copy(), normal, np.full(500, 0.6), rng)
    assert c.mean() < 0.9


def test_corrected_estimate_at_an_edge_is_the_point_lights_irradiance():
    """Photons of a point light over the floor square, drawn from the exact density: near the
    open edge the estimate over the whole disc is about half the irradiance, over the covered
    part it is the irradiance ``E = Φ cos θ / (4π d²)`` (a point light over a plane)."""
    from photonlab.photonmap import PhotonMap
    from photonlab.render.estimate import irradiance_estimate

    scene, place, up = floor_and_wall(1.0, np.eye(3), np.zeros(3))
    geom = scene_geometry(scene)
    rng = np.random.default_rng(7)
    light, flux = np.array([0.5, 0.5, 0.5]), 1.0
    # Directions uniform on the sphere; keep those that land on the floor square.
    n_emit = 2_000_000
    d = rng.normal(size=(n_emit, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    down = d[:, 1] < 0
    hit = light - (light[1] / d[down, 1])[:, None] * d[down]
    on = (hit[:, 0] >= 0) & (hit[:, 0] <= 1) & (hit[:, 2] >= 0) & (hit[:, 2] <= 1)
    pos, dirs = hit[on], d[down][on]
    pm = PhotonMap(pos, dirs, np.full((len(pos), 3), flux / n_emit), normal=np.tile([0.0, 1.0, 0.0], (len(pos), 1)),
                   surface=np.zeros(len(pos), int))
    # Points along the open edge, a disc's diameter apart (independent estimates), about a
    # tenth of a radius from the edge.
    k, m = 100, 30
    probe = np.column_stack([np.linspace(0.2, 0.8, m), np.zeros(m), np.full(m, 0.001)])
    normal = np.tile([0.0, 1.0, 0.0], (m, 1))
    e, r = irradiance_estimate(pm, probe, normal, k)
    assert r.max() < 0.6 / m
    c, _ = disc_coverage(geom, probe, normal, r, rng, 64)
    to = light - probe
    dist = np.linalg.norm(to, axis=1)
    exact = flux * (to[:, 1] / dist) / (4 * np.pi * dist**2)
    # About k·c photons per estimate: relative σ ≈ 1/√(k c), its mean's σ/√m. The irradiance
    # rises into the floor by 3 r per unit: the covered half's centroid (0.42 r in) reads
    # about 1 % more, within the tolerance.
    sigma = 1.0 / np.sqrt(k * c.mean()) / np.sqrt(m)
    covered = (e[:, 0] / c / exact).mean()
    assert abs(covered - 1.0) < 5 * sigma, covered
    # Divided by the whole disc, the estimate reads only the covered fraction.
    whole = (e[:, 0] / exact).mean()
    assert abs(whole - c.mean()) < 5 * sigma * c.mean(), (whole, c.mean())
