"""Lesson 08 -- irradiance caching: fill in Ward's weight and the interpolation, then
``photonlab check irradiance_caching``."""

import numpy as np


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
    raise NotImplementedError("ward_weight: 1 / (distance / R_i + sqrt(1 - n . n_i))")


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
    raise NotImplementedError("interpolate_irradiance: the weighted mean over the valid records")
