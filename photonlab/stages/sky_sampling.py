"""Directions drawn where the sky is bright: a tabulated density for a sky of varying radiance.

A clear sky in the evening is many times brighter near the low sun than overhead or away
from it (Preetham's model, :mod:`photonlab.scenes.procedural.sky`). Cosine-weighted shadow
rays see that bright patch only now and then, and the sky's irradiance at a point comes
out grainy; rays drawn with a density that follows the sky's luminance find it every time
(pbrt's infinite area light, section 12.6).

The upper hemisphere is cut into ``n_u × n_φ`` cells of equal solid angle, rows of equal
``u = cos θ`` (θ from the zenith) and columns of equal azimuth ``φ``; a cell's probability
is proportional to the sky's luminance at its centre, so the density over solid angle is

    p(ω) = w_ij / (Σ w · ΔΩ),      ΔΩ = (1 / n_u) · (2π / n_φ)

in the cell ``ij`` that ω falls in. A direction is drawn by inverting the marginal CDF of
the rows with ``u`` and then the conditional CDF of the chosen row's columns with ``v``,
uniformly inside the cell: stratified ``(u, v)`` stay stratified.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .color import LUMINANCE



@dataclass(frozen=True, eq=False)
class SkyTable:
    """A piecewise-constant density over the upper hemisphere (:func:`tabulate_sky`).

    Attributes
    ----------
    up, east, north : ndarray of shape (3,)
        The zenith and two horizontal axes (``φ`` runs from ``east`` towards ``north``).
    cell_pdf : ndarray of shape (n_u, n_phi)
        Density over solid angle in each cell.
    row_cdf : ndarray of shape (n_u + 1,)
        Cumulative probability of the rows (``u = cos θ`` from 0 at the horizon to 1).
    col_cdf : ndarray of shape (n_u, n_phi + 1)
        Cumulative probability of the columns within each row.
    """

    up: np.ndarray
    east: np.ndarray
    north: np.ndarray
    cell_pdf: np.ndarray
    row_cdf: np.ndarray
    col_cdf: np.ndarray


def _frame(up):
    up = np.asarray(up, dtype=float) / np.linalg.norm(up)
    east = np.cross(up, [1.0, 0.0, 0.0] if abs(up[0]) < 0.9 else [0.0, 0.0, 1.0])
    east /= np.linalg.norm(east)
    return up, east, np.cross(up, east)


def _directions(frame, cos_t, phi):
    up, east, north = frame
    sin_t = np.sqrt(np.maximum(1.0 - cos_t ** 2, 0.0))
    return ((sin_t * np.cos(phi))[:, None] * east + (sin_t * np.sin(phi))[:, None] * north
            + cos_t[:, None] * up)


def tabulate_sky(radiance, up, n_u=32, n_phi=128, floor=0.05):
    """The table of a sky: cell probabilities proportional to its luminance.

    Parameters
    ----------
    radiance : callable
        ``radiance(directions (N, 3)) -> RGB (N, 3)`` for directions above the horizon.
    up : array_like of shape (3,)
        The zenith.
    n_u, n_phi : int
        Rows (in ``cos θ``) and columns (in azimuth).
    floor : float
        Every cell weighs at least this fraction of the mean, so that the density is
        nowhere zero over the hemisphere (a shadow ray may still be drawn anywhere).

    Returns
    -------
    SkyTable
    """
    frame = _frame(up)
    cu = (np.arange(n_u) + 0.5) / n_u
    cp = (np.arange(n_phi) + 0.5) / n_phi * 2 * np.pi
    uu, pp = np.meshgrid(cu, cp, indexing="ij")
    lum = np.asarray(radiance(_directions(frame, uu.ravel(), pp.ravel())), dtype=float) @ LUMINANCE
    w = lum.reshape(n_u, n_phi)
    w = np.maximum(w, floor * max(w.mean(), 1e-300))
    p = w / w.sum()
    d_omega = (1.0 / n_u) * (2 * np.pi / n_phi)
    rows = p.sum(axis=1)
    row_cdf = np.concatenate([[0.0], np.cumsum(rows)])
    row_cdf /= row_cdf[-1]
    col_cdf = np.concatenate([np.zeros((n_u, 1)), np.cumsum(p, axis=1)], axis=1)
    col_cdf /= col_cdf[:, -1:]
    return SkyTable(*frame, p / d_omega, row_cdf, col_cdf)


def sky_table_sample(table, u, v):
    """Directions drawn with the table's density.

    Parameters
    ----------
    table : SkyTable
    u, v : ndarray of shape (N,)
        Uniform numbers in [0, 1): ``u`` picks the row, ``v`` the column.

    Returns
    -------
    direction : ndarray of shape (N, 3)
        Unit directions above the horizon.
    pdf : ndarray of shape (N,)
        Their density over solid angle.
    """
    n_u, n_phi = table.cell_pdf.shape
    i = np.clip(np.searchsorted(table.row_cdf, u, side="right") - 1, 0, n_u - 1)
    lo, hi = table.row_cdf[i], table.row_cdf[i + 1]
    s = np.clip((u - lo) / np.maximum(hi - lo, 1e-300), 0.0, 1.0)
    # The rows' CDFs shifted by the row index make one increasing sequence: one search.
    flat = (table.col_cdf + np.arange(n_u)[:, None]).ravel()
    k = np.searchsorted(flat, i + v, side="right") - 1
    j = np.clip(k - i * (n_phi + 1), 0, n_phi - 1)
    lo, hi = table.col_cdf[i, j], table.col_cdf[i, j + 1]
    t = np.clip((v - lo) / np.maximum(hi - lo, 1e-300), 0.0, 1.0)
    cos_t = (i + s) / n_u
    phi = (j + t) / n_phi * 2 * np.pi
    return _directions((table.up, table.east, table.north), cos_t, phi), table.cell_pdf[i, j]


def sky_table_pdf(table, direction):
    """Density over solid angle of :func:`sky_table_sample` at ``direction`` (N, 3) (unit);
    zero below the horizon."""
    n_u, n_phi = table.cell_pdf.shape
    cos_t = direction @ table.up
    phi = np.arctan2(direction @ table.north, direction @ table.east) % (2 * np.pi)
    i = np.clip((cos_t * n_u).astype(int), 0, n_u - 1)
    j = np.clip((phi / (2 * np.pi) * n_phi).astype(int), 0, n_phi - 1)
    return np.where(cos_t > 0, table.cell_pdf[i, j], 0.0)
