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

:func:`photon_cost_by_triangles` is the "illumination decoupled from geometry" benchmark:
the same photons traced through boxes of growing triangle count.
"""

from __future__ import annotations

import copy
import json
import statistics
import time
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


def photon_cost_by_triangles(resolutions=(10, 32, 100, 200), n_photons=100_000, repeats=3, seed=1,
                             include_box=True):
    """Trace the same photons through the Box and fractal Boxes of growing triangle count.

    Each scene's acceleration structure is built (and a small warm-up trace run) outside
    the timing; the figure is the median of ``repeats`` runs of a global pass of
    ``n_photons`` photons with the same seed. Pin BLAS to one thread
    (``OPENBLAS_NUM_THREADS=1``) for per-core numbers.

    Parameters
    ----------
    resolutions : sequence of int
        Cells per wall side; a box has ``10 · resolution²`` triangles (10 → 1 000,
        32 → 10 240, 100 → 100 000, 200 → 400 000).
    n_photons : int
        Photons stored in the global map per run.
    repeats : int
    seed : int
    include_box : bool
        Start with the plain Box (10 triangles and two spheres).

    Returns
    -------
    list of dict
        One row per scene, see :func:`trace_cost`.
    """
    from ..loader import load_scene, parse_scene
    from ..generators import _to_json_lists

    scenes = []
    if include_box:
        scenes.append(("box", lambda: load_scene("box")))
    for res in resolutions:
        opts = options({"resolution": int(res)})
        scenes.append((f"fractal_box resolution={res}",
                       lambda opts=opts: parse_scene(_to_json_lists(build(**opts)), origin=NAME)))
    return [trace_cost(label, make, n_photons, repeats, seed) for label, make in scenes]


def trace_cost(label, make_scene, n_photons, repeats, seed=1):
    """Time the global photon pass of one scene: the benchmark row behind the cost figures.

    Parameters
    ----------
    label : str
    make_scene : callable
        Returns the :class:`~photonlab.scenes.Scene`; its loading and acceleration
        structure are timed apart (``build_s``).
    n_photons, repeats, seed : int
        Photons stored per run, runs (the median is kept) and the seed of every run.

    Returns
    -------
    dict
        ``scene``, ``triangles``, ``build_s``, ``photons``, ``repeats``, ``seconds``
        (median trace time),
        ``bounces`` (photon-surface interactions), ``rays`` (rays cast: the bounces plus
        the photons that left the scene), ``bounces_per_s``, ``us_per_bounce``,
        ``us_per_ray``.
    """
    from ...tracer import trace_photons

    t0 = time.perf_counter()
    scene = make_scene()
    scene.geometry
    build_s = time.perf_counter() - t0
    trace_photons(scene, min(2000, n_photons), rng=0)
    times, maps = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        maps = trace_photons(scene, n_photons, 0, rng=seed)
        times.append(time.perf_counter() - t0)
    med = statistics.median(times)
    return {"scene": label, "triangles": int(len(scene.triangles)), "build_s": build_s,
            "photons": int(n_photons), "repeats": int(repeats),
            "seconds": med, "bounces": int(maps.bounces), "rays": int(maps.rays),
            "bounces_per_s": maps.bounces / med, "us_per_bounce": 1e6 * med / maps.bounces,
            "us_per_ray": 1e6 * med / maps.rays}


def format_cost_table(rows, summary=True):
    """The benchmark rows as a plain-text table; ratios are to the first row (and so is the
    ``summary`` line, for a sweep over triangle counts)."""
    base = rows[0]
    lines = [f"{'scene':32s} {'triangles':>10s} {'build s':>8s} {'trace s':>8s} {'rays':>8s} "
             f"{'bounces':>8s} {'us/ray':>7s} {'x ' + base['scene'][:8]:>10s}"]
    for r in rows:
        lines.append(f"{r['scene']:32s} {r['triangles']:10d} {r['build_s']:8.2f} {r['seconds']:8.3f} "
                     f"{r['rays']:8d} {r['bounces']:8d} {r['us_per_ray']:7.2f} "
                     f"{r['us_per_ray'] / base['us_per_ray']:10.2f}")
    last = rows[-1]
    if summary:
        lines.append(f"cost per photon ray: x{last['us_per_ray'] / base['us_per_ray']:.2f} for "
                     f"x{last['triangles'] / max(base['triangles'], 1):.0f} triangles")
    return "\n".join(lines)
