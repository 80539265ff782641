"""Reference solution of lesson 07: direct light from a square light, and final gathering.

The same estimators as the renderer's (:func:`photonlab.render.direct.irradiance_direct`
for a square light, :func:`photonlab.render.gather.gather_irradiance`), with the scene's
shadow rays and gather rays replaced by the callables the exercise is given.
"""

import numpy as np

from photonlab.stages.sampling import stratified_square
from photonlab.stages.sampling import cosine_hemisphere, to_world


def direct_irradiance(point, normal, corner, edge_u, edge_v, radiance, visible, n_samples, rng):
    """Irradiance from a square light by stratified shadow rays (see the exercise)."""
    m = len(point)
    st = stratified_square(m, n_samples, rng).reshape(-1, 2)
    p = np.repeat(point, n_samples, axis=0)
    nrm = np.repeat(normal, n_samples, axis=0)
    y = corner + st[:, :1] * edge_u + st[:, 1:] * edge_v
    cross = np.cross(edge_u, edge_v)
    area = np.linalg.norm(cross)
    n_light = cross / area
    d = y - p
    dist = np.linalg.norm(d, axis=1)
    w = d / dist[:, None]
    cos_x = np.einsum("ij,ij->i", w, nrm)
    cos_y = -(w @ n_light)
    ok = (cos_x > 0) & (cos_y > 0)
    g = np.zeros(len(p))
    if ok.any():
        vis = np.asarray(visible(p[ok], w[ok], dist[ok]), dtype=bool)
        g[ok] = vis * cos_x[ok] * cos_y[ok] / dist[ok] ** 2
    return (area / n_samples) * g.reshape(m, n_samples).sum(axis=1)[:, None] * np.asarray(radiance, float)


def final_gather(point, normal, incoming, n_rays, rng):
    """Irradiance by cosine-weighted gather rays, E = π/N Σ L (see the exercise)."""
    m = len(point)
    st = stratified_square(m, n_rays, rng).reshape(-1, 2)
    nr = np.repeat(normal, n_rays, axis=0)
    d = to_world(cosine_hemisphere(st[:, 0], st[:, 1]), nr)
    radiance = np.asarray(incoming(np.repeat(point, n_rays, axis=0), d), dtype=float)
    return np.pi * radiance.reshape(m, n_rays, 3).mean(axis=1)
