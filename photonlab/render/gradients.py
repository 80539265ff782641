"""Irradiance gradients (Ward and Heckbert 1992), from the gather rays a record already cast.

A cache record at x_i with normal n_i extrapolates its irradiance to a nearby point x with
normal n to first order,

    E_i(x, n) = E_i + (n_i × n) · ∇_r E_i + (x − x_i) · ∇_t E_i,

so that fewer records give less error. Both gradients come for free from the gather rays
of the record, stratified in M × N cells: M rings ``sin² θ ∈ [j/M, (j+1)/M)`` by N wedges
``φ ∈ [2πk/N, 2π(k+1)/N)`` (the cosine warp's two uniform numbers, one stratum each).

*Rotation.* Tilting the normal changes every ray's cosine. With ``v_k = n × u_k``
perpendicular to the direction ``u_k`` of wedge k's centre in the tangent plane,

    ∇_r E = (π / MN) Σ_k v_k Σ_j ⟨tan θ⟩_j · L_jk,

where ``⟨tan θ⟩_j = M [F(u) ]_{j/M}^{(j+1)/M}``, ``F(u) = asin √u − √(u (1 − u))``, is the mean
of tan θ over ring j in the cosine-weighted measure (``u = sin² θ`` is uniform there):
the ring centre's tan θ would read the outermost ring, where tan θ grows fastest, low.

*Translation.* Moving the point moves the cell boundaries across the scene. A ring
boundary at θ_j− moves by about ``δ / r`` of the nearer of the two cells' hit distances
r, a wedge boundary at φ_k− likewise; the light between neighbouring cells changes by
their difference. Ward and Heckbert's estimate is

    ∇_t E = Σ_k [ u_k (2π/N) Σ_{j≥1} sin θ_j− cos² θ_j− / min(r_j,k, r_j−1,k) · (L_j,k − L_j−1,k)
                + v_k− Σ_j (sin θ_j+ − sin θ_j−) / min(r_j,k, r_j,k−1) · (L_j,k − L_j,k−1) ],

with ``θ_j− = asin √(j/M)``, ``θ_j+ = asin √((j+1)/M)`` and ``v_k−`` perpendicular to the
wedge boundary at ``φ_k− = 2πk/N``.
"""

import numpy as np

from ..stages.sampling import orthonormal_basis


def irradiance_gradients(radiance, distance, normal, strata):
    """Rotational and translational irradiance gradients of gather rays.

    Parameters
    ----------
    radiance : ndarray of shape (m, S, 3)
        Radiance brought back by each gather ray; the first ``strata²`` rays of each point
        are the stratified ones, ray ``q`` in ring ``q % strata`` and wedge ``q // strata``
        (the layout of :func:`~photonlab.render.direct.stratified_square`).
    distance : ndarray of shape (m, S)
        Distance to each ray's first hit (``inf`` for a miss).
    normal : ndarray of shape (m, 3)
        The points' normals, with the frame :func:`~photonlab.stages.sampling.to_world` uses.
    strata : int
        M = N, the cells per axis.

    Returns
    -------
    grad_r, grad_t : ndarray of shape (m, 3, 3)
        ``[point, axis, channel]``: dE/d(rotation) and dE/dx per RGB channel.
    """
    m = len(normal)
    s = strata
    if s < 2:
        z = np.zeros((m, 3, 3))
        return z, z.copy()
    L = radiance[:, : s * s].reshape(m, s, s, 3)  # [point, wedge k, ring j, channel]
    r = distance[:, : s * s].reshape(m, s, s)
    t, b = orthonormal_basis(normal)
    j = np.arange(s)
    k = np.arange(s)
    # Ring and wedge centres and boundaries.
    u = np.arange(s + 1) / s
    ring_f = np.arcsin(np.sqrt(u)) - np.sqrt(u * (1.0 - u))
    tan_c = s * np.diff(ring_f)
    sin_lo = np.sqrt(j / s)
    sin_hi = np.sqrt((j + 1) / s)
    cos2_lo = 1.0 - j / s
    phi_c = 2.0 * np.pi * (k + 0.5) / s
    phi_lo = 2.0 * np.pi * k / s

    def tangent(phi):
        # (m, s, 3): the unit vector at angle phi in each point's tangent plane.
        return np.cos(phi)[None, :, None] * t[:, None, :] + np.sin(phi)[None, :, None] * b[:, None, :]

    u_c = tangent(phi_c)
    v_c = tangent(phi_c + np.pi / 2)
    v_lo = tangent(phi_lo + np.pi / 2)

    grad_r = (np.pi / (s * s)) * np.einsum("mkd,mkc->mdc", v_c, np.einsum("j,mkjc->mkc", tan_c, L))

    with np.errstate(divide="ignore", invalid="ignore"):
        # Ring boundaries j = 1 .. M−1 inside each wedge.
        r_ring = np.minimum(r[:, :, 1:], r[:, :, :-1])
        w_ring = np.where(np.isfinite(r_ring), (sin_lo[1:] * cos2_lo[1:])[None, None, :] / r_ring, 0.0)
        ring = np.einsum("mkj,mkjc->mkc", w_ring, L[:, :, 1:] - L[:, :, :-1]) * (2.0 * np.pi / s)
        # Wedge boundaries k− between wedge k−1 and k (wrapping around), every ring.
        L_prev = np.roll(L, 1, axis=1)
        r_wedge = np.minimum(r, np.roll(r, 1, axis=1))
        w_wedge = np.where(np.isfinite(r_wedge), (sin_hi - sin_lo)[None, None, :] / r_wedge, 0.0)
        wedge = np.einsum("mkj,mkjc->mkc", w_wedge, L - L_prev)
    grad_t = np.einsum("mkd,mkc->mdc", u_c, ring) + np.einsum("mkd,mkc->mdc", v_lo, wedge)
    return grad_r, grad_t
