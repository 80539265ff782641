"""Specular reflection and refraction (the second integral of the slide's rendering
equation): eye rays are followed through mirrors and glass by recursion until they reach
diffuse surfaces.

The recursion runs on whole batches. Every ray carries a ``throughput`` (N, 3), the product
of the specular reflectances on its way back to the eye. At glass a ray splits into the
reflected ray, weighted by the Fresnel reflectance F, and the refracted one, weighted by
1 − F, as Whitted ray tracing does. A mixture surface (diffuse + specular) both ends a
branch at its diffuse component and continues a specular one.
"""

from dataclasses import dataclass

import numpy as np

from ..geometry import scene_geometry
from ..stages.sampling import phong_lobe, to_world
from ..stages.scattering import fresnel, reflect, refract
from .surfaces import AIR, emitted_radiance, environment_radiance, glass_crossing, has_environment, hit_surfaces


@dataclass
class DiffuseHits:
    """Where eye rays reach diffuse surfaces, and how much each counts.

    Attributes
    ----------
    point, normal : ndarray of shape (m, 3)
        Hit point and the unit normal facing the ray.
    direction : ndarray of shape (m, 3)
        The ray's direction of travel.
    diffuse : ndarray of shape (m, 3)
        Diffuse albedo ρ at the hit.
    throughput : ndarray of shape (m, 3)
        Weight of the hit in its pixel (1 / spp times specular reflectances).
    pixel : ndarray of shape (m,) int
    specular_depth : ndarray of shape (m,) int
        Specular bounces between the eye and the hit (0: seen directly).
    surface : ndarray of shape (m,) int
        The object hit (``Scene.objects`` index): photons and irradiance of other objects
        never light it, and the indirect term is shared only on one object
        (:func:`~.integrators.eye.shading_groups`).
    """

    point: np.ndarray
    normal: np.ndarray
    direction: np.ndarray
    diffuse: np.ndarray
    throughput: np.ndarray
    pixel: np.ndarray
    specular_depth: np.ndarray
    surface: np.ndarray = None

    def __post_init__(self):
        if self.surface is None:
            self.surface = np.full(len(self.point), -1, dtype=np.int64)

    def __len__(self):
        return len(self.point)

    def take(self, sel):
        """The hits ``sel`` (a mask, indices or a slice)."""
        fields = (getattr(self, f) for f in self.__dataclass_fields__)
        if isinstance(sel, np.ndarray) and sel.dtype == bool:
            return DiffuseHits(*(a.compress(sel, axis=0) for a in fields))
        if isinstance(sel, np.ndarray):
            return DiffuseHits(*(a.take(sel, axis=0) for a in fields))
        return DiffuseHits(*(a[sel] for a in fields))

    @classmethod
    def concatenate(cls, parts):
        if not parts:
            z = np.zeros((0, 3))
            return cls(z, z, z, z, z, np.zeros(0, int), np.zeros(0, int), np.zeros(0, np.int64))
        return cls(*(np.concatenate([getattr(p, f) for p in parts]) for f in cls.__dataclass_fields__))


def trace_to_diffuse(scene, origin, direction, throughput, pixel, rng, max_depth=8, min_weight=1e-3):
    """Follow eye rays through specular surfaces to the diffuse surfaces they reach.

    Parameters
    ----------
    scene : Scene
    origin, direction : ndarray of shape (N, 3)
    throughput : ndarray of shape (N, 3)
    pixel : ndarray of shape (N,) int
    rng : numpy.random.Generator
        For glossy lobes only; mirrors and glass are deterministic.
    max_depth : int
        Specular bounces after which a branch is dropped.
    min_weight : float
        Branches whose throughput falls below this (relative to the pixel's weight) are
        dropped.

    Returns
    -------
    hits : DiffuseHits
    emission : tuple (pixel (k,), radiance (k, 3), specular_depth (k,), sky (k,) bool)
        Light sources seen along the rays, already weighted by throughput; ``sky`` marks
        the sky seen by rays that leave the scene.
    """
    geom, mats = scene_geometry(scene), scene.materials
    parts = []
    em_pix, em_rad, em_depth, em_sky = [], [], [], []
    depth = np.zeros(len(origin), dtype=int)
    # The glass each ray travels in; the camera is in air (see surfaces.glass_crossing).
    medium = np.full(len(origin), AIR, dtype=np.int64)
    cutoff = min_weight * throughput.max(initial=0.0)
    sky = has_environment(scene)
    for level in range(max_depth + 1):
        if len(origin) == 0:
            break
        hit = geom.intersect(origin, direction)
        le = emitted_radiance(scene, origin, direction, hit)
        seen = le.max(axis=1) > 0
        if seen.any():
            em_pix.append(pixel[seen])
            em_rad.append(le[seen] * throughput[seen])
            em_depth.append(depth[seen])
            em_sky.append(np.zeros(int(seen.sum()), dtype=bool))
        if sky and not hit.hit.all():
            miss = np.flatnonzero(~hit.hit)
            ls = environment_radiance(scene, direction[miss])
            up = ls.max(axis=1) > 0
            miss, ls = miss[up], ls[up]
            em_pix.append(pixel[miss])
            em_rad.append(ls * throughput[miss])
            em_depth.append(depth[miss])
            em_sky.append(np.ones(len(miss), dtype=bool))
        ok = hit.hit
        # compress() and take() keep rows three to four times faster than a[mask], a[index].
        origin, direction, throughput, pixel, depth, medium = (
            a.compress(ok, axis=0) for a in (origin, direction, throughput, pixel, depth, medium))
        point, mat, geo_n, normal, a_d, a_s, ior = hit_surfaces(hit, ok, direction, mats)
        surface = geom.object.take(hit.primitive.compress(ok))

        dif = a_d.max(axis=1) > 0
        if dif.any():
            parts.append(DiffuseHits(*(a.compress(dif, axis=0) for a in (point, normal, direction, a_d, throughput,
                                                                         pixel, depth, surface))))
        if level == max_depth:
            break

        new_o, new_d, new_w, new_p, new_depth, new_m = [], [], [], [], [], []

        def push(sel, d, w, m):
            keep = w.max(axis=1) > cutoff
            sel_idx = np.flatnonzero(sel)[keep]
            if len(sel_idx):
                d = d[keep]
                new_o.append(geom.offset_origin(point[sel_idx], geo_n[sel_idx], d))
                new_d.append(d)
                new_w.append(w[keep])
                new_p.append(pixel[sel_idx])
                new_depth.append(depth[sel_idx] + 1)
                new_m.append(m[keep])

        spec = (a_s.max(axis=1) > 0) & (ior == 0)
        if spec.any():
            d = reflect(direction[spec], normal[spec])
            glossy = np.isfinite(mats.exponent[mat[spec]])
            if glossy.any():
                u = rng.random((int(glossy.sum()), 2))
                lobe = to_world(phong_lobe(u[:, 0], u[:, 1], mats.exponent[mat[spec]][glossy]), d[glossy])
                d[glossy] = lobe
            w = throughput[spec] * a_s[spec]
            w[np.einsum("ij,ij->i", d, normal[spec]) <= 0] = 0.0
            push(spec, d, w, medium[spec])
        glass = ior > 0
        if glass.any():
            cos = np.einsum("ij,ij->i", direction[glass], geo_n[glass])
            eta, after = glass_crossing(medium[glass], mat[glass], mats.ior)
            f = fresnel(np.abs(cos), eta)
            push(glass, reflect(direction[glass], normal[glass]), throughput[glass] * f[:, None], medium[glass])
            t_dir, tir = refract(direction[glass], normal[glass], eta)
            w = throughput[glass] * (1.0 - f)[:, None]
            w[tir] = 0.0
            push(glass, t_dir, w, after)
        if not new_o:
            break
        origin, direction = np.concatenate(new_o), np.concatenate(new_d)
        throughput, pixel, depth = np.concatenate(new_w), np.concatenate(new_p), np.concatenate(new_depth)
        medium = np.concatenate(new_m)

    emission = (np.concatenate(em_pix) if em_pix else np.zeros(0, int),
                np.concatenate(em_rad) if em_rad else np.zeros((0, 3)),
                np.concatenate(em_depth) if em_depth else np.zeros(0, int),
                np.concatenate(em_sky) if em_sky else np.zeros(0, bool))
    return DiffuseHits.concatenate(parts), emission
