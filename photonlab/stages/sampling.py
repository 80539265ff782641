"""Sampling warps shared by the stages: local frames, hemispheres, cones and lobes.

Each warp maps uniform numbers to directions with a known density, and that density stands
right beside it as ``<warp>_pdf`` (pbrt's Sample/PDF pairs): a density over solid angle,
``p(ω) dω``, about the warp's +z axis. The tests and the grader check every warp against
its pdf with one chi-square test, :func:`photonlab.stats.chi2_direction_test`.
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
    x, y, z = local[:, 0], local[:, 1], local[:, 2]
    # x·t + y·b + z·n, one world coordinate at a time: NumPy is slow on the rows of three of
    # a broadcast x[:, None] * t.
    world = np.empty_like(t)
    for i in range(3):
        world[:, i] = x * t[:, i] + y * b[:, i] + z * normal[:, i]
    return world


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
    cos_phi = np.cos(phi)
    # sin φ = ±√((1 − cos φ)(1 + cos φ)), positive for φ < π: a square root costs a tenth of
    # NumPy's float64 sine. The factored form keeps full precision near cos φ = ±1.
    sin_phi = np.copysign(np.sqrt((1.0 - cos_phi) * (1.0 + cos_phi)), np.pi - phi)
    d = np.empty((len(u), 3))
    d[:, 0] = cos_phi * s
    d[:, 1] = sin_phi * s
    d[:, 2] = np.sqrt(1.0 - u)
    return d


def cosine_hemisphere_pdf(cos_theta):
    """Density of :func:`cosine_hemisphere` over solid angle: ``p(ω) = cos θ / π``.

    Zero below the horizon (``cos θ ≤ 0``).

    Parameters
    ----------
    cos_theta : ndarray of shape (N,)
        Cosine of each direction's angle to +z (the normal).

    Returns
    -------
    ndarray of shape (N,)
    """
    return np.maximum(cos_theta, 0.0) / np.pi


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


def uniform_cone_pdf(cos_theta, cos_max):
    """Density of :func:`uniform_cone` over solid angle: ``p(ω) = 1 / (2π (1 − cos θ_max))``
    inside the cone ``cos θ ≥ cos θ_max``, zero outside.

    Parameters
    ----------
    cos_theta : ndarray of shape (N,)
        Cosine of each direction's angle to the cone's axis (+z).
    cos_max : float or ndarray of shape (N,)

    Returns
    -------
    ndarray of shape (N,)
    """
    cos_theta = np.asarray(cos_theta, dtype=float)
    return np.where(cos_theta >= cos_max, 1.0 / (2.0 * np.pi * (1.0 - cos_max)), 0.0)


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


def phong_lobe_pdf(cos_alpha, exponent):
    """Density of :func:`phong_lobe` over solid angle: ``p(ω) = (n + 1) / (2π) · cos^n α``.

    ``α`` is the angle to the lobe's axis (the mirror direction); zero for ``cos α ≤ 0``.

    Parameters
    ----------
    cos_alpha : ndarray of shape (N,)
    exponent : float or ndarray of shape (N,)
        The Phong exponent n.

    Returns
    -------
    ndarray of shape (N,)
    """
    return (exponent + 1.0) / (2.0 * np.pi) * np.maximum(cos_alpha, 0.0) ** exponent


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


def rejection_sphere_pdf(cos_theta):
    """Density of :func:`rejection_sphere` over solid angle: uniform, ``p(ω) = 1 / (4π)``.

    Parameters
    ----------
    cos_theta : ndarray of shape (N,)
        Cosine of each direction's angle to any axis (the density does not depend on it).

    Returns
    -------
    ndarray of shape (N,)
    """
    return np.full(np.shape(cos_theta), 1.0 / (4.0 * np.pi))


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


def stratified_grid(n_points, samples, rng):
    """``samples`` jittered points per shading point on an ``a × b`` grid of strata.

    ``a = ⌊√samples⌋`` columns and ``b = ⌊samples / a⌋`` rows, so that every sample has a
    stratum of its own when ``samples`` is ``a · b`` (8 = 2 × 4, 12 = 3 × 4), where
    :func:`stratified_square` stratifies only its largest square (4 of 8); the rest are
    uniform. For a square count it draws exactly what :func:`stratified_square` draws.
    Its density is :func:`stratified_square_pdf`'s.

    Returns
    -------
    ndarray of shape (n_points, samples, 2)
    """
    a = max(int(np.floor(np.sqrt(samples))), 1)
    b = max(samples // a, 1)
    k = np.arange(samples)
    strat = k < a * b
    cell = np.stack([k % a, (k // a) % b], axis=1).astype(float)
    u = rng.random((n_points, samples, 2))
    return np.where(strat[None, :, None], (cell[None] + u) / np.array([a, b], dtype=float), u)


def stratified_square_pdf(points):
    """Density of a sample of :func:`stratified_square` taken at random among a point's
    samples: uniform on the unit square, ``p(u, v) = 1``.

    One stratified sample alone is uniform on its own stratum only (density ``s²`` there);
    the set of them still expects ``samples · area`` points in any region, which is what an
    estimator ``(1/M) Σ f(x_k) / p(x_k)`` needs.

    Parameters
    ----------
    points : ndarray of shape (..., 2)

    Returns
    -------
    ndarray of shape (...)
    """
    points = np.asarray(points, dtype=float)
    inside = ((points >= 0.0) & (points <= 1.0)).all(axis=-1)
    return inside.astype(float)
