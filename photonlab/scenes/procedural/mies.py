"""The "Mies house": a glass pavilion after Mies van der Rohe (units: metres).

Part Farnsworth House, part Barcelona Pavilion: on a travertine podium stand a thin roof
slab on eight slender white steel columns, a glass room with floor-to-ceiling panes
(each pane a closed 12 mm slab of glass, ior 1.5, between white mullions), an open porch
under the same roof, a freestanding golden onyx wall and a dark ebony wall inside, a long
travertine wall and a dark green marble wall outside, and a shallow reflecting pool, on
a lawn ringed by woods.

The light is the sun and sky of a date, time and place (:mod:`.solar`): by default Plano,
Illinois (the Farnsworth House, 41.63° N, 88.54° W, US Central Daylight Time) at the
September equinox at 15:00. ``time="18:00"`` gives a lower, redder, dimmer sun and long
shadows. The camera stands on the lawn in front of the pool at eye height, looking at the
house across the pool and into the glass room.

The house is turned so that the evening sun lights what the camera sees: its glass
front faces 20° west of south (``facing=200``, degrees from north). Facing due south,
the 6 pm sun (9° high, from 262°) grazed the front (cos θ = 0.13), the camera saw
surfaces lit mostly by the blue sky, and the 6 pm image was darker but no warmer than
the 3 pm one; and on the columns, whose faces are a few pixels wide, sunlit west faces
(0.98) beside shaded south faces made speckle. Turned, the 6 pm sun lights the front at
cos θ = 0.46 and the west faces at 0.88, the 3 pm sun (39° high, from 225°, behind the
camera) at 0.70 and 0.33: at either time the two sides differ at most about twofold.

Scene axes: +y up, +z the way the glass front faces (compass azimuth ``facing``), +x
90° anticlockwise of it on the compass (``facing − 90°``); with ``facing=180``, +x is east
and −z north. The sides below are named for ``facing=180``.
"""

from __future__ import annotations

import numpy as np

from . import daylight_scene, fractal, solar
from .options import check_options, daylight_options, number

NAME = "mies"
DEFAULTS = {"time": "15:00", "date": "2026-09-22", "latitude": 41.63, "longitude": -88.54,
            "utc_offset": -5.0, "turbidity": 2.2, "sky": True, "facing": 200.0}

MATERIALS = {
    "travertine": {"type": "diffuse", "reflectance": [0.62, 0.58, 0.50]},
    "white_steel": {"type": "diffuse", "reflectance": [0.80, 0.80, 0.77]},
    "roof": {"type": "diffuse", "reflectance": [0.78, 0.78, 0.76]},
    "onyx": {"type": "diffuse", "reflectance": [0.80, 0.56, 0.28]},
    "ebony": {"type": "diffuse", "reflectance": [0.07, 0.05, 0.04]},
    "green_marble": {"type": "diffuse", "reflectance": [0.10, 0.19, 0.14]},
    "lawn": {"type": "diffuse", "reflectance": [0.17, 0.24, 0.09]},
    "trees": {"type": "diffuse", "reflectance": [0.06, 0.11, 0.04]},
    "hedge": {"type": "diffuse", "reflectance": [0.07, 0.13, 0.05]},
    "bark": {"type": "diffuse", "reflectance": [0.13, 0.10, 0.08]},
    "undergrowth": {"type": "diffuse", "reflectance": [0.03, 0.05, 0.025]},
    "glass": {"type": "dielectric", "ior": 1.5},
    "water": {"type": "mixture", "diffuse": [0.03, 0.06, 0.07], "specular": [0.5, 0.5, 0.5],
              "weights": [1.0, 1.0]},
}

# Heights (m).
PODIUM_TOP = 0.45
ROOF_UNDERSIDE = 3.55
ROOF_TOP = 3.85
GLASS_THICKNESS = 0.012
GAP = 0.002  # glass stops this short of what it meets, so no two surfaces touch

# Plan extents (m): x from west to east, z from north to south.
PODIUM = (-11.0, 11.0, -7.5, 9.5)
ROOF = (-6.0, 6.5, -4.5, 3.0)
ROOM = (-5.0, 3.5, -3.0, 1.5)       # the glass room; east of it the open porch
POOL = (-9.0, -1.5, 4.2, 8.3)
COLUMNS_X = (-5.6, -1.9, 1.9, 5.6)
COLUMNS_Z = (-3.9, 2.4)
CAMERA_POSITION = (-7.0, 1.65, 12.5)  # on the lawn, eye height
CAMERA_TARGET = (-0.5, 1.9, -1.5)


def options(given):
    given = check_options(NAME, given, DEFAULTS)
    return {**daylight_options(NAME, given), "facing": number(NAME, "facing", given["facing"], 0.0, 360.0)}


def _box(name, material, lo, hi):
    v, f = fractal.box_mesh(lo, hi)
    return {"name": name, "material": material, "vertices": v, "faces": f}


def _glass_panes(x0, x1, z0, z1, y0, y1, n_panes, axis, prefix):
    """Panes along one side of the room: ``axis`` 'x' (side at z = z0 = z1) or 'z' (at x = x0 = x1).

    Returns the pane meshes and the mullions between them (white steel, 5 cm square).
    """
    panes, mullions = [], []
    t, m = GLASS_THICKNESS / 2, 0.025
    if axis == "x":
        edges = np.linspace(x0, x1, n_panes + 1)
        for i in range(n_panes):
            a, b = edges[i] + (m + GAP), edges[i + 1] - (m + GAP)
            panes.append(_box(f"{prefix}_pane{i}", "glass", [a, y0 + GAP, z0 - t], [b, y1 - GAP, z0 + t]))
        for e in edges:
            mullions.append(fractal.box_mesh([e - m, y0, z0 - m], [e + m, y1, z0 + m]))
    else:
        edges = np.linspace(z0, z1, n_panes + 1)
        for i in range(n_panes):
            a, b = edges[i] + (m + GAP), edges[i + 1] - (m + GAP)
            panes.append(_box(f"{prefix}_pane{i}", "glass", [x0 - t, y0 + GAP, a], [x0 + t, y1 - GAP, b]))
        for e in edges[1:-1]:
            mullions.append(fractal.box_mesh([x0 - m, y0, e - m], [x0 + m, y1, e + m]))
    return panes, mullions


def geometry():
    """The pavilion's quads and meshes (JSON objects; mesh arrays as NumPy arrays)."""
    px0, px1, pz0, pz1 = PODIUM
    g = 30.0
    quads = [
        {"name": "lawn", "material": "lawn",
         "vertices": [[-g, 0.0, -g], [-g, 0.0, g], [g, 0.0, g], [g, 0.0, -g]]},
        {"name": "pool_water", "material": "water",
         "vertices": [[POOL[0], PODIUM_TOP + 0.005, POOL[2]], [POOL[0], PODIUM_TOP + 0.005, POOL[3]],
                      [POOL[1], PODIUM_TOP + 0.005, POOL[3]], [POOL[1], PODIUM_TOP + 0.005, POOL[2]]]},
    ]
    meshes = [
        _box("podium", "travertine", [px0, 0.0, pz0], [px1, PODIUM_TOP, pz1]),
        _box("roof", "roof", [ROOF[0], ROOF_UNDERSIDE, ROOF[2]], [ROOF[1], ROOF_TOP, ROOF[3]]),
    ]
    # Eight slender columns, cruciform in plan (two crossed 18 × 4 cm plates).
    columns = []
    for x in COLUMNS_X:
        for z in COLUMNS_Z:
            a = fractal.box_mesh([x - 0.09, PODIUM_TOP, z - 0.02], [x + 0.09, ROOF_UNDERSIDE, z + 0.02])
            b = fractal.box_mesh([x - 0.02, PODIUM_TOP, z - 0.09], [x + 0.02, ROOF_UNDERSIDE, z - 0.02])
            c = fractal.box_mesh([x - 0.02, PODIUM_TOP, z + 0.02], [x + 0.02, ROOF_UNDERSIDE, z + 0.09])
            columns += [a, b, c]
    v, f = fractal.merge_meshes(columns)
    meshes.append({"name": "columns", "material": "white_steel", "vertices": v, "faces": f})

    # The glass room: panes on all four sides, the south and north sides run the full width.
    x0, x1, z0, z1 = ROOM
    y0, y1 = PODIUM_TOP, ROOF_UNDERSIDE
    t = GLASS_THICKNESS / 2 + 0.03
    glass, mullions = [], []
    for args in ((x0, x1, z1, z1, y0, y1, 4, "x", "south"), (x0, x1, z0, z0, y0, y1, 4, "x", "north"),
                 (x1, x1, z0 + t, z1 - t, y0, y1, 2, "z", "east"), (x0, x0, z0 + t, z1 - t, y0, y1, 2, "z", "west")):
        p, m = _glass_panes(*args)
        glass += p
        mullions += m
    v, f = fractal.merge_meshes(mullions)
    meshes.append({"name": "mullions", "material": "white_steel", "vertices": v, "faces": f})
    meshes += glass

    meshes += [
        # Inside: the freestanding onyx wall (full height) and a lower dark ebony wall.
        _box("onyx_wall", "onyx", [-2.6, PODIUM_TOP, -1.15], [0.6, ROOF_UNDERSIDE - 0.001, -0.95]),
        _box("ebony_wall", "ebony", [1.5, PODIUM_TOP, -2.5], [1.7, 2.6, -0.4]),
        # Outside: a long travertine wall to the north, a green marble wall by the pool.
        _box("travertine_wall", "travertine", [-10.6, PODIUM_TOP, -7.2], [-3.0, 3.4, -6.9]),
        _box("marble_wall", "green_marble", [-10.6, PODIUM_TOP, -6.9], [-10.3, 3.0, -2.0]),
        # A low bench on the porch.
        _box("bench", "travertine", [4.2, PODIUM_TOP, -3.2], [5.8, PODIUM_TOP + 0.42, -2.6]),
    ]
    meshes += _tree_line(g)
    return quads, meshes


def crown_meshes(centers, radii, rng, segments=(24, 16), roughness=0.16):
    """Closed, lumpy ellipsoids: tree crowns and hedge bushes, all in one mesh.

    A latitude-longitude sphere per crown, scaled by ``radii`` (n, 3) and displaced radially
    by a few random waves of the direction, so every crown has its own rounded, uneven
    shape: lit on the sun's side, in its own shade on the other, casting soft-edged
    shadows (where a box has three flat faces of one tone each). The triangles are small
    enough (24 around, 16 from pole to pole) that the light turns smoothly across a
    crown instead of in facets.

    Parameters
    ----------
    centers, radii : ndarray of shape (n, 3)
    rng : numpy.random.Generator
    segments : (int, int)
        Around and from pole to pole.
    roughness : float
        Relative size of the bumps.

    Returns
    -------
    vertices : ndarray of shape (n · V, 3)
    faces : ndarray of shape (n · F, 3)
    """
    nu, nv = segments
    u = np.linspace(0, 2 * np.pi, nu + 1)
    v = np.linspace(0, np.pi, nv + 1)
    vv, uu = np.meshgrid(v, u, indexing="ij")
    # The seam's last column repeats the first exactly, so the surface is closed.
    d = np.stack([np.sin(vv) * np.cos(uu), np.cos(vv), np.sin(vv) * np.sin(uu)], -1).reshape(-1, 3)
    pole = np.isclose(np.abs(d[:, 1]), 1.0)
    d[pole] = np.sign(d[pole]) * [0.0, 1.0, 0.0]
    faces = fractal.grid_faces(nv, nu)
    n = len(centers)
    # Four random plane waves over the direction per crown: smooth lumps, seeded.
    k = rng.normal(size=(n, 4, 3)) * 2.2
    phase = rng.uniform(0, 2 * np.pi, (n, 4))
    bumps = np.sin(np.einsum("nkc,vc->nvk", k, d) + phase[:, None, :]).mean(axis=2)
    scale = 1 + roughness * 2 * bumps                                      # (n, V)
    verts = centers[:, None, :] + radii[:, None, :] * d[None] * scale[..., None]
    offsets = (np.arange(n) * len(d))[:, None, None]
    return verts.reshape(-1, 3), (faces[None] + offsets).reshape(-1, 3)


def _tree_line(g, seed=1951):
    """Woods around the lawn's edge: rows of lumpy crowns on trunks, a low hedge to the west.

    Behind the crowns a dark band of undergrowth (thin boxes at the very edge) closes the
    gaps between them: beyond the lawn's edge eye rays would leave the scene below the
    horizon and see nothing. The trees to the south (+z, 3 to 5 m) and the hedge to the
    west (−x, 1.8 to 2.4 m) are low, so the evening sun still reaches the house over them.

    Returns
    -------
    list of dict
        Meshes: ``trees`` (crowns), ``hedge``, ``trunks`` and ``undergrowth``.
    """
    rng = np.random.default_rng(seed)
    crowns_c, crowns_r, hedge_c, hedge_r, trunks, backing = [], [], [], [], [], []
    tall = {"north": (6.0, 11.0), "east": (5.0, 9.0), "south": (3.0, 5.0)}
    for side, (low, high) in tall.items():
        along = np.arange(-g + 1.5, g - 1.0, 3.2) + rng.uniform(-0.8, 0.8, int(np.ceil((2 * g - 2.5) / 3.2)))
        for row, inset in enumerate((1.6, 3.4)):
            a = along + (1.6 if row else 0.0)
            h = rng.uniform(low, high, len(a)) * (1.0 if row == 0 else 0.8)
            rh = rng.uniform(1.6, 2.4, len(a))                      # crown half-width
            rv = np.minimum(h * 0.42, rh * 1.5)                     # crown half-height
            inward = inset + rng.uniform(-0.4, 0.4, len(a))
            if side == "north":
                x, z = a, np.full(len(a), -g + inward)
            elif side == "south":
                x, z = a, np.full(len(a), g - inward)
            else:
                x, z = np.full(len(a), g - inward), a
            crowns_c.append(np.stack([x, h - rv, z], 1))
            crowns_r.append(np.stack([rh, rv, rh * rng.uniform(0.85, 1.15, len(a))], 1))
            for xi, zi, top in zip(x, z, h - 2 * rv + 0.3):
                trunks.append(fractal.cylinder_mesh([xi, 0.0, zi], max(top, 0.5), 0.16, 8))
        for lo, hi in _edge_segments(g, side, 0.6 * low):
            backing.append(fractal.box_mesh(lo, hi))
    # The west hedge: overlapping low bushes, with undergrowth behind.
    a = np.arange(-g + 0.8, g - 0.5, 1.3)
    h = rng.uniform(1.8, 2.4, len(a))
    hedge_c.append(np.stack([np.full(len(a), -g + 1.2), h * 0.5, a + rng.uniform(-0.2, 0.2, len(a))], 1))
    hedge_r.append(np.stack([rng.uniform(0.9, 1.1, len(a)), h * 0.5, rng.uniform(0.9, 1.2, len(a))], 1))
    for lo, hi in _edge_segments(g, "west", 1.5):
        backing.append(fractal.box_mesh(lo, hi))

    meshes = []
    v, f = crown_meshes(np.concatenate(crowns_c), np.concatenate(crowns_r), rng)
    meshes.append({"name": "trees", "material": "trees", "vertices": v, "faces": f})
    v, f = crown_meshes(np.concatenate(hedge_c), np.concatenate(hedge_r), rng, roughness=0.1)
    meshes.append({"name": "hedge", "material": "hedge", "vertices": v, "faces": f})
    v, f = fractal.merge_meshes(trunks)
    meshes.append({"name": "trunks", "material": "bark", "vertices": v, "faces": f})
    v, f = fractal.merge_meshes(backing)
    meshes.append({"name": "undergrowth", "material": "undergrowth", "vertices": v, "faces": f})
    return meshes


def _edge_segments(g, side, height, depth=0.5):
    """A thin box along one edge of the lawn (its outermost ``depth`` metres)."""
    if side == "north":
        return [([-g, 0.0, -g], [g, height, -g + depth])]
    if side == "south":
        return [([-g, 0.0, g - depth], [g, height, g])]
    if side == "east":
        return [([g - depth, 0.0, -g], [g, height, g])]
    return [([-g, 0.0, -g], [-g + depth, height, g])]


def build(time, date, latitude, longitude, utc_offset, turbidity, sky, facing):
    day = solar.daylight(date, time, latitude, longitude, utc_offset, turbidity, scene=NAME, z_azimuth=facing)
    quads, meshes = geometry()
    position = np.array(CAMERA_POSITION)
    target = np.array(CAMERA_TARGET)
    direction = (target - position) / np.linalg.norm(target - position)
    options = {"time": time, "date": date.isoformat(), "latitude": latitude, "longitude": longitude,
               "utc_offset": utc_offset, "turbidity": turbidity, "sky": sky, "facing": facing}
    return daylight_scene(NAME, "generated by photonlab.scenes.procedural.mies: a glass pavilion after Mies van der Rohe",
                          options, day, position, direction, 62.0, MATERIALS, quads=quads, meshes=meshes)


def ground_points(spacing=0.5):
    """Points on the open ground around the house (podium top and lawn), facing up.

    Leaves out the roof's footprint (plus 0.5 m), the walls, the pool and the podium's
    edge, so every point sees the sky unless something casts a shadow on it.

    Returns
    -------
    points, normals : ndarray of shape (n, 3)
    """
    xs = np.arange(-16.0, 16.0 + 1e-9, spacing)
    zs = np.arange(-12.0, 14.0 + 1e-9, spacing)
    x, z = (a.ravel() for a in np.meshgrid(xs, zs, indexing="ij"))
    px0, px1, pz0, pz1 = PODIUM

    def inside(box, margin=0.0):
        return (x > box[0] - margin) & (x < box[1] + margin) & (z > box[2] - margin) & (z < box[3] + margin)

    on_podium = inside(PODIUM, -0.2)
    near_edge = inside(PODIUM, 0.2) & ~on_podium
    keep = ~near_edge & ~inside(ROOF, 0.5) & ~inside(POOL, 0.2)
    keep &= ~inside((-10.8, -2.8, -7.4, -6.7), 0.1) & ~inside((-10.8, -10.1, -7.0, -1.8), 0.1)
    y = np.where(on_podium, PODIUM_TOP, 0.0) + 1e-3
    points = np.stack([x, y, z], axis=1)[keep]
    return points, np.tile([0.0, 1.0, 0.0], (len(points), 1))


def sun_only(scene):
    """The scene lit by its sun alone (no sky): what the shadows on :func:`ground_points`
    are measured in, with :func:`photonlab.render.direct.shadowed_fraction`."""
    from dataclasses import replace

    from ..model import SunLight

    suns = tuple(light for light in scene.lights if isinstance(light, SunLight))
    return replace(scene, lights=suns, _cache=scene._cache)
