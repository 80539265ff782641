"""Jensen's two-pass photon mapping: the four terms of the slide "Rendering Equation Solution",

    L_r = ∫ f_r L_i,l cos θ dω            direct illumination        (shadow rays)
        + ∫ f_r,s (L_i,c + L_i,d) cos θ dω specular reflection         (recursion)
        + ∫ f_r,d L_i,c cos θ dω           caustics                    (caustics map)
        + ∫ f_r,d L_i,d cos θ dω           indirect illumination       (final gathering)

each computed where Jensen computes it, each by a stage of the pipeline. Eye rays are
followed through mirrors and glass to diffuse surfaces; everything seen through at least one
specular bounce is the *specular* term, everything seen directly is split into direct,
caustics and indirect. The four terms add up to the full image. Each task (a band of rows)
keeps its own irradiance cache; every second band starts from the records of bands rendered
before it (:meth:`~.base.Integrator.tasks`). Direct light and caustics are computed at every
eye sample, indirect light once per pixel and surface (:func:`~.eye.shading_groups`).
"""

import numpy as np

from ...photonmap import PhotonMap
from ..direct import irradiance_direct
from ..gather import PrecomputedIrradiance, gather_irradiance
from ..irradiance_cache import IrradianceCache, cached_irradiance
from ...forked import default_workers
from . import TERMS  # noqa: F401  (the terms this integrator renders)
from .base import Accumulator, Integrator
from .eye import see_diffuse, shading_groups


class SurfacePhotonMaps:
    """A photon map per object of the scene, for the radiance estimate at points on them.

    Jensen's estimate assumes the photons around x lie on x's own surface. The k photons
    nearest to a point on one side of a thin wall would include the other side's, and light
    would leak through; searching only the photons of the point's own object (and, inside
    the estimate, only those with its normal on its tangent plane) keeps every estimate on
    its surface. Points are grouped by object, so the loop runs over objects, not points.

    Parameters
    ----------
    stored : photonlab.tracer.StoredPhotons
    """

    def __init__(self, stored):
        order = np.argsort(stored.surface, kind="stable")
        ids, starts = np.unique(stored.surface[order], return_index=True)
        bounds = np.append(starts, len(order))
        self.maps = {}
        for obj, a, b in zip(ids, bounds[:-1], bounds[1:]):
            sel = order[a:b]
            self.maps[int(obj)] = PhotonMap(stored.position[sel], stored.direction[sel], stored.power[sel],
                                            normal=stored.normal[sel], surface=stored.surface[sel])

    def __bool__(self):
        return bool(self.maps)

    def radiance(self, radiance_estimate, point, normal, diffuse, surface, k, max_radius, filter="none", cone_k=1.0):
        """``radiance_estimate`` (the stage) at every point, each from its own object's photons.

        Parameters
        ----------
        radiance_estimate : callable
        point, normal, diffuse : ndarray of shape (m, 3)
        surface : ndarray of shape (m,) int
            The object each point lies on.

        Returns
        -------
        ndarray of shape (m, 3)
        """
        out = np.zeros((len(point), 3))
        order = np.argsort(surface, kind="stable")
        ids, starts = np.unique(surface[order], return_index=True)
        bounds = np.append(starts, len(order))
        for obj, a, b in zip(ids, bounds[:-1], bounds[1:]):
            pm = self.maps.get(int(obj))
            if pm is not None:
                rows = order[a:b]
                out[rows] = radiance_estimate(pm, point[rows], normal[rows], diffuse[rows], k, max_radius, filter,
                                              cone_k)
        return out


class PhotonMapping(Integrator):
    """The four terms (``method="photon"``); ``settings.terms`` picks which to render."""

    stages = ("radiance_estimate", "direct_irradiance", "final_gather", "ward_weight", "interpolate_irradiance")

    uses_photons = True
    caustic_photons = True

    def __init__(self, scene, settings, pipeline, maps=None, rng=None):
        super().__init__(scene, settings, pipeline, maps, rng)
        want = set(settings.terms)
        self.caustic_map = SurfacePhotonMaps(maps.caustic_map) if want & {"caustics", "specular"} else None
        self.precomputed = None
        if want & {"indirect", "specular"}:
            # Christensen's precomputed irradiance at the global map's photons: one lookup
            # per gather ray instead of one k-nearest search.
            self.precomputed = PrecomputedIrradiance(maps.global_map, settings.global_k,
                                                     settings.global_radius * scene.scale,
                                                     settings.precompute_stride, scene=scene, rng=rng, pipeline=pipeline,
                                                     workers=settings.workers or default_workers(),
                                                     coverage_probes=settings.coverage_probes,
                                                     crease_rays=settings.crease_rays,
                                                     secondary_gather=settings.secondary_gather)

    @classmethod
    def passes_on_for(cls, settings):
        """Bands take over earlier bands' irradiance cache records (:meth:`Integrator.tasks`)."""
        return bool(settings.irradiance_cache and set(settings.terms) & {"indirect", "specular"})

    def render_task(self, task):
        scene, s, stages = self.scene, self.settings, self.pipeline
        rng = np.random.default_rng(task.seed)
        acc = Accumulator(task, s.width)
        hits, (em_pix, em_rad, em_depth, _) = see_diffuse(scene, s, acc, rng)
        want = set(s.terms)
        seen_direct = hits.specular_depth == 0
        # The specular term needs all three diffuse terms where it lands; the others only
        # where the eye sees a diffuse surface directly.
        sel = np.ones(len(hits), bool) if "specular" in want else seen_direct.copy()
        if not want & {"direct", "caustics", "indirect"}:
            sel &= ~seen_direct
        sub = hits.take(sel)

        radiance = {}
        if want & {"direct", "specular"}:
            e = acc.timed("direct", irradiance_direct, scene, sub.point, sub.normal, rng, s.light_samples,
                          pipeline=stages)
            radiance["direct"] = sub.diffuse / np.pi * e
        if want & {"caustics", "specular"} and self.caustic_map:
            radiance["caustics"] = acc.timed("caustics", self.caustic_map.radiance, stages.radiance_estimate,
                                             sub.point, sub.normal, sub.diffuse, sub.surface, s.caustic_k,
                                             s.caustic_radius * scene.scale, s.caustic_filter, 1.0)
        if want & {"indirect", "specular"} and self.precomputed is not None:
            # Indirect light once per pixel, surface and facing (shading_groups): the irradiance
            # cache's interpolation is smooth over a pixel. Direct light and caustics stay at
            # every sample: shadow edges need the samples, and a caustic estimate from its k
            # photons changes from sample to sample (shared, its pixels were 10 % of the
            # image's mean noisier, rms, on the Box at 128 x 128).
            rep, group = shading_groups(sub, rng) if s.shade_once_per_pixel else (slice(None), slice(None))
            e = acc.timed("indirect", self._indirect, sub.take(rep), rng, acc, task.inherited)
            radiance["indirect"] = sub.diffuse / np.pi * e[group]

        sd = seen_direct[sel]
        for t in ("direct", "caustics", "indirect"):
            if t in radiance and t in want:
                acc.add(t, sub.pixel[sd], radiance[t][sd] * sub.throughput[sd])
        if "direct" in want:
            d0 = em_depth == 0
            acc.add("direct", em_pix[d0], em_rad[d0])
        if "specular" in want:
            total = sum(radiance[t][~sd] for t in radiance) if radiance else np.zeros((int((~sd).sum()), 3))
            acc.add("specular", sub.pixel[~sd], total * sub.throughput[~sd])
            d1 = em_depth > 0
            acc.add("specular", em_pix[d1], em_rad[d1])
        return acc.result

    def _indirect(self, sub, rng, acc, inherited=()):
        """Indirect irradiance by final gathering, through the irradiance cache if it is on.

        The cache starts from the ``inherited`` records (the bands beside this one, each a
        dict of :meth:`~..irradiance_cache.IrradianceCache.records`); the band's own records
        are handed on (``acc.result.handoff``) and drawn in the cache figure."""
        scene, s, stages = self.scene, self.settings, self.pipeline
        gradients = s.irradiance_cache and s.cache_gradients

        def gather(p, n):
            return gather_irradiance(scene, p, n, self.precomputed, s.gather_rays, rng, gradients=gradients,
                                     final_gather=stages.final_gather, secondary=s.secondary_gather)

        if not s.irradiance_cache:
            return gather(sub.point, sub.normal)[0]
        cache = IrradianceCache(s.cache_a, s.cache_r_min * scene.scale, s.cache_r_max * scene.scale,
                                gradients=s.cache_gradients)
        cache.inherit(*inherited)
        own = len(cache)
        e = cached_irradiance(cache, sub.point, sub.normal, gather, rng, 0.05, 64, sub.surface,
                              interpolate_irradiance=stages.interpolate_irradiance)
        acc.result.cache_points = cache.position[own:]
        acc.result.handoff = cache.records(own)
        return e
