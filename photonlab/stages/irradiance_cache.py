"""Irradiance caching (slide "Irradiance caching", Ward, Rubinstein and Clear 1988): Ward's
weight of a record, and the irradiance interpolated from the records that are valid at a point.

A record i holds a position x_i, a normal n_i, an irradiance E_i and the harmonic mean
distance R_i to the surfaces its gather rays hit. Its weight at a point x with normal n is

    w_i(x, n) = 1 / ( |x − x_i| / R_i + √(1 − n · n_i) ),

and the interpolated irradiance is ``Σ w_i E_i / Σ w_i`` over the records valid at x.

Each point is given its own candidate records, shape ``(m, k, ...)``: the renderer
(:class:`photonlab.render.irradiance_cache.IrradianceCache`) hands every point the k records
nearest to it, found with a kd-tree, and lesson 08 grades both functions on such candidates.
"""

import numpy as np

#: A record more than this fraction of its R_i in front of x (``d_i < −IN_FRONT_SLACK·R_i``)
#: is left out; the slack only absorbs rounding, since on planes and spheres ``d_i`` is 0.
IN_FRONT_SLACK = 1e-6

#: The weight given to a point that lies exactly at a record with the record's normal.
MAX_WEIGHT = 1e12


def ward_weight(point, normal, rec_position, rec_normal, rec_radius):
    """Ward's weight of each point's candidate records.

        w_i(x, n) = 1 / ( |x − x_i| / R_i + √(1 − n · n_i) )

    Clip ``n · n_i`` to [−1, 1] before the square root (round-off can make it 1 + 1e-16).
    A point at a record with the record's normal gets ``inf``.

    Parameters
    ----------
    point, normal : ndarray of shape (m, 3)
        Query points and their unit normals.
    rec_position, rec_normal : ndarray of shape (m, k, 3)
        The positions x_i and unit normals n_i of each point's k candidate records.
    rec_radius : ndarray of shape (m, k)
        Their harmonic mean distances R_i.

    Returns
    -------
    ndarray of shape (m, k)
    """
    dist = np.linalg.norm(point[:, None, :] - rec_position, axis=2)
    cos = np.clip(np.einsum("mj,mkj->mk", normal, rec_normal), -1.0, 1.0)
    with np.errstate(divide="ignore"):
        return 1.0 / (dist / rec_radius + np.sqrt(1.0 - cos))


def interpolate_irradiance(point, normal, rec_position, rec_normal, rec_irradiance, rec_radius, a):
    """Irradiance interpolated from each point's candidate records, and where they cover it.

    A record is **valid** at x when

    - its weight exceeds the error bound's inverse, ``w_i > 1/a``;
    - it is not in front of x: ``d_i = (x − x_i) · (n + n_i) / 2 ≥ −1e-6 R_i`` (a record in
      front sees occluders x may not);
    - it faces the same way, ``n · n_i > 0``.

    Where some record is valid, ``E(x) = Σ w_i E_i / Σ w_i`` over the valid ones and the
    point is covered; elsewhere E = 0 and it is not (the renderer makes a new record there).
    Cap infinite weights (a point exactly at a record) at 1e12, as the renderer does.

    Parameters
    ----------
    point, normal : ndarray of shape (m, 3)
    rec_position, rec_normal : ndarray of shape (m, k, 3)
        Each point's k candidate records: positions x_i and unit normals n_i.
    rec_irradiance : ndarray of shape (m, k, 3)
        Their irradiance E_i (the renderer passes each record's irradiance extrapolated to x
        by its gradients).
    rec_radius : ndarray of shape (m, k)
    a : float
        The allowed error, 0 < a < 1.

    Returns
    -------
    irradiance : ndarray of shape (m, 3)
    covered : ndarray of shape (m,) bool
    """
    w = ward_weight(point, normal, rec_position, rec_normal, rec_radius)
    w = np.where(np.isfinite(w), w, MAX_WEIGHT)
    # The slide's test for a record in front of x, with the mean of the two normals.
    n_mean = 0.5 * (rec_normal + normal[:, None, :])
    in_front = np.einsum("mkj,mkj->mk", point[:, None, :] - rec_position, n_mean)
    cos = np.einsum("mj,mkj->mk", normal, rec_normal)
    valid = (w > 1.0 / a) & (in_front >= -IN_FRONT_SLACK * rec_radius) & (cos > 0)
    w = np.where(valid, w, 0.0)
    total = w.sum(axis=1)
    covered = total > 0
    e = np.einsum("mk,mkj->mj", w, rec_irradiance)
    e[covered] /= total[covered, None]
    return e, covered
