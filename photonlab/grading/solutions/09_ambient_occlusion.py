"""Reference solution of lesson 09: ambient occlusion as the renderer computes it
(:func:`photonlab.render.ao.ambient_occlusion`), the scene's rays replaced by a callable."""

import numpy as np

from photonlab.stages.sampling import stratified_square
from photonlab.stages.sampling import cosine_hemisphere, to_world


def ambient_occlusion(point, normal, hit_distance, n_rays, max_distance, rng):
    """Fraction of stratified cosine-weighted rays that travel ``max_distance`` unblocked."""
    m = len(point)
    st = stratified_square(m, n_rays, rng).reshape(-1, 2)
    nr = np.repeat(normal, n_rays, axis=0)
    d = to_world(cosine_hemisphere(st[:, 0], st[:, 1]), nr)
    t = np.asarray(hit_distance(np.repeat(point, n_rays, axis=0), d), dtype=float)
    return (~(t < max_distance)).reshape(m, n_rays).mean(axis=1)
