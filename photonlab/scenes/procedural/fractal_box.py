"""The fractal Box: the lecture's Box with rough, fractal walls.

Camera, light, materials and the mirror and glass spheres are those of ``box.json``; each
of its five walls (floor, ceiling, back, red left, green right) becomes a grid of
``resolution × resolution`` cells (two triangles each) over the wall's quad, displaced along
the wall's inward normal by a fractal heightfield (fBm by spectral synthesis,
:func:`.fractal.fbm_heightfield`):

- the largest displacement is ``amplitude`` times the box's size (10 % by default, about
  5.5 cm), and ``roughness`` 0.5 is Hurst exponent H = 1 (``roughness = 2^-H``): the
  spectrum holds every scale at once, hills and valleys as large as the wall with finer
  and finer crumples on them, like Jensen's fractal Box (crumpled rock, not a fine stucco);
- the displacement is pinned to zero at the walls' edges (a smooth taper over the outer
  :data:`EDGE_MARGIN` of each side), so walls still meet along the box's edges;
- on the ceiling it only rises (out of the room: the heights folded to −|h|), so nothing
  hangs below the light to be grazed by it or to shadow the walls' tops; it is zero over
  the light and grows smoothly to full size at ``light_margin`` from the light's rectangle
  (12 cm by default, a gentle slope): the light (0.1 mm below the ceiling) is never
  buried and hangs under a shallow vault, not in a recess;
- near the spheres it is held down (on every wall), so no bump pokes into a sphere: a
  bump of height h at distance g from a sphere's surface is kept under g / 1.5.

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
DEFAULTS = {"resolution": 128, "amplitude": 0.1, "roughness": 0.5, "seed": 7, "light_margin": 120.0}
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


#: Fraction of each wall's side over which its relief tapers to zero towards the wall's
#: edges. Wide enough that the hills lean gently into the box's edges; at 8 % the relief
#: fell off in a steep step along every seam.
EDGE_MARGIN = 0.12


def light_clearance(points, light_lo, light_hi, light_margin):
    """The ceiling's relief factor around the light.

    Parameters
    ----------
    points : ndarray of shape (..., 3)
        Points of the (flat) ceiling.
    light_lo, light_hi : ndarray of shape (3,)
        Corners of the light's rectangle.
    light_margin : float
        Distance (in x and z, scene units) from the rectangle at which the factor reaches 1.

    Returns
    -------
    ndarray of shape (...)
        0 over the rectangle, ``smoothstep(d / light_margin)`` at distance d from it.
    """
    dx = np.maximum(np.maximum(light_lo[0] - points[..., 0], points[..., 0] - light_hi[0]), 0)
    dz = np.maximum(np.maximum(light_lo[2] - points[..., 2], points[..., 2] - light_hi[2]), 0)
    d = np.hypot(dx, dz)
    return _smoothstep(d / light_margin) if light_margin > 0 else (d > 0).astype(float)


def sphere_clearance(points, spheres, height, cell=0.0):
    """The relief factor that keeps displacements of at most ``height`` out of the spheres.

    At a point whose gap to a sphere's surface is ``g = |p − c| − r`` the factor is
    ``min(1, g / (1.5 · height))``: displaced by at most ``height`` times the factor, the
    point stays a third of its gap away from the sphere. A sphere resting on the floor has
    ``g ≈ d² / (2r)`` at distance d from its contact point, so the floor's bumps fade out
    quadratically towards it and the sphere still rests on the floor.

    The mesh is flat between its vertices, so the gap is taken ``cell`` (the diagonal of a
    grid cell) smaller than at the vertex: every point of a triangle lies within ``cell`` of
    each of its corners, so its gap is at least a corner's gap minus ``cell``, and the
    triangle clears the sphere as its corners do. Without it, the triangles around a
    contact point rose through the sphere between their corners, and photons that got
    inside the mirror ball bounced there until the tracer stopped them.

    Parameters
    ----------
    points : ndarray of shape (..., 3)
    spheres : list of (ndarray of shape (3,), float)
        Centres and radii.
    height : float
        The largest displacement.
    cell : float
        The longest distance between two corners of one grid cell.

    Returns
    -------
    ndarray of shape (...)
    """
    factor = np.ones(points.shape[:-1])
    if height <= 0:
        return factor
    for c, r in spheres:
        gap = np.linalg.norm(points - c, axis=-1) - r - cell
        factor = np.minimum(factor, np.clip(gap / (1.5 * height), 0.0, 1.0))
    return factor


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
    height = amplitude * size
    # One independent stream per wall, so a wall's surface does not depend on the others.
    streams = np.random.SeedSequence(seed).spawn(len(WALLS))
    meshes = []
    n = resolution
    for wall, stream in zip(WALLS, streams):
        q = np.asarray(quads[wall]["vertices"], dtype=float)
        h = fractal.fbm_heightfield(n, n, -np.log2(roughness), np.random.default_rng(stream))
        points, u, v = fractal.bilinear_grid(q, n, n)
        cell = max(np.linalg.norm(points[1:, 1:] - points[:-1, :-1], axis=-1).max(),
                   np.linalg.norm(points[1:, :-1] - points[:-1, 1:], axis=-1).max())
        mask = fractal.edge_taper(u, v, EDGE_MARGIN) * sphere_clearance(points, spheres, height, cell)
        if wall == "ceiling":
            # The ceiling's relief is folded upwards (−|h|, a ridged fractal): nothing of it
            # hangs below the light's plane, where the light would graze it (a speckled
            # halo) or it would shadow the walls' tops; and it fades out gently towards the
            # light, so the light hangs under a shallow vault, not in a recess.
            h = -np.abs(h)
            mask = mask * light_clearance(points, light_lo, light_hi, light_margin)
        # Displace along the normal that points into the box, so positive heights are bumps.
        normal = np.cross(q[2] - q[0], q[3] - q[1])
        normal /= np.linalg.norm(normal)
        if normal @ (center - q.mean(axis=0)) < 0:
            normal = -normal
        vertices, faces = fractal.displaced_patch(q, n, n, height * h * mask, normal)
        meshes.append({"name": wall, "material": quads[wall]["material"], "vertices": vertices, "faces": faces})
    tree = copy.deepcopy({k: v for k, v in box.items() if k not in ("quads", "triangulation")})
    tree["name"] = NAME
    tree["source"] = ("generated by photonlab.scenes.procedural.fractal_box: the Box (box.json) with its "
                      "five walls replaced by fractal (fBm) surfaces")
    tree["generator"] = {"scene": NAME, "options": {"resolution": resolution, "amplitude": amplitude,
                                                    "roughness": roughness, "seed": seed,
                                                    "light_margin": light_margin}}
    tree["meshes"] = meshes
    return tree
