"""The fractal Box: the lecture's Box with rough, fractal walls.

Camera, light, materials and the mirror and glass spheres are those of ``box.json``; each
of its five walls (floor, ceiling, back, red left, green right) becomes a grid of
``resolution × resolution`` cells (two triangles each) over the wall's quad, displaced along
the wall's normal by a diamond-square heightfield (:mod:`.fractal`):

- the amplitude is ``amplitude`` times the box's size (10 % by default, about 5.5 cm), with
  ``roughness`` 0.5: a strong relief of hills and valleys, not a fine stucco;
- the displacement is pinned to zero at the walls' edges (a smooth taper), so walls still
  meet along the box's edges;
- on the ceiling it goes only upwards (out of the room), and it is zero under the light and
  within ``light_margin`` of it, so the light (0.1 mm below the ceiling) is never buried
  and nothing casts a shadow next to it;
- on the floor it is held down near the points where the spheres touch the floor, so no
  bump pokes into a sphere.

With the default ``resolution=128`` the walls hold 5 · 2 · 128² = 163 840 triangles.

:func:`photonlab.tracing_cost.photon_cost_by_triangles` is the "illumination decoupled from
geometry" benchmark: the same photons traced through boxes of growing triangle count.
"""

from __future__ import annotations

import copy
import json
from importlib import resources

import numpy as np

from . import fractal
from .options import check_options, integer, number

NAME = "fractal_box"
DEFAULTS = {"resolution": 128, "amplitude": 0.1, "roughness": 0.5, "seed": 7, "light_margin": 25.0}
WALLS = ("floor", "ceiling", "back", "right_green", "left_red")


def options(given):
    """Validated, complete options (raises SceneError)."""
    o = check_options(NAME, given, DEFAULTS)
    return {
        "resolution": integer(NAME, "resolution", o["resolution"], 1, 2048),
        "amplitude": number(NAME, "amplitude", o["amplitude"], 0.0, 0.12),
        "roughness": number(NAME, "roughness", o["roughness"], 0.05, 0.95),
        "seed": integer(NAME, "seed", o["seed"], 0),
        "light_margin": number(NAME, "light_margin", o["light_margin"], 0.0, 200.0),
    }


def box_tree():
    """The built-in ``box.json`` as a JSON tree (a fresh copy)."""
    text = resources.files("photonlab.scenes").joinpath("data", "box.json").read_text()
    return json.loads(text)


def _smoothstep(x):
    t = np.clip(x, 0.0, 1.0)
    return t * t * (3 - 2 * t)


def build(resolution, amplitude, roughness, seed, light_margin):
    """The scene's JSON tree; meshes hold NumPy arrays ``vertices`` (V, 3) and ``faces`` (F, 3)."""
    box = box_tree()
    quads = {q["name"]: q for q in box["quads"]}
    corners = np.concatenate([np.asarray(q["vertices"], dtype=float) for q in quads.values()])
    center = 0.5 * (corners.min(axis=0) + corners.max(axis=0))
    size = float((corners.max(axis=0) - corners.min(axis=0)).max())
    light = np.asarray(box["light"]["quad"], dtype=float)
    light_lo, light_hi = light.min(axis=0), light.max(axis=0)
    spheres = [(np.asarray(s["center"], dtype=float), float(s["radius"])) for s in box["spheres"]]
    # One independent stream per wall, so a wall's surface does not depend on the others.
    streams = np.random.SeedSequence(seed).spawn(len(WALLS))
    meshes = []
    n = resolution
    for wall, stream in zip(WALLS, streams):
        q = np.asarray(quads[wall]["vertices"], dtype=float)
        h = fractal.heightfield(n, n, roughness, np.random.default_rng(stream))
        points, u, v = fractal.bilinear_grid(q, n, n)
        mask = fractal.edge_taper(u, v)
        if wall == "ceiling":
            # The ceiling's relief goes only upwards, away from the room: nothing hangs
            # below the light's plane to cut into it or shadow the ceiling next to it.
            h = -(h + 1.0) / 2.0
            # Distance (in x, z) from the light's rectangle: no displacement within the
            # rectangle, a smooth ramp up to full displacement light_margin beyond it.
            dx = np.maximum(np.maximum(light_lo[0] - points[..., 0], points[..., 0] - light_hi[0]), 0)
            dz = np.maximum(np.maximum(light_lo[2] - points[..., 2], points[..., 2] - light_hi[2]), 0)
            d = np.hypot(dx, dz)
            mask = mask * (_smoothstep(d / light_margin) if light_margin > 0 else (d > 0))
        if wall == "floor":
            # A sphere of radius r resting on the floor is d²/(2r) above it at distance d
            # from the contact point; keeping the bumps under A·(d/R)² with R² = 2·r·A·1.5
            # leaves a margin everywhere.
            a = amplitude * size
            for c, r in spheres:
                if abs(c[1] - r - q[:, 1].mean()) < 0.05 * r and a > 0:
                    d2 = (points[..., 0] - c[0]) ** 2 + (points[..., 2] - c[2]) ** 2
                    mask = mask * np.minimum(1.0, d2 / (3.0 * r * a))
        # Displace along the normal that points into the box, so positive heights are bumps.
        normal = np.cross(q[2] - q[0], q[3] - q[1])
        normal /= np.linalg.norm(normal)
        if normal @ (center - q.mean(axis=0)) < 0:
            normal = -normal
        displacement = amplitude * size * h * mask
        vertices, faces = fractal.displaced_patch(q, n, n, displacement, normal)
        meshes.append({"name": wall, "material": quads[wall]["material"], "vertices": vertices, "faces": faces})
    tree = copy.deepcopy({k: v for k, v in box.items() if k not in ("quads", "triangulation")})
    tree["name"] = NAME
    tree["source"] = ("generated by photonlab.scenes.procedural.fractal_box: the Box (box.json) with its "
                      "five walls replaced by diamond-square fractal surfaces")
    tree["generator"] = {"scene": NAME, "options": {"resolution": resolution, "amplitude": amplitude,
                                                    "roughness": roughness, "seed": seed,
                                                    "light_margin": light_margin}}
    tree["meshes"] = meshes
    return tree
