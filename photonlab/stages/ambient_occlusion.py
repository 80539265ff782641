"""Ambient occlusion (slide "Ambient Occlusion"): a rendering trick, not a solution of the
rendering equation. The fraction of cosine-weighted rays from x that travel a maximum
distance without hitting anything,

    AO(x) = (1 / N) Σ_i V(x, ω_i, d_max),    ω_i ~ cos θ / π,

shades the surface as if it were lit by a uniform sky, darkening creases and contacts. The
renderer (``--method ao``) calls this with ``hit_distance`` casting the rays in the scene.
"""

import numpy as np

from .sampling import cosine_hemisphere, stratified_square, to_world


def ambient_occlusion(point, normal, hit_distance, n_rays, max_distance, rng):
    """Fraction of cosine-weighted rays from each point that hit nothing within max_distance.

        AO(x) = (1 / N) Σ_i V(x, ω_i, d_max),    ω_i ~ cos θ / π,

    V = 1 when the ray leaves x along ω_i without hitting a surface closer than d_max.
    1 on an open plane, 0 where everything is near. The renderer stratifies the two
    uniform numbers of the cosine warp (any cosine-weighted sampling passes).

    Parameters
    ----------
    point, normal : ndarray of shape (m, 3)
    hit_distance : callable
        ``hit_distance(origin (K, 3), direction (K, 3) unit) -> (K,)``: the distance to the
        first surface along each ray, ``inf`` if it hits nothing (the caller takes care of
        offsets from the surface).
    n_rays : int
        Rays per point.
    max_distance : float
        Surfaces farther than this do not occlude.
    rng : numpy.random.Generator

    Returns
    -------
    ndarray of shape (m,)
        In [0, 1].
    """
    m = len(point)
    st = stratified_square(m, n_rays, rng).reshape(-1, 2)
    nr = np.repeat(normal, n_rays, axis=0)
    d = to_world(cosine_hemisphere(st[:, 0], st[:, 1]), nr)
    t = np.asarray(hit_distance(np.repeat(point, n_rays, axis=0), d), dtype=float)
    return (~(t < max_distance)).reshape(m, n_rays).mean(axis=1)
