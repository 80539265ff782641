"""Sampling warps shared by the stages: local frames, hemispheres, cones and lobes.

Each warp maps uniform numbers to directions with a known density, which the tests check
with chi-square tests against that density.
"""

import numpy as np


def orthonormal_basis(normal):
    """Two tangents completing each unit normal to a right-handed frame.

    Uses the branch-free construction of Duff et al. (2017), so no ray takes a Python
    branch.

    Parameters
    ----------
    normal : ndarray of shape (N, 3)
        Unit vectors.

    Returns
    -------
    tangent, bitangent : ndarray of shape (N, 3)
        ``tangent × bitangent = normal``.
    """
    x, y, z = normal[:, 0], normal[:, 1], normal[:, 2]
    sign = np.where(z >= 0, 1.0, -1.0)
    a = -1.0 / (sign + z)
    b = x * y * a
    tangent = np.empty_like(normal)
    tangent[:, 0] = 1.0 + sign * x * x * a
    tangent[:, 1] = sign * b
    tangent[:, 2] = -sign * x
    bitangent = np.empty_like(normal)
    bitangent[:, 0] = b
    bitangent[:, 1] = sign + y * y * a
    bitangent[:, 2] = -y
    return tangent, bitangent


def to_world(local, normal):
    """Rotate local directions (z along the normal) into world space.

    Parameters
    ----------
    local : ndarray of shape (N, 3)
    normal : ndarray of shape (N, 3)

    Returns
    -------
    ndarray of shape (N, 3)
    """
    t, b = orthonormal_basis(normal)
    return local[:, :1] * t + local[:, 1:2] * b + local[:, 2:3] * normal


def cosine_hemisphere(u, v):
    """The slide's diffuse direction: ``(cos(2πv)·√u, sin(2πv)·√u, √(1 − u))``.

    Its density over solid angle is ``cos θ / π``: the direction of light leaving a
    Lambertian surface, and of a photon it reflects.

    Parameters
    ----------
    u, v : ndarray of shape (N,)
        Uniform numbers in [0, 1).

    Returns
    -------
    ndarray of shape (N, 3)
        Unit directions about +z.
    """
    phi = 2.0 * np.pi * v
    s = np.sqrt(u)
    d = np.empty((len(u), 3))
    d[:, 0] = np.cos(phi) * s
    d[:, 1] = np.sin(phi) * s
    d[:, 2] = np.sqrt(1.0 - u)
    return d


def uniform_cone(u, v, cos_max):
    """Directions uniform in the cone ``cos θ ≥ cos_max`` about +z.

    Density ``1 / (2π (1 − cos_max))`` over solid angle; ``cos_max = -1`` is the sphere.

    Parameters
    ----------
    u, v : ndarray of shape (N,)
    cos_max : float or ndarray of shape (N,)

    Returns
    -------
    ndarray of shape (N, 3)
    """
    cos_t = 1.0 - u * (1.0 - cos_max)
    sin_t = np.sqrt(np.maximum(0.0, 1.0 - cos_t * cos_t))
    phi = 2.0 * np.pi * v
    return np.stack([np.cos(phi) * sin_t, np.sin(phi) * sin_t, cos_t], axis=1)


def phong_lobe(u, v, exponent):
    """Directions about +z with density ``(n + 1) / (2π) · cos^n α``.

    ``cos α = u^(1/(n+1))``: the glossy (Phong) specular lobe around the mirror direction.

    Parameters
    ----------
    u, v : ndarray of shape (N,)
    exponent : ndarray of shape (N,)

    Returns
    -------
    ndarray of shape (N, 3)
    """
    cos_a = u ** (1.0 / (exponent + 1.0))
    sin_a = np.sqrt(np.maximum(0.0, 1.0 - cos_a * cos_a))
    phi = 2.0 * np.pi * v
    return np.stack([np.cos(phi) * sin_a, np.sin(phi) * sin_a, cos_a], axis=1)


def rejection_sphere(n, rng):
    """The slide's point-light direction: a point uniform in the cube ``[-1, 1]³``, kept
    if it lies inside the unit sphere, then normalised.

    The loop of the slide (``do { ... } while (x² + y² + z² > 1)``) runs on whole batches:
    each round draws enough candidates for the photons still missing (a fraction π/6 of
    them is accepted).

    Parameters
    ----------
    n : int
    rng : numpy.random.Generator

    Returns
    -------
    ndarray of shape (n, 3)
        Unit vectors, uniform over the sphere (density ``1 / (4π)``).
    """
    out = np.empty((n, 3))
    filled = 0
    while filled < n:
        need = n - filled
        cand = 2.0 * rng.random((int(need * 6 / np.pi * 1.1) + 16, 3)) - 1.0
        r2 = np.einsum("ij,ij->i", cand, cand)
        # Points at the very centre have no direction; they are rejected with the corners.
        keep = cand[(r2 <= 1.0) & (r2 > 1e-12)][:need]
        out[filled:filled + len(keep)] = keep
        filled += len(keep)
    return out / np.linalg.norm(out, axis=1, keepdims=True)


def stratified_square(n_points, samples, rng):
    """``samples`` jittered points per shading point on the unit square.

    The first ``s²`` samples (``s = ⌊√samples⌋``) fill an s × s grid of strata, one jittered
    point each; the rest are uniform.

    Returns
    -------
    ndarray of shape (n_points, samples, 2)
    """
    s = max(int(np.floor(np.sqrt(samples))), 1)
    k = np.arange(samples)
    strat = k < s * s
    cell = np.stack([k % s, k // s], axis=1).astype(float)
    u = rng.random((n_points, samples, 2))
    return np.where(strat[None, :, None], (cell[None] + u) / s, u)
