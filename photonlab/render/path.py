"""A brute-force path tracer in the same framework: photonlab's own ground truth.

Unbiased and noisy where photon mapping is biased and smooth. Each eye path:

- at a diffuse surface, adds next-event estimation (a shadow ray to the lights,
  :func:`~photonlab.render.direct.irradiance_direct`) and continues in a cosine-weighted
  direction, its throughput multiplied by ρ;
- at a mirror or glossy component, continues along the sampled specular direction;
- at glass, reflects with probability F and refracts otherwise;
- counts emitted light only when seen from the eye or through specular bounces, since
  next-event estimation has already counted it after diffuse ones;
- ends by Russian roulette after three bounces.
"""

import numpy as np

from ..geometry import scene_geometry
from ..stages.sampling import cosine_hemisphere, phong_lobe, to_world
from ..stages.scattering import fresnel, reflect, refract
from .direct import irradiance_direct
from .surfaces import AIR, emitted_radiance, glass_crossing, hit_surfaces


def trace_paths(scene, origin, direction, rng, max_depth=64, environment=None):
    """Radiance along each eye ray, one path sample each.

    Parameters
    ----------
    scene : Scene
    origin, direction : ndarray of shape (N, 3)
    rng : numpy.random.Generator
    max_depth : int
    environment : callable, optional
        Radiance of rays that leave the scene.

    Returns
    -------
    ndarray of shape (N, 3)
    """
    geom, mats = scene_geometry(scene), scene.materials
    n = len(origin)
    out = np.zeros((n, 3))
    rows = np.arange(n)
    weight = np.ones((n, 3))
    count_emission = np.ones(n, dtype=bool)
    # The glass each path travels in; eye rays start in air (see surfaces.glass_crossing).
    medium = np.full(n, AIR, dtype=np.int64)
    for depth in range(max_depth):
        if len(rows) == 0:
            break
        hit = geom.intersect(origin, direction)
        le = emitted_radiance(scene, origin, direction, hit)
        add = count_emission & (le.max(axis=1) > 0)
        out[rows[add]] += weight[add] * le[add]
        if environment is not None and (~hit.hit).any():
            miss = ~hit.hit
            out[rows[miss & count_emission]] += weight[miss & count_emission] * environment(direction[miss & count_emission])
        ok = hit.hit
        rows, weight, direction, medium = rows[ok], weight[ok], direction[ok], medium[ok]
        if len(rows) == 0:
            break
        point, mat, geo_n, normal, a_d, a_s, ior = hit_surfaces(hit, ok, direction, mats)
        m = len(rows)
        u = rng.random((m, 3))
        glass = ior > 0
        w_d, w_s = a_d.mean(axis=1), a_s.mean(axis=1)
        p_d = np.where(glass, 0.0, w_d / np.maximum(w_d + w_s, 1e-300))
        take_d = (u[:, 0] < p_d) & ~glass
        take_s = ~take_d & ~glass & (w_s > 0)
        new_d = np.zeros_like(direction)
        new_w = np.zeros_like(weight)

        if take_d.any():
            s = take_d
            e = irradiance_direct(scene, point[s], normal[s], rng, light_samples=1)
            fr = a_d[s] / p_d[s, None] / np.pi
            out[rows[s]] += weight[s] * fr * e
            new_d[s] = to_world(cosine_hemisphere(u[s, 1], u[s, 2]), normal[s])
            new_w[s] = weight[s] * a_d[s] / p_d[s, None]
        if take_s.any():
            s = take_s
            d = reflect(direction[s], normal[s])
            glossy = np.isfinite(mats.exponent[mat[s]])
            if glossy.any():
                d[glossy] = to_world(phong_lobe(u[s, 1][glossy], u[s, 2][glossy], mats.exponent[mat[s]][glossy]),
                                     d[glossy])
            new_d[s] = d
            ok_dir = np.einsum("ij,ij->i", d, normal[s]) > 0
            new_w[s] = weight[s] * a_s[s] / (1 - p_d[s, None]) * ok_dir[:, None]
        if glass.any():
            s = glass
            cos = np.einsum("ij,ij->i", direction[s], geo_n[s])
            eta, after = glass_crossing(medium[s], mat[s], mats.ior)
            f = fresnel(np.abs(cos), eta)
            t_dir, tir = refract(direction[s], normal[s], eta)
            r_dir = reflect(direction[s], normal[s])
            take_t = (u[s, 1] >= f) & ~tir
            new_d[s] = np.where(take_t[:, None], t_dir, r_dir)
            medium[np.flatnonzero(s)[take_t]] = after[take_t]
            new_w[s] = weight[s]
        count_emission = ~take_d
        if depth >= 3:
            p = np.clip(new_w.max(axis=1), 0.05, 1.0)
            survive = rng.random(m) < p
            new_w = new_w / p[:, None]
            keep = survive
        else:
            keep = np.ones(m, dtype=bool)
        keep &= new_w.max(axis=1) > 0
        rows, weight, direction, medium = rows[keep], new_w[keep], new_d[keep], medium[keep]
        count_emission = count_emission[keep]
        origin = geom.offset_origin(point[keep], geo_n[keep], direction)
    return out
