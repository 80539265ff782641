"""The rendering pass: the photon maps turned into an image, term by term.

The slide's solution of the rendering equation splits the reflected radiance into four:

    L_r = ∫ f_r L_i,l cos θ dω            direct illumination        (shadow rays)
        + ∫ f_r,s (L_i,c + L_i,d) cos θ dω specular reflection         (recursion)
        + ∫ f_r,d L_i,c cos θ dω           caustics                    (caustics map)
        + ∫ f_r,d L_i,d cos θ dω           indirect illumination       (final gathering)

and each term is computed where Jensen computes it. Eye rays are followed through mirrors and
glass (:mod:`.specular`) to diffuse surfaces; everything seen through at least one specular
bounce is the *specular* term, everything seen directly is split into direct, caustics and
indirect. The four terms add up to the full image.

Work is split into horizontal bands of the image, rendered by worker processes (one per
core) with independent random streams from ``SeedSequence.spawn``; each band keeps its own
irradiance cache.
"""

from __future__ import annotations

import os
import time
import warnings
from dataclasses import dataclass, field, fields, replace

import numpy as np

from ..errors import OptionError
from ..geometry import scene_geometry

TERMS = ("direct", "specular", "caustics", "indirect")
METHODS = ("photon", "global", "path", "ao")


@dataclass(frozen=True)
class RenderSettings:
    """Everything that decides an image. Lengths are fractions of the scene's size."""

    width: int = 512
    height: int = 512
    spp: int = 0
    edge_spp: int = 0
    n_global: int = 200_000
    n_caustic: int = 50_000
    seed: int = 0
    method: str = "photon"
    terms: tuple = TERMS
    light_samples: int = 9
    caustic_k: int = 60
    caustic_radius: float = 0.03
    caustic_filter: str = "cone"
    global_k: int = 100
    global_radius: float = 0.1
    precompute_stride: int = 4
    gather_rays: int = 256
    irradiance_cache: bool = True
    cache_gradients: bool = True
    cache_a: float = 0.2
    cache_r_min: float = 0.01
    cache_r_max: float = 0.2
    ao_rays: int = 16
    ao_distance: float = 0.2
    max_specular: int = 8
    workers: int = 0
    bands: int = 0

    def validated(self):
        """Return self with automatic values filled in, or raise OptionError naming the bad option.

        ``spp = 0`` (the default) spends a budget of about a million eye samples on the
        image, at least 4 and at most 64 per pixel: 4 at 512 × 512, 64 at 64 × 64.
        ``edge_spp = 0`` gives pixels on object edges four times ``spp`` (at most 64).
        """
        if isinstance(self.width, (int, np.integer)) and isinstance(self.height, (int, np.integer)) \
                and self.width > 0 and self.height > 0:
            spp = self.spp or int(np.clip(round(2**20 / (self.width * self.height)), 4, 64))
            edge = self.edge_spp or max(spp, min(4 * spp, 64))
            if (spp, edge) != (self.spp, self.edge_spp):
                return replace(self, spp=spp, edge_spp=edge).validated()
        for name in ("width", "height", "spp", "light_samples", "caustic_k", "global_k",
                     "gather_rays", "ao_rays", "precompute_stride"):
            v = getattr(self, name)
            if not isinstance(v, (int, np.integer)) or isinstance(v, bool) or v < 1:
                raise OptionError(f"{name} must be a positive whole number, got {v!r}")
        for name in ("n_global", "n_caustic"):
            v = getattr(self, name)
            if not isinstance(v, (int, np.integer)) or isinstance(v, bool) or v < 0:
                raise OptionError(f"{name.replace('n_', 'the number of ')} photons must be zero or "
                                  f"positive, got {v!r}")
        if self.method not in METHODS:
            raise OptionError(f"unknown method {self.method!r}; use one of {', '.join(METHODS)}")
        bad = [t for t in self.terms if t not in TERMS]
        if bad or not self.terms:
            raise OptionError(f"unknown term {bad[0]!r}; the terms are {', '.join(TERMS)}" if bad else
                              f"no term to render; give some of {', '.join(TERMS)}")
        if not 0 < self.cache_a <= 10:
            raise OptionError(f"the irradiance cache's error bound a must be in (0, 10], got {self.cache_a}")
        for name in ("caustic_radius", "global_radius", "ao_distance", "cache_r_min", "cache_r_max"):
            if not getattr(self, name) > 0:
                raise OptionError(f"{name} must be positive, got {getattr(self, name)}")
        from .estimate import FILTERS

        if self.caustic_filter not in FILTERS:
            raise OptionError(f"unknown filter {self.caustic_filter!r}; use one of {', '.join(FILTERS)}")
        return self


QUALITY = {
    "draft": dict(spp=1, light_samples=1, gather_rays=64, n_global=50_000, n_caustic=20_000, cache_a=0.3),
    "default": {},
    "high": dict(spp=16, light_samples=4, gather_rays=512, cache_a=0.12, n_global=500_000, n_caustic=200_000),
}


@dataclass
class RenderResult:
    """An image and how it was made.

    Attributes
    ----------
    image : ndarray of shape (H, W, 3) float32
        Linear radiance in the scene's units: the sum of the terms rendered.
    terms : dict of str to ndarray of shape (H, W, 3)
        Each term alone (for ``method="photon"``).
    timings : dict of str to float
        Seconds per phase, summed over worker processes for the per-term phases.
    cache_points : ndarray of shape (n, 3)
        Irradiance cache record positions (the lecture's "indirect irradiance" figure).
    """

    image: np.ndarray
    terms: dict
    timings: dict
    cache_points: np.ndarray
    settings: RenderSettings
    maps: object = None
    warnings: list = field(default_factory=list)


# Set in the parent before the worker pool forks, read by the workers: forked processes
# share it copy-on-write, so the photon maps and trees are never pickled.
_STATE = {}


def _prepare(scene, settings, maps):
    from ..photonmap import PhotonMap
    from .gather import PrecomputedIrradiance

    timings = {}
    scale = scene.scale
    t0 = time.perf_counter()
    pm_caustic = None
    if settings.method == "photon" and "caustics" in settings.terms or "specular" in settings.terms:
        c = maps.caustic_map
        pm_caustic = PhotonMap(c.position, c.direction, c.power, normal=c.normal, surface=c.surface) if len(c) else None
    pm_global = None
    precomputed = None
    if settings.method == "global":
        g = maps.global_map
        pm_global = PhotonMap(g.position, g.direction, g.power, normal=g.normal, surface=g.surface) if len(g) else None
    if settings.method == "photon" and ("indirect" in settings.terms or "specular" in settings.terms):
        precomputed = PrecomputedIrradiance(maps.global_map, settings.global_k, settings.global_radius * scale,
                                            settings.precompute_stride, scene=scene,
                                            rng=np.random.default_rng(settings.seed + 1))
    timings["precompute"] = time.perf_counter() - t0
    return {"scene": scene, "settings": settings, "maps": maps, "caustic": pm_caustic,
            "global": pm_global, "precomputed": precomputed}, timings


def _band(task):
    """Render rows [start, stop) of the image; run in a worker process (or in-process)."""
    from .camera import adaptive_camera_rays

    start, stop, seed, samples = task
    st = _STATE
    scene, s = st["scene"], st["settings"]
    rng = np.random.default_rng(seed)
    w, h = s.width, s.height
    n_pix = (stop - start) * w
    images = {}
    timings = {}
    cache_points = np.zeros((0, 3))

    def acc(name, pixel, radiance):
        img = images.setdefault(name, np.zeros((n_pix, 3)))
        local = pixel - start * w
        for c in range(3):
            img[:, c] += np.bincount(local, weights=radiance[:, c], minlength=n_pix)

    def timed(name, fn, *args):
        t0 = time.perf_counter()
        out = fn(*args)
        timings[name] = timings.get(name, 0.0) + time.perf_counter() - t0
        return out

    size = _task_size(task, s)
    if s.method == "path":
        # One task is a few rows and some of the samples (see _path_tasks): memory stays
        # bounded at any image size and spp.
        from .camera import camera_rays
        from .path import trace_paths
        from .surfaces import environment_radiance, has_environment

        origin, direction, pixel = timed("camera", camera_rays, scene.camera, w, h, samples, rng, (start, stop))
        env = (lambda d: environment_radiance(scene, d)) if has_environment(scene) else None
        radiance = timed("path", trace_paths, scene, origin, direction, rng, 64, env)
        acc("path", pixel, radiance / s.spp)
        return start, stop, images, timings, cache_points, size
    origin, direction, pixel, weight = timed("camera", adaptive_camera_rays, scene, w, h, s.spp, s.edge_spp, rng,
                                             (start, stop))
    if s.method == "ao":
        from .ao import ambient_occlusion
        from .surfaces import facing_normal

        hit = scene_geometry(scene).intersect(origin, direction)
        ok = hit.hit
        n = facing_normal(hit.normal[ok], direction[ok])
        vis = timed("ao", ambient_occlusion, scene, hit.point[ok], n, rng, s.ao_rays, s.ao_distance * scene.scale)
        acc("ao", pixel[ok], np.repeat((vis * weight[ok])[:, None], 3, axis=1))
        return start, stop, images, timings, cache_points, size

    from .specular import trace_to_diffuse

    throughput = np.repeat(weight[:, None], 3, axis=1)
    hits, emission = timed("specular", trace_to_diffuse, scene, origin, direction, throughput, pixel, rng,
                           s.max_specular)
    em_pix, em_rad, em_depth, _ = timed("specular", _supersample_light_edges, scene, s, rng, pixel, emission)
    seen_direct = hits.specular_depth == 0
    if s.method == "global":
        from .estimate import irradiance_estimate

        if st["global"] is not None:
            e, _ = timed("global", irradiance_estimate, st["global"], hits.point, hits.normal, s.global_k,
                         s.global_radius * scene.scale, "none", 1.0, hits.surface)
            L = hits.diffuse / np.pi * e
            acc("global", hits.pixel, L * hits.throughput)
        acc("global", em_pix, em_rad)
        return start, stop, images, timings, cache_points, size

    want = set(s.terms)
    # Which hits each term needs: seen directly for direct/caustics/indirect, through a
    # specular bounce for the specular term (which then needs all three there).
    need = {t: (seen_direct if t != "specular" else ~seen_direct) for t in TERMS}
    shade = np.zeros(len(hits), dtype=bool)
    for t in want:
        shade |= need[t]
    if "specular" in want:
        sel = shade
    else:
        sel = shade & seen_direct
    sub = hits.take(sel)
    direct_on = ("direct" in want) | ("specular" in want)

    radiance = {}
    if direct_on:
        from .direct import irradiance_direct

        e = timed("direct", irradiance_direct, scene, sub.point, sub.normal, rng, s.light_samples)
        radiance["direct"] = sub.diffuse / np.pi * e
    if ("caustics" in want or "specular" in want) and st["caustic"] is not None:
        from .estimate import irradiance_estimate

        e, _ = timed("caustics", irradiance_estimate, st["caustic"], sub.point, sub.normal, s.caustic_k,
                     s.caustic_radius * scene.scale, s.caustic_filter, 1.0, sub.surface)
        radiance["caustics"] = sub.diffuse / np.pi * e
    if ("indirect" in want or "specular" in want) and st["precomputed"] is not None:
        from .gather import gather_irradiance

        def gather(p, n):
            return gather_irradiance(scene, p, n, st["precomputed"], s.gather_rays, rng, environment=None,
                                     gradients=s.irradiance_cache and s.cache_gradients)

        if s.irradiance_cache:
            from .irradiance_cache import IrradianceCache, cached_irradiance

            cache = IrradianceCache(s.cache_a, s.cache_r_min * scene.scale, s.cache_r_max * scene.scale,
                                    gradients=s.cache_gradients)
            e = timed("indirect", cached_irradiance, cache, sub.point, sub.normal, gather, rng, 0.05, 64,
                      sub.surface)
            cache_points = cache.position
        else:
            e = timed("indirect", gather, sub.point, sub.normal)[0]
        radiance["indirect"] = sub.diffuse / np.pi * e

    sd = seen_direct[sel]
    for t in ("direct", "caustics", "indirect"):
        if t in radiance and t in want:
            acc(t, sub.pixel[sd], radiance[t][sd] * sub.throughput[sd])
    if "direct" in want:
        d0 = em_depth == 0
        acc("direct", em_pix[d0], em_rad[d0])
    if "specular" in want:
        total = sum(radiance[t][~sd] for t in radiance) if radiance else np.zeros((int((~sd).sum()), 3))
        acc("specular", sub.pixel[~sd], total * sub.throughput[~sd])
        d1 = em_depth > 0
        acc("specular", em_pix[d1], em_rad[d1])
    return start, stop, images, timings, cache_points, size


#: Eye paths per path-tracing task: about 150 MB of path state in flight per worker.
PATH_RAYS_PER_TASK = 1 << 17


def _path_tasks(settings, seed):
    """Split a path-traced image into tasks of at most PATH_RAYS_PER_TASK eye paths: a few
    rows with all their samples, or one row with some of them. Returns (start row, stop
    row, seed, samples) per task."""
    w, h, spp = settings.width, settings.height, settings.spp
    per_pass = max(1, min(spp, PATH_RAYS_PER_TASK // w))
    passes = [per_pass] * (spp // per_pass) + ([spp % per_pass] if spp % per_pass else [])
    rows = max(1, PATH_RAYS_PER_TASK // (w * per_pass))
    bands = [(a, min(a + rows, h)) for a in range(0, h, rows)]
    seeds = seed.spawn(len(bands) * len(passes))
    return [(a, b, seeds[i * len(passes) + j], n) for i, (a, b) in enumerate(bands) for j, n in enumerate(passes)]


def _task_size(task, settings):
    """Progress units of a task: samples for path tracing, one band otherwise."""
    start, stop, _, samples = task
    return (stop - start) * settings.width * samples if samples else 1


def _supersample_light_edges(scene, s, rng, pixel, emission, samples=256):
    """Re-sample the emission of pixels that see a light in only some of their samples.

    A light source is hundreds of times brighter than what it lights, so the few pixels on
    its outline (and on its reflections) carry a large share of the image's radiance; with a
    handful of samples per pixel their coverage, and the image's mean, would be noisy.
    These pixels get ``samples`` eye rays more, for the emission only. The sky is as bright
    as what it lights, so its outline is left to the ordinary edge sampling.
    """
    from .camera import camera_rays
    from .specular import trace_to_diffuse

    em_pix, em_rad, em_depth, em_sky = emission
    lamp = ~em_sky
    if not lamp.any():
        return emission
    from scipy.ndimage import binary_dilation, binary_erosion

    # A light pixel is one whose every sample sees the light: weights summing to one.
    counts = np.bincount(em_pix[lamp], minlength=s.width * s.height)
    samples_in = np.bincount(pixel, minlength=s.width * s.height)
    covered = counts >= np.maximum(samples_in, 1)
    counts = counts.reshape(s.height, s.width)
    covered = covered.reshape(s.height, s.width)
    # The outline: pixels next to a light pixel that are not deep inside one (a sliver of
    # the light may fall between all of a pixel's samples).
    ring = np.ones((3, 3), dtype=bool)
    near = binary_dilation(counts > 0, ring)
    inside = binary_erosion(covered, ring, border_value=1)
    band = np.zeros(s.width * s.height, dtype=bool)
    band[np.unique(pixel)] = True
    edge = np.flatnonzero((near & ~inside).ravel() & band)
    if len(edge) == 0:
        return emission
    o, d, pix = camera_rays(scene.camera, s.width, s.height, samples, rng, pixels=edge)
    _, (p2, r2, d2, s2) = trace_to_diffuse(scene, o, d, np.full((len(o), 3), 1.0 / samples), pix, rng,
                                           s.max_specular)
    keep = ~np.isin(em_pix, edge)
    return (np.concatenate([em_pix[keep], p2]), np.concatenate([em_rad[keep], r2]),
            np.concatenate([em_depth[keep], d2]), np.concatenate([em_sky[keep], s2]))


def _default_workers():
    # The cores this process may use (a container or taskset may allow fewer than the machine has).
    if not hasattr(os, "fork"):
        return 1
    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:
        cores = os.cpu_count() or 1
    return max(1, cores)


def render(scene, settings=None, *, maps=None, progress=False, **options):
    """Render a scene by photon mapping (or path tracing, ambient occlusion, the global map).

    Parameters
    ----------
    scene : Scene or str
    settings : RenderSettings, optional
    maps : photonlab.tracer.PhotonMaps, optional
        Photon maps to reuse; traced with the settings' counts and seed otherwise.
    progress : bool
    **options
        Overrides of :class:`RenderSettings` fields.

    Returns
    -------
    RenderResult
    """
    from ..scenes import load_scene
    from ..tracer import trace_photons

    scene = load_scene(scene)
    settings = replace(settings or RenderSettings(), **options).validated()
    if scene.camera is None:
        raise OptionError(f"scene {scene.name!r} has no camera; add a 'camera' to render it")
    timings = {}
    caught = []
    seeds = np.random.SeedSequence(settings.seed).spawn(2)
    scene_geometry(scene)  # build the acceleration structure once, before any fork
    t_all = time.perf_counter()
    if maps is None and settings.method in ("photon", "global"):
        t0 = time.perf_counter()
        with warnings.catch_warnings(record=True) as w:
            warnings.simplefilter("always")
            n_caustic = settings.n_caustic if settings.method == "photon" else 0
            maps = trace_photons(scene, settings.n_global, n_caustic, rng=np.random.default_rng(seeds[0]),
                                 progress=progress)
        caught += [str(x.message) for x in w]
        timings["photon tracing"] = time.perf_counter() - t0
    if maps is not None:
        state, t = _prepare(scene, settings, maps)
        timings.update(t)
    else:
        state = {"scene": scene, "settings": settings, "maps": None, "caustic": None, "global": None,
                 "precomputed": None}

    workers = settings.workers or _default_workers()
    n_bands = settings.bands or (1 if workers == 1 else 2 * workers)
    n_bands = min(n_bands, settings.height)
    edges = np.linspace(0, settings.height, n_bands + 1).astype(int)
    band_seeds = seeds[1].spawn(n_bands)
    if settings.method == "path":
        tasks = _path_tasks(settings, seeds[1])
    else:
        tasks = [(int(a), int(b), band_seeds[i], 0) for i, (a, b) in enumerate(zip(edges[:-1], edges[1:]))]

    _STATE.clear()
    _STATE.update(state)
    bar = None
    if progress:
        from tqdm.auto import tqdm

        if settings.method == "path":
            bar = tqdm(total=settings.width * settings.height * settings.spp, unit="sample", unit_scale=True,
                       desc=f"path {settings.width}x{settings.height}x{settings.spp}", leave=False)
        else:
            bar = tqdm(total=len(tasks), unit="band", desc=f"render {settings.width}x{settings.height}", leave=False)
    results = []
    t0 = time.perf_counter()
    try:
        if workers == 1:
            for task in tasks:
                results.append(_band(task))
                if bar:
                    bar.update(_task_size(task, settings))
        else:
            import multiprocessing as mp

            with mp.get_context("fork").Pool(workers) as pool:
                for r in pool.imap_unordered(_band, tasks):
                    results.append(r)
                    if bar:
                        bar.update(r[5])
    finally:
        _STATE.clear()
        if bar:
            bar.close()
    timings["shading (wall)"] = time.perf_counter() - t0

    h, w = settings.height, settings.width
    names = {n for r in results for n in r[2]}
    terms = {n: np.zeros((h * w, 3)) for n in names}
    cache_points = []
    for start, stop, images, t, cp, _ in results:
        for n, img in images.items():
            terms[n][start * w:stop * w] += img
        for k, v in t.items():
            timings[k] = timings.get(k, 0.0) + v
        cache_points.append(cp)
    terms = {n: img.reshape(h, w, 3).astype(np.float32) for n, img in terms.items()}
    image = np.zeros((h, w, 3), np.float32)
    for img in terms.values():
        image += img
    timings["total"] = time.perf_counter() - t_all
    if not image.any():
        caught.append(f"scene {scene.name!r}: the image is black; no light reaches what the camera sees")
    for message in caught:
        warnings.warn(message, RuntimeWarning, stacklevel=2)
    return RenderResult(image, terms, timings, np.concatenate(cache_points), settings, maps, caught)


def settings_for(quality="default", **options):
    """RenderSettings for a quality preset (``draft``, ``default``, ``high``) with overrides."""
    if quality not in QUALITY:
        raise OptionError(f"unknown quality {quality!r}; use one of {', '.join(QUALITY)}")
    base = RenderSettings(**QUALITY[quality])
    valid = {f.name for f in fields(RenderSettings)}
    return replace(base, **{k: v for k, v in options.items() if k in valid and v is not None})
