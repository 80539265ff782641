"""Lesson 07 -- rendering the four terms: fill in the two estimators, then
``photonlab check four_terms``."""

import numpy as np


def direct_irradiance(point, normal, corner, edge_u, edge_v, radiance, visible, n_samples, rng):
    """Irradiance from a square light at each point, by stratified shadow rays.

    The light is the parallelogram ``corner + s·edge_u + t·edge_v``, s, t in [0, 1], of area
    ``A = |edge_u × edge_v|``, emitting radiance ``L_e`` to the side of ``n_light = (edge_u ×
    edge_v) / A``. With N points y_k on it (density 1/A),

        E(x) = (A / N) Σ_k L_e V(x, y_k) cos θ_x cos θ_y / |x − y_k|²,

    ``cos θ_x = ω · n``, ``cos θ_y = −ω · n_light``, ``ω = (y − x) / |y − x|``; a sample with
    either cosine ≤ 0 contributes nothing. **Stratify** the samples: with ``s = ⌊√N⌋``,
    sample k < s² is one uniform point in cell ``(k mod s, k div s)`` of an s × s grid over
    (s, t), the rest are uniform over the light.

    Parameters
    ----------
    point, normal : ndarray of shape (m, 3)
        Shading points and their unit normals.
    corner, edge_u, edge_v : ndarray of shape (3,)
    radiance : ndarray of shape (3,)
        The light's RGB radiance L_e.
    visible : callable
        ``visible(origin (K, 3), direction (K, 3) unit, distance (K,)) -> (K,) bool``: True
        where nothing lies between ``origin`` and ``origin + distance · direction`` (the
        shadow ray; the caller takes care of offsets from the surface).
    n_samples : int
        Shadow rays per point.
    rng : numpy.random.Generator

    Returns
    -------
    ndarray of shape (m, 3)
        The direct irradiance E; the reflected radiance at a diffuse point is ρ/π · E.
    """
    raise NotImplementedError("direct_irradiance: sum L_e V cos θ_x cos θ_y / d² over points on the light")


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
    raise NotImplementedError("final_gather: average the incoming radiance over cosine-weighted directions")
