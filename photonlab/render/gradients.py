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

The distance of a boundary is where the nearer of its two cells' hits lies, but not that
hit's own distance: a surface seen at a slant is farther along the boundary than at the
cell's ray (the top edge of a wall seen from the floor lies beyond where the cell's ray meets
the wall), and the nearer-hit distance then overstates the gradient, by 30 % and more beside
a wall. Here it is the distance along the boundary's direction to the plane of the nearer
hit, ``r · (ω·n_h) / (ω_b·n_h)`` (held within 1/4 .. 4 times r), which is exact for planar
surfaces.
"""

import numpy as np

from ..stages.sampling import orthonormal_basis


def irradiance_gradients(radiance, distance, normal, strata, direction=None, hit_normal=None):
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
    direction, hit_normal : ndarray of shape (m, S, 3), optional
        The rays and the geometric normals of their first hits. With them the distance of
        a cell boundary is the distance, along the boundary's own direction, to the plane
        of the nearer cell's hit, instead of that hit's distance (see below).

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

    if direction is not None:
        d = direction[:, : s * s].reshape(m, s, s, 3)
        hn = hit_normal[:, : s * s].reshape(m, s, s, 3)
        cos_t = np.einsum("mkjd,md->mkj", d, normal)
        phi = np.arctan2(np.einsum("mkjd,md->mkj", d, b), np.einsum("mkjd,md->mkj", d, t))
        theta = np.arccos(np.clip(cos_t, -1.0, 1.0))

    def boundary_distance(r_a, r_b, near_dir, near_n, theta_b, phi_b):
        """Distance to the nearer cell's hit plane along the boundary direction (θ_b, φ_b)."""
        r_near = np.minimum(r_a, r_b)
        if direction is None:
            return r_near
        w = (np.sin(theta_b)[..., None] * (np.cos(phi_b)[..., None] * t[:, None, None, :]
                                             + np.sin(phi_b)[..., None] * b[:, None, None, :])
             + np.cos(theta_b)[..., None] * normal[:, None, None, :])
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.einsum("mkjd,mkjd->mkj", near_dir, near_n) / np.einsum("mkjd,mkjd->mkj", w, near_n)
        ratio = np.where(np.isfinite(ratio) & (ratio > 0), np.clip(ratio, 0.25, 4.0), 1.0)
        return r_near * ratio

    with np.errstate(divide="ignore", invalid="ignore"):
        # Ring boundaries j = 1 .. M−1 inside each wedge.
        if direction is None:
            r_ring = np.minimum(r[:, :, 1:], r[:, :, :-1])
        else:
            a_near = r[:, :, 1:] <= r[:, :, :-1]
            nd = np.where(a_near[..., None], d[:, :, 1:], d[:, :, :-1])
            nn = np.where(a_near[..., None], hn[:, :, 1:], hn[:, :, :-1])
            nphi = np.where(a_near, phi[:, :, 1:], phi[:, :, :-1])
            r_ring = boundary_distance(r[:, :, 1:], r[:, :, :-1], nd, nn,
                                       np.broadcast_to(np.arcsin(sin_lo[1:]), nphi.shape), nphi)
        w_ring = np.where(np.isfinite(r_ring), (sin_lo[1:] * cos2_lo[1:])[None, None, :] / r_ring, 0.0)
        ring = np.einsum("mkj,mkjc->mkc", w_ring, L[:, :, 1:] - L[:, :, :-1]) * (2.0 * np.pi / s)
        # Wedge boundaries k− between wedge k−1 and k (wrapping around), every ring.
        L_prev = np.roll(L, 1, axis=1)
        if direction is None:
            r_wedge = np.minimum(r, np.roll(r, 1, axis=1))
        else:
            r_prev = np.roll(r, 1, axis=1)
            a_near = r <= r_prev
            nd = np.where(a_near[..., None], d, np.roll(d, 1, axis=1))
            nn = np.where(a_near[..., None], hn, np.roll(hn, 1, axis=1))
            ntheta = np.where(a_near, theta, np.roll(theta, 1, axis=1))
            r_wedge = boundary_distance(r, r_prev, nd, nn, ntheta,
                                        np.broadcast_to(phi_lo[None, :, None], ntheta.shape))
        w_wedge = np.where(np.isfinite(r_wedge), (sin_hi - sin_lo)[None, None, :] / r_wedge, 0.0)
        wedge = np.einsum("mkj,mkjc->mkc", w_wedge, L - L_prev)
    grad_t = np.einsum("mkd,mkc->mdc", u_c, ring) + np.einsum("mkd,mkc->mdc", v_lo, wedge)
    return grad_r, grad_t
