"""Checks of the photon map's inputs, and the one squared distance every search uses.

Shared by :mod:`.jensen_kdtree` (the tree to read), :mod:`.kdtree` (the fast batched
search) and :mod:`.photon_map`, so that bad input gets the same clear message everywhere
and every search measures distance with the same floating-point operations.
"""

import numbers

import numpy as np


def _as_points(name, array):
    """Return ``array`` as a finite float64 array of shape (n, 3).

    Parameters
    ----------
    name : str
        Name used in error messages, e.g. ``"points"``.
    array : array_like, shape (n, 3)
        Input coordinates.

    Returns
    -------
    ndarray of float64, shape (n, 3)

    Raises
    ------
    ValueError
        If the shape is not (n, 3) or any value is NaN or infinite.
    """
    try:
        out = np.asarray(array, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(
            f"{name} must be a numeric array of shape (n, 3); "
            f"could not convert it to float64 ({exc})."
        ) from None
    if out.ndim != 2 or out.shape[1] != 3:
        hint = ""
        if out.shape == (3,):
            hint = f" For a single point use {name}[None, :] or {name}.reshape(1, 3)."
        raise ValueError(
            f"{name} must have shape (n, 3) with one row (x, y, z) per point, "
            f"but got shape {out.shape}.{hint}"
        )
    if not np.all(np.isfinite(out)):
        bad = np.flatnonzero(~np.all(np.isfinite(out), axis=1))
        raise ValueError(
            f"{name} must contain only finite numbers, but {bad.size} row(s) "
            f"contain NaN or inf (first bad row: {bad[0]}). Remove or fix "
            f"those rows before building/querying the photon map."
        )
    return out


def _check_k(k):
    """Return ``k`` as a Python int, or raise ValueError if it is not >= 1."""
    if isinstance(k, (bool, np.bool_)) or not isinstance(k, numbers.Integral):
        raise ValueError(
            f"k (number of neighbours) must be a positive integer, "
            f"but got {k!r} of type {type(k).__name__}."
        )
    if k < 1:
        raise ValueError(
            f"k (number of neighbours) must be at least 1, but got {k}."
        )
    return int(k)


def _check_radius(max_radius):
    """Return ``max_radius`` as a float, or raise ValueError if invalid."""
    try:
        r = float(max_radius)
    except (TypeError, ValueError):
        raise ValueError(
            f"max_radius must be a real number (use numpy.inf for no limit), "
            f"but got {max_radius!r}."
        ) from None
    if np.isnan(r):
        raise ValueError(
            "max_radius is NaN; pass a non-negative number, or numpy.inf "
            "for no limit."
        )
    if r < 0:
        raise ValueError(
            f"max_radius must be >= 0 (it is a distance), but got {r}. "
            f"Pass numpy.inf for no limit."
        )
    return r


def _squared_distance(a, b):
    """Squared Euclidean distance along the last axis.

    Written out term by term so that *every* code path in this package
    (kd-tree, cKDTree wrapper, tests) produces bit-identical numbers for the
    same pair of points; that makes ties and radius cut-offs behave the same
    everywhere.

    Parameters
    ----------
    a, b : ndarray, shape (..., 3)
        Broadcast against each other.

    Returns
    -------
    ndarray, shape (...)
    """
    d = a - b
    x, y, z = d[..., 0], d[..., 1], d[..., 2]
    return x * x + y * y + z * z
