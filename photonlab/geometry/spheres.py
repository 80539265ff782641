"""Ray/sphere intersection on batches of rays."""

import numpy as np


def intersect_spheres(origin, direction, center, radius, t_min=0.0):
    """Closest intersection of each ray with a set of spheres.

    Solves ``|o + t d - c|² = r²`` for each sphere: with ``oc = o - c``, ``a = d·d``,
    ``b = oc·d`` and ``c = |oc|² − r²`` the roots are ``q / a`` and ``c / q`` for
    ``q = −(b + sign(b) √(b² − a c))``. This form never subtracts two nearly equal numbers
    (the textbook ``(−b ± √disc) / a`` does for the root near 0 of a ray leaving the
    surface), so the sign of a small root is right whenever the sign of ``c`` is, that is
    whenever the origin is off the surface by more than the rounding error of ``|oc|²``,
    which :meth:`~photonlab.geometry.SceneGeometry.offset_origin` guarantees. The nearer
    root is used unless it lies behind ``t_min`` (the ray starts inside the sphere, as a
    photon inside a glass ball does), then the farther one.

    Parameters
    ----------
    origin, direction : ndarray of shape (N, 3)
    center : ndarray of shape (S, 3)
    radius : ndarray of shape (S,)
    t_min : float, >= 0
        Only hits with ``t > t_min`` count (0: everything in front of the origin).

    Returns
    -------
    t : ndarray of shape (N,)
        Distance along ``direction`` to the hit, ``inf`` for a miss.
    index : ndarray of shape (N,) int
        Which sphere was hit, ``-1`` for a miss.
    """
    n = len(origin)
    best_t = np.full(n, np.inf)
    best_i = np.full(n, -1, dtype=np.int64)
    a = np.einsum("ij,ij->i", direction, direction)
    # A loop over spheres, not rays: scenes hold a handful of spheres and many rays.
    for s in range(len(radius)):
        oc = origin - center[s]
        b = np.einsum("ij,ij->i", oc, direction)
        c = np.einsum("ij,ij->i", oc, oc) - radius[s] ** 2
        disc = b * b - a * c
        # Most rays miss: the line passes the sphere (disc < 0), or the ray starts outside
        # it and points away (c > 0, b > 0, both roots behind). The roots are solved only
        # for the rest, with the same arithmetic, so the hits are the same bit for bit.
        rows = np.flatnonzero((disc >= 0) & ((c <= 0) | (b <= 0)))
        if len(rows) == 0:
            continue
        b, c, disc = b[rows], c[rows], disc[rows]
        q = -(b + np.copysign(np.sqrt(disc), b))
        with np.errstate(divide="ignore", invalid="ignore"):
            t0, t1 = q / a[rows], c / q
        t_near, t_far = np.minimum(t0, t1), np.maximum(t0, t1)
        t = np.where(t_near > t_min, t_near, t_far)
        closer = (t > t_min) & (t < best_t[rows])
        best_t[rows[closer]] = t[closer]
        best_i[rows[closer]] = s
    return best_t, best_i
