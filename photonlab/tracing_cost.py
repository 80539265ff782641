"""What tracing costs: the "illumination decoupled from geometry" benchmark (slide "Fractal
Box: photon cost"), the same photons traced through the Box and fractal Boxes
(:mod:`photonlab.scenes.procedural.fractal_box`) of growing triangle count.
"""

from __future__ import annotations

import statistics
import time

from .geometry import scene_geometry
from .tracer import trace_photons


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
    from .scenes.generators import _to_json_lists
    from .scenes import load_scene, parse_scene
    from .scenes.procedural.fractal_box import NAME, build, options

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
    t0 = time.perf_counter()
    scene = make_scene()
    scene_geometry(scene)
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
