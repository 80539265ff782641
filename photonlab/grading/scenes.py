"""The reference scenes of the graded tests, and the statistics of photon paths in them.

Photons traced through a scene are summarised per *emitted* photon, so that the summaries
of different photons are independent and the counts are multinomial:

- ``first`` / ``second``: the voxel (of a ``VOXELS³`` grid over the scene's bounds) where
  the photon's first / second *stored* hit lies, or one more bin for "none";
- ``count``: how many photons it stored (0, 1, ..., ``MAX_COUNT`` or more);
- ``energy``: the luminance of all the power it stored, per unit luminance of the light's
  flux per photon.

(Counting stored photons directly would not do: one emitted photon stores several, so the
counts of nearby bins are correlated and a chi-square test would fail correct code.)

The statistics of the reference implementation with many photons are stored in
``data/reference.npz`` by :mod:`photonlab.grading.reference_data`.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np

from ..stages.color import LUMINANCE

VOXELS = 4
MAX_COUNT = 8
DATA = Path(__file__).resolve().parent / "data" / "reference.npz"


def _box_json():
    from ..scenes.loader import __file__ as loader_file

    return json.loads((Path(loader_file).parent / "data" / "box.json").read_text())


def box():
    """The lecture's Box: the Cornell box shell with a mirror and a glass sphere.

    Parsed from the built-in ``box.json`` directly (not through the scene registry), so
    the grader depends on the Box's data alone.
    """
    from ..scenes import parse_scene

    return parse_scene(_box_json(), origin="built-in scene 'box'")


def box_point_light():
    """The Box with its square light replaced by an isotropic point light at its centre.

    The flux is the square light's, so the energy bookkeeping matches.
    """
    from ..scenes import parse_scene

    data = _box_json()
    flux = box().lights[0].flux
    data.pop("light", None)
    data["name"] = "box_point_light"
    data["lights"] = [{"type": "point", "position": [278.0, 274.0, 279.6], "flux": [float(f) for f in flux]}]
    return parse_scene(data, origin="box_point_light")


def box_three_lights():
    """The Box lit by three lights of three kinds: its own square light in the ceiling, a
    point light low in the front right, and a tilted parallelogram light (unequal edges, not
    at right angles) on the left wall facing +x and a little down.

    The lights' fluxes are of one order, so each emits a good share of the photons and a
    stage that gets one kind of light wrong changes the maps.
    """
    from ..scenes import parse_scene

    data = _box_json()
    square = data.pop("light")
    data["name"] = "box_three_lights"
    corner = np.array([60.0, 300.0, 150.0])
    edge_u, edge_v = np.array([25.0, 90.0, 40.0]), np.array([0.0, -30.0, 110.0])
    quad = [corner, corner + edge_u, corner + edge_u + edge_v, corner + edge_v]
    data["lights"] = [
        {"type": "area", "quad": square["quad"], "radiance": square["radiance"]},
        {"type": "point", "position": [450.0, 380.0, 120.0], "flux": [300000.0, 200000.0, 100000.0]},
        {"type": "area", "quad": [[float(x) for x in q] for q in quad], "radiance": [8.0, 10.0, 14.0]},
    ]
    return parse_scene(data, origin="box_three_lights")


def closed_box(albedo, flux=(10.0, 20.0, 30.0), size=1.0):
    """A closed cube ``[0, size]³`` of one diffuse RGB albedo with a point light inside.

    Every photon is stored at every bounce until Russian roulette absorbs it, so the stored
    power is ``Φ / (1 − ρ)`` per channel in expectation.
    """
    from ..scenes import parse_scene

    s = float(size)
    c = [[0, 0, 0], [s, 0, 0], [s, s, 0], [0, s, 0], [0, 0, s], [s, 0, s], [s, s, s], [0, s, s]]
    faces = [(0, 1, 2, 3), (4, 5, 6, 7), (0, 1, 5, 4), (3, 2, 6, 7), (0, 3, 7, 4), (1, 2, 6, 5)]
    quads = [{"vertices": [list(map(float, c[i])) for i in f], "material": "wall"} for f in faces]
    return parse_scene({
        "name": "closed_box",
        "materials": {"wall": {"type": "diffuse", "reflectance": [float(a) for a in albedo]}},
        "quads": quads,
        "lights": [{"type": "point", "position": [0.37 * s, 0.52 * s, 0.45 * s],
                    "flux": [float(f) for f in flux]}],
    }, origin="closed_box")


def fingerprint(scene):
    """A hash of the scene's geometry, materials and lights: the stored data's key."""
    h = hashlib.sha1()
    m = scene.materials
    for arr in (scene.triangles, scene.sphere_center, scene.sphere_radius, m.diffuse, m.specular,
                m.weights, m.exponent, m.ior):
        h.update(np.ascontiguousarray(np.round(np.asarray(arr, dtype=float), 9)).tobytes())
    for light in scene.lights:
        h.update(repr(sorted((k, np.round(np.asarray(v, dtype=float), 9).tolist())
                             for k, v in vars(light).items() if k != "name" and not isinstance(v, str)
                             and v is not None)).encode())
    return h.hexdigest()[:16]


def voxel(scene, points, valid=None):
    """The voxel of each point in a ``VOXELS³`` grid over the scene's bounds.

    Parameters
    ----------
    points : ndarray of shape (N, 3)
    valid : ndarray of shape (N,) bool, optional
        Points that are not valid (a photon that missed) go to bin ``VOXELS³``.

    Returns
    -------
    ndarray of shape (N,) int
    """
    lo, hi = scene.bounds
    pad = 1e-6 * (hi - lo).max()
    cell = np.floor((np.asarray(points) - (lo - pad)) / ((hi - lo) + 2 * pad) * VOXELS).astype(np.int64)
    cell = np.clip(cell, 0, VOXELS - 1)
    v = (cell[:, 0] * VOXELS + cell[:, 1]) * VOXELS + cell[:, 2]
    if valid is not None:
        v = np.where(valid, v, VOXELS**3)
    return v


def first_hits(scene, origin, direction):
    """Counts of the voxels where emitted photons first hit the scene (last bin: missed)."""
    from ..geometry import scene_geometry

    hit = scene_geometry(scene).intersect(origin, direction)
    return np.bincount(voxel(scene, hit.point, hit.hit), minlength=VOXELS**3 + 1)


def trace_indexed(scene, pipeline, n, rng, caustic=False, max_bounces=1000):
    """Emit ``n`` photons and trace them, keeping which photon stored each stored photon.

    This is the tracer's own batch step (``photonlab.tracer.emit_photons`` and ``trace_batch``),
    the same code ``trace_photons`` runs for each batch.

    Returns
    -------
    position, power : ndarray of shape (S, 3)
        The stored photons, in the order of their bounces.
    photon : ndarray of shape (S,) int
        The emitted photon each came from, in ``0 .. n-1``.
    """
    from ..tracer import emit_photons, trace_batch

    o, d, pw = emit_photons(scene, pipeline, n, rng, caustic)
    live = np.flatnonzero(pw.max(axis=1) > 0)
    stored, _, _ = trace_batch(scene, pipeline, o[live], d[live], pw[live], rng, caustic, max_bounces)
    # (position, direction, power, photon index, ...): later versions may append fields.
    pos, power, idx = stored[0], stored[2], stored[3]
    return pos, power, live[idx]


def path_statistics(scene, position, power, photon, n):
    """Per-emitted-photon summaries of stored photons (see the module docstring).

    Returns
    -------
    dict of ndarray
        ``first``, ``second`` (``VOXELS³ + 1`` counts), ``count`` (``MAX_COUNT + 1``),
        ``energy_sum``, ``energy_sumsq`` (scalars) and ``n``.
    """
    none = VOXELS**3
    photon = np.asarray(photon)
    v = voxel(scene, position)
    first = np.full(n, none)
    second = np.full(n, none)
    # Stored photons come in bounce order, so a photon's first occurrence is its first store.
    uniq, at = np.unique(photon, return_index=True)
    first[uniq] = v[at]
    rest = np.ones(len(photon), dtype=bool)
    rest[at] = False
    uniq2, at2 = np.unique(photon[rest], return_index=True)
    second[uniq2] = v[rest][at2]
    count = np.minimum(np.bincount(photon, minlength=n), MAX_COUNT)
    flux = sum(np.asarray(light_flux(scene, light)) for light in scene.lights)
    energy = np.bincount(photon, weights=power @ LUMINANCE, minlength=n) * n / float(flux @ LUMINANCE)
    return {
        "first": np.bincount(first, minlength=none + 1),
        "second": np.bincount(second, minlength=none + 1),
        "count": np.bincount(count, minlength=MAX_COUNT + 1),
        "energy_sum": np.array(energy.sum()),
        "energy_sumsq": np.array((energy**2).sum()),
        "n": np.array(n),
    }


def light_flux(scene, light):
    return light.scene_flux(scene)


def load_reference(name, scene):
    """The stored reference statistics of experiment ``name``; check they match ``scene``.

    Raises
    ------
    RuntimeError
        If the data is missing or was made for another version of the scene; the message
        gives the command that regenerates it.
    """
    if not DATA.is_file():
        raise RuntimeError(f"the grader's reference data {DATA} is missing; regenerate it with "
                           "`python -m photonlab.grading.reference_data`")
    with np.load(DATA, allow_pickle=False) as data:
        key = f"{name}/fingerprint"
        if key not in data:
            raise RuntimeError(f"the reference data has no experiment {name!r}; regenerate it with "
                               "`python -m photonlab.grading.reference_data`")
        if str(data[key]) != fingerprint(scene):
            raise RuntimeError(f"the reference data for {name!r} was made for another version of the scene "
                               f"{scene.name!r}; regenerate it with `python -m photonlab.grading.reference_data`")
        return {k.split("/", 1)[1]: data[k] for k in data.files if k.startswith(name + "/")}


def box_references():
    """The Box and its stored reference statistics: (scene, global map's, caustics map's)."""
    scene = box()
    return scene, load_reference("box_global", scene), load_reference("box_caustic", scene)


#: The experiments whose reference statistics are stored: scene, pass, photons emitted.
EXPERIMENTS = {
    "box_square_first_hit": ("box", "first_hit", 4_000_000),
    "box_point_first_hit": ("box_point_light", "first_hit", 4_000_000),
    "box_global": ("box", "global", 2_000_000),
    "box_caustic": ("box", "caustic", 2_000_000),
    "box_three_lights_global": ("box_three_lights", "global", 1_500_000),
}

_SCENES = {"box": box, "box_point_light": box_point_light, "box_three_lights": box_three_lights}


def experiment_scene(name):
    return _SCENES[EXPERIMENTS[name][0]]()


def run_experiment(name, pipeline, n, rng, chunk=250_000):
    """Run experiment ``name`` with ``n`` emitted photons; return its summed statistics.

    The same function makes the stored reference (many photons, the reference pipeline)
    and a student's sample (fewer photons, the student's stage plugged in), so the two are
    summarised identically.

    Parameters
    ----------
    name : str
        A key of :data:`EXPERIMENTS`.
    pipeline : photonlab.pipeline.Pipeline
    n : int
    rng : numpy.random.Generator
    chunk : int
        Photons per batch (bounded memory); batches' statistics add up.

    Returns
    -------
    dict of ndarray
    """
    from ..tracer import emit_photons

    scene = experiment_scene(name)
    _, kind, _ = EXPERIMENTS[name]
    total = None
    done = 0
    while done < n:
        m = min(chunk, n - done)
        if kind == "first_hit":
            o, d, _ = emit_photons(scene, pipeline, m, rng, False)
            stats = {"first": first_hits(scene, o, d), "n": np.array(m)}
        else:
            pos, power, photon = trace_indexed(scene, pipeline, m, rng, caustic=kind == "caustic")
            stats = path_statistics(scene, pos, power, photon, m)
        total = stats if total is None else {k: total[k] + stats[k] for k in total}
        done += m
    return total
