"""Lesson 09 -- ambient occlusion: fill in the function, then
``photonlab check ambient_occlusion``."""

import numpy as np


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
    raise NotImplementedError("ambient_occlusion: the fraction of cosine-weighted rays that hit nothing near")
