"""Statistical tests for sampling code, in the style of Mitsuba's chi-square test.

A sampler is tested by what it produces: bin many samples, integrate the claimed density
over the same bins, and compare the two histograms with Pearson's chi-square test. Bins
whose expected count is small are pooled (the chi-square distribution is a poor
approximation there), and when many tests run together each is held to a Šidák-corrected
level so that the chance of *any* false failure stays at ``alpha``.

The functions take plain callables and arrays, so the project's tests and the autograder
use the same code.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def sidak(alpha, n_tests):
    """Per-test significance level so that ``n_tests`` independent tests together reject a
    true hypothesis with probability ``alpha``: ``1 − (1 − α)^(1/n)``."""
    return 1.0 - (1.0 - alpha) ** (1.0 / n_tests)


@dataclass
class ChiSquareResult:
    statistic: float
    dof: int
    p_value: float
    pooled_bins: int

    def passed(self, level):
        return self.p_value >= level


def chi_square(observed, expected, min_expected=5.0):
    """Pearson's chi-square test of observed against expected bin counts.

    Bins with an expected count below ``min_expected`` are pooled, in ascending order of
    expectation, into merged bins until each merged bin reaches it. A bin with a positive
    count but zero expectation fails the test outright (p = 0): the sampler produced
    something the density says is impossible.

    Parameters
    ----------
    observed, expected : ndarray
        Counts, any shape (flattened). ``expected`` should sum to ``observed.sum()``.
    min_expected : float

    Returns
    -------
    ChiSquareResult
    """
    from scipy.stats import chi2

    obs = np.asarray(observed, dtype=float).ravel()
    exp = np.asarray(expected, dtype=float).ravel()
    if ((exp <= 0) & (obs > 0)).any():
        return ChiSquareResult(np.inf, 0, 0.0, 0)
    order = np.argsort(exp)
    obs, exp = obs[order], exp[order]
    small = exp < min_expected
    pooled_o, pooled_e, acc_o, acc_e, n_pooled = [], [], 0.0, 0.0, 0
    for o, e in zip(obs[small], exp[small]):
        acc_o, acc_e = acc_o + o, acc_e + e
        n_pooled += 1
        if acc_e >= min_expected:
            pooled_o.append(acc_o)
            pooled_e.append(acc_e)
            acc_o = acc_e = 0.0
    if acc_e > 0:
        if pooled_e:
            pooled_o[-1] += acc_o
            pooled_e[-1] += acc_e
        else:
            pooled_o.append(acc_o)
            pooled_e.append(acc_e)
    o = np.concatenate([obs[~small], pooled_o])
    e = np.concatenate([exp[~small], pooled_e])
    keep = e > 0
    o, e = o[keep], e[keep]
    stat = float(((o - e) ** 2 / e).sum())
    dof = len(e) - 1
    if dof < 1:
        return ChiSquareResult(stat, 0, 1.0, n_pooled)
    return ChiSquareResult(stat, dof, float(chi2.sf(stat, dof)), n_pooled)


def sphere_bins(directions, n_theta=20, n_phi=40, axis=None, cos_range=(-1.0, 1.0)):
    """Histogram unit directions over (cos θ, φ) bins of equal solid angle.

    Parameters
    ----------
    directions : ndarray of shape (N, 3)
    n_theta, n_phi : int
        Bins in ``cos θ`` over ``cos_range`` and in φ over [0, 2π).
    axis : ndarray of shape (3,), optional
        The pole; +z by default.
    cos_range : (float, float)
        The range of ``cos θ`` binned; align it with a density's edges (a cone's
        ``cos θ_max``) so no bin straddles a jump. Samples outside fall in no bin.

    Returns
    -------
    ndarray of shape (n_theta, n_phi)
    """
    d = np.asarray(directions, dtype=float)
    if axis is not None:
        from .stages.sampling import orthonormal_basis

        a = np.asarray(axis, dtype=float)
        a = a / np.linalg.norm(a)
        t, b = orthonormal_basis(a[None])
        d = np.stack([d @ t[0], d @ b[0], d @ a], axis=1)
    cos_t = np.clip(d[:, 2], -1, 1)
    phi = np.mod(np.arctan2(d[:, 1], d[:, 0]), 2 * np.pi)
    h, _, _ = np.histogram2d(cos_t, phi, bins=(n_theta, n_phi), range=(cos_range, (0, 2 * np.pi)))
    return h


def expected_sphere_bins(pdf, n_samples, n_theta=20, n_phi=40, resolution=8, cos_range=(-1.0, 1.0)):
    """Expected counts per :func:`sphere_bins` bin for a density over solid angle.

    The density is integrated over each bin with a ``resolution × resolution`` midpoint rule
    in ``(cos θ, φ)``, where the solid-angle measure is ``d(cos θ) dφ``.

    Parameters
    ----------
    pdf : callable
        ``pdf(directions (K, 3)) -> (K,)`` density over solid angle, about +z.
    n_samples : int
    n_theta, n_phi, resolution : int
    cos_range : (float, float)
        As for :func:`sphere_bins`.

    Returns
    -------
    ndarray of shape (n_theta, n_phi)
    """
    nz, nphi = n_theta * resolution, n_phi * resolution
    lo, hi = cos_range
    z = lo + (np.arange(nz) + 0.5) * ((hi - lo) / nz)
    phi = (np.arange(nphi) + 0.5) * (2 * np.pi / nphi)
    zz, pp = np.meshgrid(z, phi, indexing="ij")
    s = np.sqrt(np.maximum(0, 1 - zz**2))
    dirs = np.stack([s * np.cos(pp), s * np.sin(pp), zz], axis=-1).reshape(-1, 3)
    cell = ((hi - lo) / nz) * (2 * np.pi / nphi)
    vals = np.asarray(pdf(dirs), dtype=float).reshape(nz, nphi) * cell
    return n_samples * vals.reshape(n_theta, resolution, n_phi, resolution).sum(axis=(1, 3))
