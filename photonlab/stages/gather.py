"""Final gathering (slide "Indirect illumination"): the fourth integral of the slide's rendering
equation, estimated with cosine-weighted gather rays,

    E(x) = ∫ L(x, ω) cos θ dω ≈ (π / N) Σ_i L(x, ω_i),    ω_i ~ cos θ / π.

The renderer calls this at every new irradiance-cache record with ``incoming`` reading the
global photon map where each gather ray lands (:mod:`photonlab.render.gather`); lesson 07
grades it with a callable.
"""

import numpy as np

from .sampling import cosine_hemisphere, stratified_square, to_world


def final_gather(point, normal, incoming, n_rays, rng):
    """Irradiance at each point by final gathering: ``E = π/N Σ_i L(x, ω_i)``.

    The gather directions ω_i are cosine-weighted about the normal (density cos θ / π),
    so the cosine and the density cancel and ``E = ∫ L cos θ dω ≈ (π / N) Σ L_i``. The
    renderer stratifies the two uniform numbers of the cosine warp as ``direct_irradiance``
    stratifies the light (any cosine-weighted sampling passes).

    Parameters
    ----------
    point, normal : ndarray of shape (m, 3)
    incoming : callable
        ``incoming(origin (K, 3), direction (K, 3) unit) -> (K, 3)``: the radiance arriving
        at ``origin`` from ``direction`` (in the renderer, the global map's estimate where
        the gather ray hits).
    n_rays : int
        Gather rays per point.
    rng : numpy.random.Generator

    Returns
    -------
    ndarray of shape (m, 3)
    """
    m = len(point)
    st = stratified_square(m, n_rays, rng).reshape(-1, 2)
    nr = np.repeat(normal, n_rays, axis=0)
    d = to_world(cosine_hemisphere(st[:, 0], st[:, 1]), nr)
    radiance = np.asarray(incoming(np.repeat(point, n_rays, axis=0), d), dtype=float)
    return np.pi * radiance.reshape(m, n_rays, 3).mean(axis=1)
