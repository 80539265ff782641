"""The photon tracing pass (slides "Photon tracing": emission, scattering, storing).

Photons travel in batches: every array below holds one row per photon in flight, and each
loop iteration moves the whole batch one bounce further. Per bounce:

1. cast the batch against the scene (:mod:`photonlab.geometry`);
2. store the photons that hit a diffuse surface (stage ``storage``);
3. one uniform number per photon picks absorb / reflect / transmit (stage ``roulette``),
   with the Fresnel reflectance (stage ``fresnel``) at glass;
4. reflected photons sample the BRDF (stage ``brdf``) or the mirror direction (``reflect``),
   transmitted ones refract (``refract``);
5. the survivors' power is scaled and the batch shrinks to them.

Two passes fill the two maps. The *global* pass emits photons all over and stores every
diffuse hit. The *caustic* pass aims photons at the specular objects and keeps the ones whose
path is ``L S+ D``. Each pass emits batches until its map holds the photons asked for; then
every photon's power is rescaled to ``Φ / N_emitted`` for that pass's emitted count.
"""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass, field

import numpy as np

from .errors import OptionError
from .forked import ForkedCall, can_fork
from .geometry import put_rows, scene_geometry, take_rows
from .pipeline import Pipeline
from .stages.media import AIR, glass_crossing
from .stages.roulette import REFLECT, TRANSMIT
from .stages.color import LUMINANCE



@dataclass
class StoredPhotons:
    """One photon map's photons, as a structure of arrays.

    Attributes
    ----------
    position : ndarray of shape (n, 3)
    direction : ndarray of shape (n, 3)
        Direction of travel of the photon as it arrived (the incoming direction is its
        negative).
    power : ndarray of shape (n, 3)
        RGB flux: ``Φ_light / N_emitted`` times the scattering factors along its path.
    emitted : int
        Photons emitted to fill this map.
    normal : ndarray of shape (n, 3)
        The surface normal on the side the photon arrived from (the renderer's
        precomputed-radiance points need it).
    bounces : ndarray of shape (n,) int
        Reflections and refractions between the light and the surface it was stored on;
        0 for a direct hit.
    surface : ndarray of shape (n,) int
        The object (``Scene.objects`` index) the photon was stored on, ``-1`` if unknown:
        estimates for one object never take another object's photons.
    """

    position: np.ndarray
    direction: np.ndarray
    power: np.ndarray
    emitted: int
    normal: np.ndarray = None
    bounces: np.ndarray = None
    surface: np.ndarray = None

    def __post_init__(self):
        if self.normal is None:
            self.normal = -self.direction
        if self.bounces is None:
            self.bounces = np.zeros(len(self.position), dtype=np.int32)
        if self.surface is None:
            self.surface = np.full(len(self.position), -1, dtype=np.int64)

    def __len__(self):
        return len(self.position)

    def __repr__(self):
        # A summary: the arrays themselves run to hundreds of thousands of rows.
        total = self.power.sum(axis=0) if len(self) else np.zeros(3)
        return (f"StoredPhotons({len(self)} photons from {self.emitted} emitted, total power "
                f"[{total[0]:.4g}, {total[1]:.4g}, {total[2]:.4g}])")

    @classmethod
    def empty(cls):
        return cls(np.zeros((0, 3)), np.zeros((0, 3)), np.zeros((0, 3)), 0, np.zeros((0, 3)), np.zeros(0, np.int32),
                   np.zeros(0, np.int64))


@dataclass
class PhotonMaps:
    """The result of the tracing pass: both maps and some bookkeeping."""

    global_map: StoredPhotons
    caustic_map: StoredPhotons
    scene_name: str = ""
    bounces: int = 0
    paths: dict = field(default_factory=dict)
    #: Rays cast: one per bounce plus one per photon that flew out of the scene.
    rays: int = 0

    def __repr__(self):
        recorded = sorted(k for k, p in self.paths.items() if len(p.get("start", ())))
        paths = f", recorded paths in {', '.join(recorded)}" if recorded else ""
        return (f"PhotonMaps(scene={self.scene_name!r}, global_map={self.global_map!r}, "
                f"caustic_map={self.caustic_map!r}, bounces={self.bounces}{paths})")


def emit_photons(scene, pipeline, n, rng, aimed):
    """Emit ``n`` photons from the scene's lights, each chosen in proportion to its flux.

    Returns origin, direction, power (n, 3); with ``aimed`` the directions point at the
    specular objects' bounding spheres and the power carries the ``p / q`` correction.
    Every light emits through the one interface of
    :class:`~photonlab.scenes.model.Light`.
    """
    lights = list(scene.lights)
    if not lights:
        z = np.zeros((0, 3))
        return z, z, z
    fluxes = np.array([light.scene_flux(scene) for light in lights])
    weight = fluxes @ LUMINANCE
    if weight.sum() <= 0:
        weight = np.ones(len(fluxes))
    p_light = weight / weight.sum()
    counts = rng.multinomial(n, p_light) if len(fluxes) > 1 else np.array([n])
    geom = scene_geometry(scene)
    targets = scene.specular_bounding_spheres
    parts = []
    for light, p_l, n_l in zip(lights, p_light, counts):
        if n_l == 0:
            continue
        if aimed:
            o, d, pw = light.emit_aimed(int(n_l), rng, targets, scene, geom)
        else:
            o, d, pw = light.emit(int(n_l), rng, pipeline, scene, geom)
        # Multinomial light choice: each photon stands for Φ_l / (N p_l), not Φ_l / n_l.
        factor = n_l / (n * p_l)
        parts.append((o, d, pw if factor == 1 else pw * factor))
    if len(parts) == 1:
        return parts[0]
    return tuple(np.concatenate([p[i] for p in parts]) for i in range(3))


class _Batch:
    """The photons of one batch in flight, one row per photon in every array.

    ``origin``, ``direction``, ``power``, ``index`` (the photon's number in its batch),
    ``spec_b`` and ``diff_b`` (specular and diffuse bounces so far) and ``medium`` (the glass
    it travels in) follow a photon for its whole path; each bounce adds what was found at
    the surface hit (``point``, ``normal``, ``material``, ...). An attribute set to None is
    not carried.

    The (n, 3) arrays are column-major (``order="F"``, see
    :func:`~photonlab.geometry.take_rows`): every operation on them runs over three long
    columns, which NumPy does several times faster than over n rows of three.
    """

    def __init__(self, **arrays):
        self.__dict__.update(arrays)

    def __len__(self):
        return len(self.index)

    def take(self, keep):
        """The batch compacted to the photons ``keep`` (int (m,), ascending): one gather per
        array carried, so the tracer drops what it no longer needs before it compacts."""
        return _Batch(**{k: (None if v is None else take_rows(v, keep)) for k, v in vars(self).items()})


def _cast(geom, batch, paths):
    """Cast the rays: each photon's next surface; the photons that leave the scene are dropped."""
    t, primitive = geom.closest_hit(batch.origin, batch.direction)
    hit = primitive >= 0
    if paths is not None:
        paths.record(batch.index, batch.origin, batch.direction, t, hit)
    if not hit.all():
        keep = np.flatnonzero(hit)
        batch, t, primitive = batch.take(keep), np.take(t, keep), np.take(primitive, keep)
    batch.point = batch.origin + batch.direction * t[:, None]
    batch.origin = None
    batch.normal = geom.normal_at(primitive, batch.point)
    batch.primitive = primitive
    batch.material = np.take(geom.material, primitive)
    return batch


def _store(pipeline, geom, materials, batch, caustic, stored_photons):
    """Store at diffuse surfaces (stage ``storage``): the global pass keeps every diffuse
    hit, the caustic pass those at the end of an L S+ D path. Appends the stored photons'
    (position, direction, power, index, normal, bounces, surface) to ``stored_photons``."""
    batch.a_d = take_rows(materials.diffuse, batch.material)
    batch.cos = np.einsum("ij,ij->i", batch.direction, batch.normal)
    # The normal on the side the photon comes from: n where d·n <= 0, -n where d·n > 0
    # (a product with ±1, exact, and without np.where's slow unpredictable branches).
    batch.facing = batch.normal * (1.0 - 2.0 * (batch.cos > 0))[:, None]
    to_global, to_caustic = pipeline.storage(batch.a_d, batch.spec_b, batch.diff_b)
    stored = to_caustic if caustic else to_global
    if stored.all():
        # Every hit stored (an all-diffuse scene): no gathers needed. The arrays are
        # replaced later, never written in place, so keeping them is safe.
        rows = (batch.point, batch.direction, batch.power, batch.index, batch.facing, batch.spec_b + batch.diff_b,
                np.take(geom.object, batch.primitive))
    elif stored.any():
        keep = np.flatnonzero(stored)
        rows = tuple(take_rows(a, keep) for a in (batch.point, batch.direction, batch.power, batch.index,
                                                  batch.facing))
        rows += (np.take(batch.spec_b, keep) + np.take(batch.diff_b, keep),
                 np.take(geom.object, np.take(batch.primitive, keep)))
    else:
        return
    stored_photons.append(rows)


def _roulette(pipeline, materials, batch, rng, caustic, any_specular, any_dielectric):
    """Russian roulette (stage ``roulette``): one uniform number per photon picks absorb,
    reflect or transmit, with the Fresnel reflectance (stage ``fresnel``) at glass. Returns
    the batch compacted to the photons that go on, their power scaled for the event, with
    ``event`` (at glass) and which photons are at glass."""
    a_d, material = batch.a_d, batch.material
    a_s = _specular_albedo(materials, material, a_d, any_specular)
    # R = A_d + A_s: A_d itself where nothing is specular (glass rows are written below).
    reflectance = a_d + a_s if any_specular or any_dielectric else a_d
    transmittance = np.zeros_like(reflectance)
    glass = np.take(materials.ior, material) > 0 if any_dielectric else None
    if glass is not None and glass.any():
        g = np.flatnonzero(glass)
        eta_g, _ = glass_crossing(np.take(batch.medium, g), np.take(material, g), materials.ior)
        f = pipeline.fresnel(np.abs(np.take(batch.cos, g)), eta_g)
        reflectance[g] = f[:, None]
        transmittance[g] = 1.0 - f[:, None]

    event, scale = pipeline.roulette(reflectance, transmittance, rng.random(len(batch)))
    batch.power = batch.power * scale
    # What the next steps need is carried through the compaction below, no more: the event
    # only at glass, the specular albedo looked up again for the survivors.
    batch.glass = glass if glass is not None and glass.any() else None
    batch.event = event if batch.glass is not None else None
    batch.primitive = batch.normal = batch.cos = None
    live = event != 0
    if caustic:
        # Only L S+ paths can still become caustic photons: at a purely diffuse surface
        # (the only place a photon can be stored before any diffuse bounce) they end.
        live &= a_s.max(axis=1) > 0 if glass is None else (a_s.max(axis=1) > 0) | glass
    return batch if live.all() else batch.take(np.flatnonzero(live))


def _specular_albedo(materials, material, a_d, any_specular):
    """A_s of each photon's material (zeros, without a lookup, in a scene with no specular
    surface)."""
    return take_rows(materials.specular, material) if any_specular else np.zeros_like(a_d)


def _scatter(pipeline, materials, batch, rng, any_specular):
    """BRDF sampling (stage ``brdf``) for reflected photons, the mirror direction
    (``reflect``) or refraction (``refract``) at glass. Returns the new directions, the
    BRDF's power scale (1 at glass) and which bounces were specular; a refracted photon's
    ``medium`` changes."""
    direction, facing, material, glass = batch.direction, batch.facing, batch.material, batch.glass
    if glass is None:
        a_s = _specular_albedo(materials, material, batch.a_d, any_specular)
        return pipeline.brdf(direction, facing, batch.a_d, a_s, take_rows(materials.weights, material),
                             np.take(materials.exponent, material), rng)
    new_dir = np.empty_like(direction)
    scale = np.ones_like(direction)
    specular = np.ones(len(batch), dtype=bool)
    r = np.flatnonzero(~glass)
    if len(r):
        m_r = np.take(material, r)
        a_d = take_rows(batch.a_d, r)
        d_r, s_r, spec_r = pipeline.brdf(take_rows(direction, r), take_rows(facing, r), a_d,
                                         _specular_albedo(materials, m_r, a_d, any_specular),
                                         take_rows(materials.weights, m_r), np.take(materials.exponent, m_r), rng)
        put_rows(new_dir, r, d_r)
        put_rows(scale, r, s_r)
        specular[r] = spec_r
    m = np.flatnonzero(glass & (batch.event == REFLECT))
    if len(m):
        put_rows(new_dir, m, pipeline.reflect(take_rows(direction, m), take_rows(facing, m)))
    t = np.flatnonzero(glass & (batch.event == TRANSMIT))
    if len(t):
        medium_t = np.take(batch.medium, t)
        eta, after = glass_crossing(medium_t, np.take(material, t), materials.ior)
        d_t, total = pipeline.refract(take_rows(direction, t), take_rows(facing, t), eta)
        put_rows(new_dir, t, d_t)
        # A photon sent on by total internal reflection stays where it was.
        batch.medium[t] = np.where(total, medium_t, after)
    return new_dir, scale, specular


def _survivors(geom, batch, new_dir, scale, specular, caustic):
    """The survivors' power is scaled by the BRDF's ``scale``, the batch shrinks to them, and
    they leave their surface along ``new_dir``: the batch of the next bounce."""
    next_batch = _Batch(origin=batch.point, direction=new_dir, power=batch.power * scale, index=batch.index,
                        spec_b=batch.spec_b + specular, diff_b=batch.diff_b + ~specular, medium=batch.medium,
                        facing=batch.facing)
    power = next_batch.power
    alive = (power[:, 0] > 0) | (power[:, 1] > 0) | (power[:, 2] > 0)
    if caustic:
        alive &= next_batch.diff_b == 0
    if not alive.all():
        next_batch = next_batch.take(np.flatnonzero(alive))
    # offset_origin takes either side's normal: the side it moves to is that of new_dir.
    next_batch.origin = geom.offset_origin(next_batch.origin, next_batch.facing, next_batch.direction)
    next_batch.facing = None
    return next_batch


def _column_major(a):
    """``a`` (n, 3) laid out column by column, as the tracer keeps its arrays."""
    return np.asfortranarray(a, dtype=float)


def _trace(scene, pipeline, origin, direction, power, rng, caustic, max_bounces, paths=None, max_rays=None,
           stats=None):
    """:func:`trace_batch`, with the stored photons left as a list of one tuple per bounce
    (the callers concatenate them once)."""
    geom = scene_geometry(scene)
    mats = scene.materials
    n = len(origin)
    # The glass each photon travels in (every light is in air): entering or leaving glass is
    # decided by this, not by the winding of the triangle hit.
    batch = _Batch(origin=_column_major(origin), direction=_column_major(direction), power=_column_major(power),
                   index=np.arange(n), spec_b=np.zeros(n, dtype=np.int32), diff_b=np.zeros(n, dtype=np.int32),
                   medium=np.full(n, AIR, dtype=np.int64))
    stored_photons = []
    bounces = rays = 0
    any_dielectric = bool(mats.is_dielectric.any())
    any_specular = bool((mats.specular.max(axis=1) > 0).any())

    for _ in range(max_bounces):
        if len(batch) == 0 or (max_rays is not None and rays >= max_rays):
            break
        # "Photon tracing": photons are traced through the scene like rays.
        rays += len(batch)
        batch = _cast(geom, batch, paths)
        if len(batch) == 0:
            break
        bounces += len(batch)
        # "Surface interactions": the photon is stored (at diffuse surfaces) and ...
        _store(pipeline, geom, mats, batch, caustic, stored_photons)
        # ... absorbed (A), reflected (R) or transmitted (T), A + R + T = 1: "Russian roulette".
        batch = _roulette(pipeline, mats, batch, rng, caustic, any_specular, any_dielectric)
        if len(batch) == 0:
            break  # none left in flight
        # "Photon scattering", "Sampling a BRDF": the direction the photon goes on in.
        new_dir, scale, specular = _scatter(pipeline, mats, batch, rng, any_specular)
        # The survivors carry their scaled power into the next bounce.
        batch = _survivors(geom, batch, new_dir, scale, specular, caustic)

    if stats is not None:
        stats["cut"] = stats.get("cut", 0) + len(batch)
    return stored_photons, bounces, rays


#: The fields of a stored photon, in the order of trace_batch's tuples: (columns, dtype).
_STORED_FIELDS = ((3, float), (3, float), (3, float), (0, np.int64), (3, float), (0, np.int32), (0, np.int64))


def _concatenate(pieces, field):
    """One field of the stored photons, its ``pieces`` (one per bounce) in one C-ordered array."""
    columns, dtype = _STORED_FIELDS[field]
    out = np.empty((sum(len(x) for x in pieces),) + ((columns,) if columns else ()), dtype=dtype)
    start = 0
    for x in pieces:
        end = start + len(x)
        if columns:
            # Column by column: NumPy copies a column-major (n, 3) array into a C-ordered
            # one four times slower as a whole.
            for c in range(columns):
                out[start:end, c] = x[:, c]
        else:
            out[start:end] = x
        start = end
    return out


def trace_batch(scene, pipeline, origin, direction, power, rng, caustic, max_bounces, paths=None, max_rays=None,
                stats=None):
    """Trace one batch of photons to the end of their paths (the lecture's steps, one
    function each: cast the rays, store at diffuse surfaces, Russian roulette, scatter,
    compact to the survivors).

    Returns the stored photons' (position, direction, power, photon index, normal,
    bounces, surface), the number of bounces traced and the number of rays cast (bounces plus the
    photons that left the scene). The walk stops after ``max_bounces`` bounces, or once it
    has cast ``max_rays`` rays; ``stats["cut"]`` then counts the photons still in flight.
    """
    parts, bounces, rays = _trace(scene, pipeline, origin, direction, power, rng, caustic, max_bounces, paths,
                                  max_rays, stats)
    return tuple(_concatenate([p[f] for p in parts], f) for f in range(7)), bounces, rays


class _PathRecorder:
    """Keeps the segments of the first few photons' paths, for the 3D view."""

    def __init__(self, count, scale):
        self.count, self.scale = count, scale
        self.start, self.end, self.photon = [], [], []

    def record(self, index, origin, direction, t, hit):
        sel = index < self.count
        if not sel.any():
            return
        t = np.where(hit[sel], t[sel], self.scale)
        self.start.append(origin[sel])
        self.end.append(origin[sel] + direction[sel] * t[:, None])
        self.photon.append(index[sel])

    def arrays(self):
        if not self.start:
            return {"start": np.zeros((0, 3)), "end": np.zeros((0, 3)), "photon": np.zeros(0, int)}
        return {"start": np.concatenate(self.start), "end": np.concatenate(self.end),
                "photon": np.concatenate(self.photon)}


class _ProgressBar:
    """A pass's progress bar (stored photons, rays cast), shown once the pass has run for
    ``DELAY`` seconds: a map that takes less gets none, and does not pay for importing tqdm
    (a fifth of a second, as long as tracing the Box's 200 000 photons takes)."""

    DELAY = 1.0

    def __init__(self, total, desc):
        self.total, self.desc = total, desc
        self.start = time.perf_counter()
        self.done = 0
        self.bar = None

    def update(self, stored, rays):
        step = min(stored, self.total - self.done)
        self.done += step
        if self.bar is None:
            if time.perf_counter() - self.start < self.DELAY:
                return
            from tqdm.auto import tqdm

            self.bar = tqdm(total=self.total, initial=self.done, unit="photon", desc=self.desc, leave=False)
        else:
            self.bar.update(step)
        self.bar.set_postfix(rays=rays, refresh=False)

    def close(self):
        if self.bar is not None:
            self.bar.close()


def _fill_map(scene, pipeline, target, rng, caustic, max_bounces, progress, record_paths, first_batch=None):
    """Emit batches until the map holds ``target`` photons; return (StoredPhotons, bounces,
    rays, paths).

    The first batch emits ``first_batch`` photons (by default ``target``, at least 1 000 and
    at most 50 000); the next ones as many as the rate of stored to emitted photons so far
    says will fill the map, and 5 % more. Whatever the last batch stores beyond ``target``
    is traced for nothing, so a small map, whose first batch is its last, wastes what its
    photons store beyond one each: 40 % of the Box's global pass, whose photons are stored
    1.67 times each. A chunk of a larger map (:mod:`photonlab.trace_chunks`) starts with a
    quarter instead, to learn the rate first.
    """
    # One entry per batch: its stored photons (one tuple per bounce, as _trace returns
    # them), which emitted photon each came from, and the batch's size.
    chunks, emitted, stored, bounces, rays = [], 0, 0, 0, 0
    # Caps on emitted photons and on rays cast: a light that reaches nothing, caustic
    # photons that never land, or a closed mirror box that never absorbs must end in a
    # warning within a bounded time, never a hang. Ordinary scenes cast a few rays per
    # stored photon, their caustic passes some tens.
    max_emitted = 200 * target + 1_000_000
    max_rays = 2000 * target + 5_000_000
    stats = {"cut": 0}
    batch = int(min(max(target, 1000), 50_000)) if first_batch is None else int(first_batch)
    recorder = _PathRecorder(record_paths, scene.scale) if record_paths else None
    bar = _ProgressBar(target, f"{'caustic' if caustic else 'global'} map") if progress else None
    while stored < target and emitted < max_emitted and rays < max_rays:
        o, d, pw = emit_photons(scene, pipeline, batch, rng, caustic)
        live = (pw[:, 0] > 0) | (pw[:, 1] > 0) | (pw[:, 2] > 0)
        idx = None
        if not live.all():
            idx = np.flatnonzero(live)
            o, d, pw = o[idx], d[idx], pw[idx]
        parts, nb, nr = _trace(scene, pipeline, o, d, pw, rng, caustic, max_bounces,
                               recorder if (recorder and emitted == 0) else None, max_rays - rays, stats)
        bounces += nb
        rays += nr
        # The photon index of field 3 counts the batch's live photons; the map counts every
        # photon emitted, in all batches.
        photon = [(p[3] if idx is None else np.take(idx, p[3])) + emitted for p in parts]
        n_stored = sum(len(p) for p in photon)
        chunks.append((parts, photon, batch))
        emitted += batch
        stored += n_stored
        if bar is not None:
            bar.update(n_stored, rays)
        if stored == 0 and emitted >= 100_000:
            break
        rate = max(stored / emitted, 1e-6)
        batch = int(np.clip((target - stored) / rate * 1.05 + 64, 1000, 200_000))
    if bar is not None:
        bar.close()
    if stats["cut"]:
        lossless = [n for n, a in zip(scene.materials.names, scene.materials.diffuse + scene.materials.specular)
                    if a.max() >= 1.0]
        why = (f"; materials {', '.join(lossless)} reflect all light in a channel and never absorb it"
               if lossless else "")
        warnings.warn(f"scene {scene.name!r}: {stats['cut']} photons were still bouncing when the tracer stopped "
                      f"them (after {max_bounces} bounces or {max_rays} rays); their power is lost{why}",
                      RuntimeWarning, stacklevel=3)
    paths = recorder.arrays() if recorder else {}
    if stored == 0:
        if target > 0:
            warnings.warn(
                f"scene {scene.name!r}: no photon reached a {'caustic path' if caustic else 'diffuse surface'} "
                f"after {emitted} emitted photons; the {'caustic' if caustic else 'global'} map is empty",
                RuntimeWarning, stacklevel=3)
        return StoredPhotons.empty(), bounces, rays, paths
    if stored < target:
        warnings.warn(f"scene {scene.name!r}: stopped after {emitted} emitted photons with only {stored} "
                      f"of the {target} photons asked for", RuntimeWarning, stacklevel=3)

    # Every batch but the last is whole. Cut the last one after the photon that filled the
    # map: N_emitted counts the photons emitted up to and including it.
    n_emitted = emitted
    if stored > target:
        *whole, (parts, photon, size) = chunks
        need = target - sum(len(q) for c in whole for q in c[1])
        filler = np.partition(np.concatenate(photon), need - 1)[need - 1]
        # Each bounce's part holds its photons in the order they were emitted (compaction
        # keeps the order) and at most one row of each, so the photons emitted before the
        # filler are the start of every part; the filler's own rows are kept in bounce order
        # until the map is full. The parts are cut by slicing, with no copy.
        below = [int(np.searchsorted(q, filler)) for q in photon]
        ties = need - sum(below)
        lengths = []
        for q, b in zip(photon, below):
            tie = int(ties > 0 and b < len(q) and q[b] == filler)
            ties -= tie
            lengths.append(b + tie)
        parts = [tuple(a[:k] for a in p) for p, k in zip(parts, lengths)]
        photon = [q[:k] for q, k in zip(photon, lengths)]
        chunks = whole + [(parts, photon, size)]
        n_emitted = int(filler) + 1
    fields = [_concatenate([p[f] for c in chunks for p in c[0]], f) for f in (0, 1, 2, 4, 5, 6)]
    position, direction, power, normal, n_bounces, surface = fields
    # Each batch's photons carried Φ / N_batch; the estimator wants Φ / N_emitted.
    start = 0
    for _, photon, size in chunks:
        end = start + sum(len(q) for q in photon)
        power[start:end] *= size / n_emitted
        start = end
    return StoredPhotons(position, direction, power, n_emitted, normal, n_bounces, surface), bounces, rays, paths


def _check_workers(value):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise OptionError(f"workers must be a positive whole number, got {value!r}")
    return int(value)


def _check_count(value, name):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        if isinstance(value, float) and value.is_integer():
            value = int(value)
        else:
            raise OptionError(f"{name} must be a whole number of photons, got {value!r}")
    if value < 0:
        raise OptionError(f"{name} must be zero or positive, got {value}")
    return int(value)


def checked_request(scene, n_global, n_caustic):
    """The scene loaded (a name, a file or a Scene) and both photon counts checked."""
    from .scenes import load_scene

    return (load_scene(scene), _check_count(n_global, "the number of global photons"),
            _check_count(n_caustic, "the number of caustic photons"))


def trace_photons(scene, n_global, n_caustic=0, *, rng=None, pipeline=None, max_bounces=1000,
                  progress=False, record_paths=0, workers=1):
    """Trace photons from the scene's lights into a global and a caustics photon map.

    Parameters
    ----------
    scene : Scene or str
        A scene, a built-in scene name or a path to a scene file.
    n_global : int
        Photons the global map should hold.
    n_caustic : int, optional
        Photons the caustics map should hold. Zero, or a scene with no specular surface,
        gives an empty caustics map at once.
    rng : int, numpy.random.Generator or None
        Seed or generator, through :func:`numpy.random.default_rng`.
    pipeline : Pipeline, optional
        The stages to use; the reference implementation by default.
    max_bounces : int
        Bounces after which a path is cut. Russian roulette ends paths long before the
        default.
    progress : bool
        Show a progress bar for large maps.
    record_paths : int
        Keep the path segments of this many photons of each pass (for the 3D view).
    workers : int
        With 2 or more (and ``fork``), the caustic map is filled in a forked process while
        this one fills the global map. The maps are the same, bit for bit: each pass has its
        own random stream.

    Returns
    -------
    PhotonMaps
    """
    scene, n_global, n_caustic = checked_request(scene, n_global, n_caustic)
    workers = _check_workers(workers)
    rng = np.random.default_rng(rng)
    pipeline = pipeline or Pipeline()
    # Independent streams for the two passes: changing one map's size leaves the other's
    # photons as they were.
    rng_global, rng_caustic = rng.spawn(2)
    paths = {}
    caustic = bool(n_caustic and len(scene.specular_bounding_spheres[1]))
    forked = None
    if caustic and n_global and workers > 1 and can_fork():
        # Two passes, two streams, two cores. The scene's ray caster is built first, once,
        # for both. The child's progress bar would fight the parent's for the terminal line:
        # only the global pass shows one.
        scene_geometry(scene)
        forked = ForkedCall(lambda: _fill_map(scene, pipeline, n_caustic, rng_caustic, True, max_bounces, False,
                                              record_paths))
    try:
        if n_global:
            global_map, bounces, rays, p = _fill_map(scene, pipeline, n_global, rng_global, False,
                                                     max_bounces, progress, record_paths)
            paths["global"] = p
        else:
            global_map, bounces, rays = StoredPhotons.empty(), 0, 0
    except BaseException:
        if forked is not None:
            forked.cancel()
        raise
    if caustic:
        caustic_map, b, r, p = (forked.result() if forked is not None else
                                _fill_map(scene, pipeline, n_caustic, rng_caustic, True, max_bounces, progress,
                                          record_paths))
        bounces += b
        rays += r
        paths["caustic"] = p
    else:
        caustic_map = StoredPhotons.empty()
    return PhotonMaps(global_map, caustic_map, scene.name, bounces, paths, rays)
