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

import warnings
from dataclasses import dataclass, field

import numpy as np

from .errors import OptionError
from .pipeline import Pipeline
from .scenes.model import PointLight, SkyLight, SpotLight, SquareLight, SunLight
from .stages.aiming import aim_at_spheres, aim_parallel
from .render.surfaces import (AIR, glass_crossing, isotropic_density, open_density, open_side, spot_density,
                              touching_planes)
from .stages.roulette import REFLECT, TRANSMIT

LUMINANCE = np.array([0.2126, 0.7152, 0.0722])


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


def _light_flux(scene, light):
    if isinstance(light, SunLight):
        return light.irradiance * np.pi * scene.bounding_sphere[1] ** 2
    if isinstance(light, SkyLight):
        return light.radiance * np.pi * scene.bounding_sphere[1] ** 2 * 2 * np.pi
    return np.asarray(light.flux, dtype=float)


def _emit(scene, pipeline, n, rng, aimed):
    """Emit ``n`` photons from the scene's lights, each chosen in proportion to its flux.

    Returns origin, direction, power (n, 3); with ``aimed`` the directions point at the
    specular objects' bounding spheres and the power carries the ``p / q`` correction.
    """
    lights = list(scene.lights)
    if not lights:
        z = np.zeros((0, 3))
        return z, z, z
    fluxes = np.array([_light_flux(scene, light) for light in lights])
    weight = fluxes @ LUMINANCE
    if weight.sum() <= 0:
        weight = np.ones(len(fluxes))
    p_light = weight / weight.sum()
    counts = rng.multinomial(n, p_light) if len(fluxes) > 1 else np.array([n])
    centers, radii = scene.specular_bounding_spheres
    parts = []
    for light, flux, p_l, n_l in zip(lights, fluxes, p_light, counts):
        if n_l == 0:
            continue
        if not aimed:
            if isinstance(light, PointLight):
                o, d, pw = pipeline.point_emission(light.position, flux, int(n_l), rng)
                o, d, w = open_side(scene, light.position, d)
                pw = pw * w[:, None]
            elif isinstance(light, SquareLight):
                o, d, pw = pipeline.square_emission(light.corner, light.edge_u, light.edge_v, flux, int(n_l), rng)
            elif isinstance(light, SpotLight):
                o, d, pw = pipeline.spot_emission(light.position, light.axis, light.cutoff_deg, flux, int(n_l), rng)
                o, d, w = open_side(scene, light.position, d, *spot_density(light))
                pw = pw * w[:, None]
            elif isinstance(light, SkyLight):
                c, r = scene.bounding_sphere
                o, d, pw = pipeline.sky_emission(light.radiance, light.up, c, r, int(n_l), rng)
            else:
                c, r = scene.bounding_sphere
                o, d, pw = pipeline.sun_emission(light.direction, light.irradiance, c, r, int(n_l), rng)
        else:
            o, d, pw = _emit_aimed(scene, light, flux, int(n_l), rng, centers, radii)
        if isinstance(light, SquareLight):
            # The quad may also be a surface (its material): start off it, on the side the
            # photon leaves into, or the first cast may find the light itself at t ≈ 0.
            o = scene.geometry.offset_origin(o, np.broadcast_to(light.normal, o.shape), d)
        # Multinomial light choice: each photon stands for Φ_l / (N p_l), not Φ_l / n_l.
        parts.append((o, d, pw * (n_l / (n * p_l))))
    return tuple(np.concatenate([p[i] for p in parts]) for i in range(3))


def _emit_aimed(scene, light, flux, n, rng, centers, radii):
    if isinstance(light, SkyLight):
        # The sky through mirrors and glass (L S+ D from the sky, as the Mies house's
        # glass and pool need): directions as the unaimed sky's, uniform over the downward
        # hemisphere, and for each one a start on the specular objects' projected disks.
        from .stages.sampling import to_world, uniform_cone

        uv = rng.random((n, 2))
        direction = to_world(uniform_cone(uv[:, 0], uv[:, 1], 0.0), np.broadcast_to(-light.up, (n, 3)))
        c, r = scene.bounding_sphere
        origin, w = _aim_parallel_each(direction, c, r, centers, radii, rng)
        return origin, direction, np.outer(w, flux / n)
    if isinstance(light, SunLight):
        c, r = scene.bounding_sphere
        origin, w = aim_parallel(light.direction, c, r, centers, radii, n, rng)
        direction = np.broadcast_to(light.direction, (n, 3)).copy()
        power = np.outer(w, flux / n)
        return origin, direction, power
    if isinstance(light, SquareLight):
        st = rng.random((n, 2))
        origin = light.corner + st[:, :1] * light.edge_u + st[:, 1:] * light.edge_v
    else:
        origin = np.broadcast_to(light.position, (n, 3)).copy()
    direction, q = aim_at_spheres(origin, centers, radii, rng)
    if isinstance(light, PointLight):
        p = np.full(n, 1.0 / (4 * np.pi))
    elif isinstance(light, SpotLight):
        cos_cut = np.cos(np.radians(light.cutoff_deg))
        p = np.where(direction @ light.axis >= cos_cut, 1.0 / (2 * np.pi * (1 - cos_cut)), 0.0)
    else:
        p = np.maximum(direction @ light.normal, 0.0) / np.pi
    if isinstance(light, (PointLight, SpotLight)) and len(touching_planes(scene, light.position)):
        # A light on a wall sends its whole flux into the open side (see open_side).
        density = (isotropic_density, "isotropic") if isinstance(light, PointLight) else spot_density(light)
        p = open_density(scene, light.position, direction, *density)
        origin, _, _ = open_side(scene, light.position, direction, *density)
    return origin, direction, np.outer(p / q, flux / n)


def _aim_parallel_each(direction, center, radius, centers, radii, rng):
    """:func:`~photonlab.stages.aiming.aim_parallel` for a direction per photon.

    Photon i crosses the disk of ``radius`` across ``direction[i]`` (density ``1 / (π R²)``
    there); aimed, it starts on one of the disks the specular spheres project onto it,
    picked in proportion to their area, with density q = Σ over the disks holding it.

    Returns
    -------
    origin : ndarray of shape (n, 3)
    weight : ndarray of shape (n,)
        ``p / q``.
    """
    from .stages.sampling import orthonormal_basis

    n = len(direction)
    t, b = orthonormal_basis(direction)
    rel = centers - center
    proj = np.stack([t @ rel.T, b @ rel.T], axis=2)  # (n, K, 2)
    area = np.pi * radii**2
    choice_p = area / area.sum()
    pick = np.minimum((rng.random(n)[:, None] > np.cumsum(choice_p)).sum(axis=1), len(radii) - 1)
    uv = rng.random((n, 2))
    rr = radii[pick] * np.sqrt(uv[:, 0])
    phi = 2 * np.pi * uv[:, 1]
    rows = np.arange(n)
    xy = proj[rows, pick] + np.stack([rr * np.cos(phi), rr * np.sin(phi)], axis=1)
    inside = ((xy[:, None, :] - proj) ** 2).sum(axis=2) <= radii[None] ** 2 * (1 + 1e-12)
    q = (inside * (choice_p / area)[None]).sum(axis=1)
    origin = center + xy[:, :1] * t + xy[:, 1:] * b - 1.01 * radius * direction
    return origin, (1.0 / (np.pi * radius**2)) / q


def _trace_batch(scene, pipeline, origin, direction, power, rng, caustic, max_bounces, paths=None, max_rays=None,
                 stats=None):
    """Trace one batch of photons to the end of their paths.

    Returns the stored photons' (position, direction, power, photon index, normal,
    bounces, surface), the number of bounces traced and the number of rays cast (bounces plus the
    photons that left the scene). The walk stops after ``max_bounces`` bounces, or once it
    has cast ``max_rays`` rays; ``stats["cut"]`` then counts the photons still in flight.
    """
    geom = scene.geometry
    mats = scene.materials
    index = np.arange(len(origin))
    spec_b = np.zeros(len(origin), dtype=np.int32)
    diff_b = np.zeros(len(origin), dtype=np.int32)
    # The glass each photon travels in (every light is in air): entering or leaving glass is
    # decided by this, not by the winding of the triangle hit.
    medium = np.full(len(origin), AIR, dtype=np.int64)
    out_pos, out_dir, out_pow, out_idx, out_nrm, out_bnc, out_srf = [], [], [], [], [], [], []
    bounces = rays = 0
    any_dielectric = bool(mats.is_dielectric.any())
    any_specular = bool((mats.specular.max(axis=1) > 0).any())

    for _ in range(max_bounces):
        if len(origin) == 0 or (max_rays is not None and rays >= max_rays):
            break
        hit = geom.intersect(origin, direction)
        rays += len(origin)
        if paths is not None:
            paths.record(index, origin, direction, hit)
        keep = hit.hit
        if not keep.all():
            origin, direction, power = origin[keep], direction[keep], power[keep]
            index, spec_b, diff_b, medium = index[keep], spec_b[keep], diff_b[keep], medium[keep]
            point, normal, material = hit.point[keep], hit.normal[keep], hit.material[keep]
            primitive = hit.primitive[keep]
        else:
            point, normal, material, primitive = hit.point, hit.normal, hit.material, hit.primitive
        n = len(origin)
        if n == 0:
            break
        bounces += n

        a_d = mats.diffuse[material]
        cos = np.einsum("ij,ij->i", direction, normal)
        facing = np.where((cos > 0)[:, None], -normal, normal)
        to_global, to_caustic = pipeline.storage(a_d, spec_b, diff_b)
        stored = to_caustic if caustic else to_global
        if stored.all():
            # Every hit stored (an all-diffuse scene): no gathers needed. The arrays are
            # replaced below, never written in place, so keeping them is safe.
            out_pos.append(point)
            out_dir.append(direction)
            out_pow.append(power)
            out_idx.append(index)
            out_nrm.append(facing)
            out_bnc.append(spec_b + diff_b)
            out_srf.append(geom.object[primitive])
        elif stored.any():
            out_pos.append(point[stored])
            out_dir.append(direction[stored])
            out_pow.append(power[stored])
            out_idx.append(index[stored])
            out_nrm.append(facing[stored])
            out_bnc.append((spec_b + diff_b)[stored])
            out_srf.append(geom.object[primitive[stored]])

        a_s = mats.specular[material] if any_specular else np.zeros_like(a_d)
        reflectance = a_d + a_s
        transmittance = np.zeros_like(reflectance)
        glass = mats.ior[material] > 0 if any_dielectric else None
        if glass is not None and glass.any():
            eta_g, _ = glass_crossing(medium[glass], material[glass], mats.ior)
            f = pipeline.fresnel(np.abs(cos[glass]), eta_g)
            reflectance[glass] = f[:, None]
            transmittance[glass] = 1.0 - f[:, None]

        event, scale = pipeline.roulette(reflectance, transmittance, rng.random(n))
        # Only the survivors go on: compact every array to them once, here.
        live = event != 0
        if caustic:
            # Only L S+ paths can still become caustic photons: at a purely diffuse surface
            # (the only place a photon can be stored before any diffuse bounce) they end.
            live &= a_s.max(axis=1) > 0 if glass is None else (a_s.max(axis=1) > 0) | glass
        if not live.all():
            point, normal, direction, material = point[live], normal[live], direction[live], material[live]
            cos, facing = cos[live], facing[live]
            power, scale, event = power[live], scale[live], event[live]
            index, spec_b, diff_b, medium = index[live], spec_b[live], diff_b[live], medium[live]
            a_d, a_s = a_d[live], a_s[live]
            glass = glass[live] if glass is not None else None
        if len(point) == 0:
            origin = point  # none left in flight
            break

        if glass is None or not glass.any():
            new_dir, s_r, specular = pipeline.brdf(direction, facing, a_d, a_s, mats.weights[material],
                                                   mats.exponent[material], rng)
            scale = scale * s_r
        else:
            new_dir = np.empty_like(direction)
            specular = np.ones(len(point), dtype=bool)
            r = ~glass
            if r.any():
                d_r, s_r, spec_r = pipeline.brdf(direction[r], facing[r], a_d[r], a_s[r],
                                                 mats.weights[material[r]], mats.exponent[material[r]], rng)
                new_dir[r] = d_r
                scale[r] *= s_r
                specular[r] = spec_r
            m = glass & (event == REFLECT)
            if m.any():
                new_dir[m] = pipeline.reflect(direction[m], facing[m])
            t = glass & (event == TRANSMIT)
            if t.any():
                eta, after = glass_crossing(medium[t], material[t], mats.ior)
                new_dir[t], total = pipeline.refract(direction[t], facing[t], eta)
                # A photon sent on by total internal reflection stays where it was.
                medium[t] = np.where(total, medium[t], after)

        power = power * scale
        spec_b = spec_b + specular
        diff_b = diff_b + ~specular
        alive = (power[:, 0] > 0) | (power[:, 1] > 0) | (power[:, 2] > 0)
        if caustic:
            alive &= diff_b == 0
        if not alive.all():
            point, normal, new_dir, power = point[alive], normal[alive], new_dir[alive], power[alive]
            index, spec_b, diff_b, medium = index[alive], spec_b[alive], diff_b[alive], medium[alive]
        origin = geom.offset_origin(point, normal, new_dir)
        direction = new_dir

    if stats is not None:
        stats["cut"] = stats.get("cut", 0) + len(origin)
    if not out_pos:
        z = np.zeros((0, 3))
        return (z, z, z, np.zeros(0, dtype=np.int64), z, np.zeros(0, np.int32), np.zeros(0, np.int64)), bounces, rays
    return (tuple(np.concatenate(a) for a in (out_pos, out_dir, out_pow, out_idx, out_nrm, out_bnc, out_srf)),
            bounces, rays)


class _PathRecorder:
    """Keeps the segments of the first few photons' paths, for the 3D view."""

    def __init__(self, count, scale):
        self.count, self.scale = count, scale
        self.start, self.end, self.photon = [], [], []

    def record(self, index, origin, direction, hit):
        sel = index < self.count
        if not sel.any():
            return
        t = np.where(hit.hit[sel], hit.t[sel], self.scale)
        self.start.append(origin[sel])
        self.end.append(origin[sel] + direction[sel] * t[:, None])
        self.photon.append(index[sel])

    def arrays(self):
        if not self.start:
            return {"start": np.zeros((0, 3)), "end": np.zeros((0, 3)), "photon": np.zeros(0, int)}
        return {"start": np.concatenate(self.start), "end": np.concatenate(self.end),
                "photon": np.concatenate(self.photon)}


def _fill_map(scene, pipeline, target, rng, caustic, max_bounces, progress, record_paths):
    """Emit batches until the map holds ``target`` photons; return (StoredPhotons, bounces,
    rays, paths)."""
    chunks, emitted, stored, bounces, rays = [], 0, 0, 0, 0
    # Caps on emitted photons and on rays cast: a light that reaches nothing, caustic
    # photons that never land, or a closed mirror box that never absorbs must end in a
    # warning within a bounded time, never a hang. Ordinary scenes cast a few rays per
    # stored photon, their caustic passes some tens.
    max_emitted = 200 * target + 1_000_000
    max_rays = 2000 * target + 5_000_000
    stats = {"cut": 0}
    batch = int(min(max(target, 1000), 50_000))
    recorder = _PathRecorder(record_paths, scene.scale) if record_paths else None
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=target, unit="photon", desc=f"{'caustic' if caustic else 'global'} map",
                   leave=False)
    while stored < target and emitted < max_emitted and rays < max_rays:
        o, d, pw = _emit(scene, pipeline, batch, rng, caustic)
        live = (pw[:, 0] > 0) | (pw[:, 1] > 0) | (pw[:, 2] > 0)
        if live.all():
            idx = np.arange(len(o))
        else:
            idx = np.flatnonzero(live)
            o, d, pw = o[idx], d[idx], pw[idx]
        (pos, dirs, pow_, pidx, nrm, bnc, srf), nb, nr = _trace_batch(
            scene, pipeline, o, d, pw, rng, caustic, max_bounces,
            recorder if (recorder and emitted == 0) else None, max_rays - rays, stats)
        bounces += nb
        rays += nr
        chunks.append((pos, dirs, pow_, idx[pidx] + emitted, batch, nrm, bnc, srf))
        emitted += batch
        stored += len(pos)
        if bar is not None:
            bar.update(min(len(pos), target - bar.n))
            bar.set_postfix(rays=rays, refresh=False)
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
        *whole, last = chunks
        need = target - sum(len(c[0]) for c in whole)
        photon = last[3]
        filler = np.partition(photon, need - 1)[need - 1]
        keep = photon < filler
        ties = np.flatnonzero(photon == filler)[: need - int(keep.sum())]
        keep[ties] = True
        last = tuple(a[keep] if isinstance(a, np.ndarray) else a for a in last)
        chunks = whole + [last]
        n_emitted = int(filler) + 1
    # Each batch's photons carried Φ / N_batch; the estimator wants Φ / N_emitted.
    power = np.concatenate([c[2] * (c[4] / n_emitted) for c in chunks])
    return (StoredPhotons(*(np.concatenate([c[i] for c in chunks]) for i in (0, 1)), power, n_emitted,
                          *(np.concatenate([c[i] for c in chunks]) for i in (5, 6, 7))),
            bounces, rays, paths)


def _check_count(value, name):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        if isinstance(value, float) and value.is_integer():
            value = int(value)
        else:
            raise OptionError(f"{name} must be a whole number of photons, got {value!r}")
    if value < 0:
        raise OptionError(f"{name} must be zero or positive, got {value}")
    return int(value)


def trace_photons(scene, n_global, n_caustic=0, *, rng=None, pipeline=None, max_bounces=1000,
                  progress=False, record_paths=0):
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

    Returns
    -------
    PhotonMaps
    """
    from .scenes import load_scene

    scene = load_scene(scene)
    n_global = _check_count(n_global, "the number of global photons")
    n_caustic = _check_count(n_caustic, "the number of caustic photons")
    rng = np.random.default_rng(rng)
    pipeline = pipeline or Pipeline()
    # Independent streams for the two passes: changing one map's size leaves the other's
    # photons as they were.
    rng_global, rng_caustic = rng.spawn(2)
    paths = {}
    if n_global:
        global_map, bounces, rays, p = _fill_map(scene, pipeline, n_global, rng_global, False,
                                                 max_bounces, progress, record_paths)
        paths["global"] = p
    else:
        global_map, bounces, rays = StoredPhotons.empty(), 0, 0
    if n_caustic and len(scene.specular_bounding_spheres[1]):
        caustic_map, b, r, p = _fill_map(scene, pipeline, n_caustic, rng_caustic, True, max_bounces,
                                         progress, record_paths)
        bounces += b
        rays += r
        paths["caustic"] = p
    else:
        caustic_map = StoredPhotons.empty()
    return PhotonMaps(global_map, caustic_map, scene.name, bounces, paths, rays)
