"""Statistical tests for sampling code, in the style of Mitsuba's chi-square test.

A sampler is tested by what it produces: bin many samples, integrate the claimed density
over the same bins, and compare the two histograms with Pearson's chi-square test. Bins
whose expected count is small are pooled (the chi-square distribution is a poor
approximation there), and when many tests run together each is held to a Šidák-corrected
level so that the chance of *any* false failure stays at ``alpha``.

The functions take plain callables and arrays, so the project's tests and the autograder
use the same code: :func:`chi2_direction_test` takes a sampler and its density, as
Mitsuba 3's ``ChiSquareTest`` does, and :func:`chi2_directions` judges directions already
drawn (the grader's, drawn by a student's code in a sandbox). The two-sample, Bernoulli and
mean tests the grader also needs live here too, in one place.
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


def local_frame(directions, axis):
    """Directions in the frame whose z is ``axis`` (tangents of :func:`orthonormal_basis`).

    Parameters
    ----------
    directions : ndarray of shape (N, 3)
    axis : array_like of shape (3,)
        Need not be unit length.

    Returns
    -------
    ndarray of shape (N, 3)
    """
    from .stages.sampling import orthonormal_basis

    a = np.asarray(axis, dtype=float)
    a = a / np.linalg.norm(a)
    t, b = orthonormal_basis(a[None])
    d = np.asarray(directions, dtype=float)
    return np.stack([d @ t[0], d @ b[0], d @ a], axis=1)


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
    d = np.asarray(directions, dtype=float) if axis is None else local_frame(directions, axis)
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


class CosCDF:
    """A density of directions given by the CDF of cos θ (uniform in φ).

    For densities with a singularity at a pole (θ drawn uniformly, say), whose bins a
    midpoint rule cannot integrate, the expected counts come from the CDF exactly.

    Parameters
    ----------
    cdf : callable
        ``cdf(z) = P(cos θ ≤ z)`` for z in [-1, 1], vectorised.
    """

    def __init__(self, cdf):
        self.cdf = cdf


def expected_direction_bins(pdf, n_samples, n_theta=16, n_phi=32, resolution=8, cos_range=(-1.0, 1.0)):
    """Expected counts per :func:`sphere_bins` bin for a density or a :class:`CosCDF`.

    A :class:`CosCDF` gives each band of cos θ its probability exactly, shared equally by
    the band's φ bins; a density is integrated by :func:`expected_sphere_bins`.

    Parameters
    ----------
    pdf : callable or CosCDF
    n_samples, n_theta, n_phi, resolution : int
    cos_range : (float, float)

    Returns
    -------
    ndarray of shape (n_theta, n_phi)
    """
    if isinstance(pdf, CosCDF):
        edges = np.linspace(cos_range[0], cos_range[1], n_theta + 1)
        band = np.diff(np.asarray(pdf.cdf(edges), dtype=float))
        return n_samples * np.repeat(band[:, None] / n_phi, n_phi, axis=1)
    return expected_sphere_bins(pdf, n_samples, n_theta, n_phi, resolution, cos_range)


def chi2_directions(directions, pdf, axis=(0.0, 0.0, 1.0), n_theta=16, n_phi=32, cos_range=(-1.0, 1.0),
                    resolution=8, min_expected=5.0):
    """Pearson's chi-square test of unit directions against a density over solid angle.

    The directions are binned in (cos θ, φ) about ``axis`` over ``cos_range`` (bins of equal
    solid angle ``Δ(cos θ) Δφ``); the expected count of a bin is ``N ∫_bin p(ω) dω``.
    Directions outside ``cos_range`` form one more bin, whose expectation is what the
    density leaves outside: a cone's sampler that strays from its cone fails.

    Parameters
    ----------
    directions : ndarray of shape (N, 3)
    pdf : callable or CosCDF
        ``pdf(local directions (K, 3)) -> (K,)``, in the frame whose z is ``axis``.
    axis : array_like of shape (3,)
    n_theta, n_phi, resolution : int
    cos_range : (float, float)
    min_expected : float
        Bins expecting fewer samples are pooled (:func:`chi_square`).

    Returns
    -------
    ChiSquareResult
    """
    local = local_frame(directions, axis)
    n = len(local)
    observed = sphere_bins(local, n_theta, n_phi, cos_range=cos_range)
    expected = expected_direction_bins(pdf, n, n_theta, n_phi, resolution, cos_range)
    outside_o = n - observed.sum()
    outside_e = max(n - expected.sum(), 0.0)
    if tuple(cos_range) != (-1.0, 1.0) or outside_o:
        observed = np.append(observed.ravel(), outside_o)
        expected = np.append(expected.ravel(), outside_e)
    return chi_square(observed, expected, min_expected)


def chi2_direction_test(sample, pdf, n, rng, **bins):
    """Draw ``n`` directions from a sampler and test them against its density.

    The test of a Sample/PDF pair (Mitsuba 3's ``ChiSquareTest``): if ``sample`` draws from
    ``pdf``, the p-value is uniform in [0, 1]; hold it to a :func:`sidak` level when many
    such tests run together.

    Parameters
    ----------
    sample : callable
        ``sample(n, rng) -> directions (n, 3)``.
    pdf : callable or CosCDF
        ``pdf(local directions (K, 3)) -> (K,)``, density over solid angle about ``axis``.
    n : int
    rng : numpy.random.Generator
    **bins
        ``axis``, ``n_theta``, ``n_phi``, ``cos_range``, ``resolution``, ``min_expected`` of
        :func:`chi2_directions`.

    Returns
    -------
    ChiSquareResult
    """
    return chi2_directions(sample(n, rng), pdf, **bins)


# ------------------------------------------------------------- two samples, trials, means

def pool(expected, min_expected=5.0):
    """Group bins so that every group expects at least ``min_expected``: small bins in
    ascending order of expectation (a stable sort) until a group is large enough; a
    remainder joins the last group formed (or, if none was, the smallest large bin).

    Parameters
    ----------
    expected : ndarray of shape (K,)
    min_expected : float

    Returns
    -------
    ndarray of shape (K,) int
        The group of each bin, numbered from 0.
    """
    exp = np.asarray(expected, dtype=float).ravel()
    order = np.argsort(exp, kind="stable")
    n_small = int((exp < min_expected).sum())
    groups = np.empty(len(exp), dtype=int)
    g, acc, members, last = 0, 0.0, [], None
    for i in order[:n_small]:
        members.append(i)
        acc += exp[i]
        if acc >= min_expected:
            groups[members] = g
            last, g, acc, members = g, g + 1, 0.0, []
    large = order[n_small:]
    for i in large:
        groups[i] = g
        g += 1
    if members:
        if last is not None:
            groups[members] = last
        elif len(large):
            groups[members] = groups[large[0]]
        else:
            groups[members] = g
    _, dense = np.unique(groups, return_inverse=True)
    return dense


def homogeneity_chi2(counts, reference, min_expected=5.0):
    """Two-sample chi-square: are ``counts`` drawn from the distribution of ``reference``?

    The reference counts come from a reference sampler with many more samples; the test
    accounts for their own noise (the 2 × K contingency table of the two samples), so a
    stored reference does not make a correct sampler fail more often. Bins are grouped by
    :func:`pool` on the smaller of the two expectations.

    Parameters
    ----------
    counts, reference : ndarray of shape (K,)
    min_expected : float

    Returns
    -------
    ChiSquareResult
        p = 0 for an empty sample, p = 1 when fewer than two groups remain.
    """
    from scipy.stats import chi2

    a = np.asarray(counts, dtype=float).ravel()
    b = np.asarray(reference, dtype=float).ravel()
    na, nb = a.sum(), b.sum()
    if na == 0:
        return ChiSquareResult(np.inf, 0, 0.0, 0)
    total = a + b
    exp_a = total * na / (na + nb)
    groups = pool(np.minimum(exp_a, total * nb / (na + nb)), min_expected)
    pooled = len(groups) - (groups.max() + 1 if len(groups) else 0)
    a = np.bincount(groups, weights=a)
    b = np.bincount(groups, weights=b)
    keep = (a + b) > 0
    a, b = a[keep], b[keep]
    if len(a) < 2:
        return ChiSquareResult(0.0, 0, 1.0, pooled)
    total = a + b
    ea, eb = total * na / (na + nb), total * nb / (na + nb)
    stat = float((((a - ea) ** 2) / ea).sum() + (((b - eb) ** 2) / eb).sum())
    return ChiSquareResult(stat, len(a) - 1, float(chi2.sf(stat, len(a) - 1)), pooled)


def bernoulli_pvalue(outcome, probability, n_bins=10):
    """Do Bernoulli outcomes happen with their probabilities? Chi-square over bins of p.

    Trials are grouped into ``n_bins`` bins of their probability; in each, the number of
    successes is compared with ``Σ p`` in units of ``√(Σ p (1 − p))``. The sum of squares is
    chi-square with one degree of freedom per bin.

    Parameters
    ----------
    outcome : ndarray of shape (N,) bool
    probability : ndarray of shape (N,)

    Returns
    -------
    float
    """
    from scipy.stats import chi2

    p = np.asarray(probability, dtype=float)
    x = np.asarray(outcome, dtype=float)
    edges = np.quantile(p, np.linspace(0, 1, n_bins + 1))
    which = np.clip(np.searchsorted(edges, p, side="right") - 1, 0, n_bins - 1)
    succ = np.bincount(which, weights=x, minlength=n_bins)
    mean = np.bincount(which, weights=p, minlength=n_bins)
    var = np.bincount(which, weights=p * (1 - p), minlength=n_bins)
    # A bin where the outcome is certain can only be right or wrong.
    certain = var <= 0
    if (np.abs(succ[certain] - mean[certain]) > 0.5).any():
        return 0.0
    z2 = ((succ - mean)[~certain] ** 2 / var[~certain]).sum()
    return float(chi2.sf(z2, int((~certain).sum()))) if (~certain).any() else 1.0


def z_pvalue(estimate, expected, standard_error):
    """Two-sided p-value of ``(estimate − expected) / standard_error`` under N(0, 1)."""
    from scipy.stats import norm

    se = float(standard_error)
    diff = float(estimate) - float(expected)
    if not np.isfinite(diff):
        return 0.0
    if se <= 0:
        return 1.0 if diff == 0 else 0.0
    return float(2 * norm.sf(abs(diff) / se))


def mean_pvalue(samples, expected):
    """Two-sided p-value that ``samples`` have mean ``expected`` (z-test, sample variance).

    Parameters
    ----------
    samples : ndarray of shape (N,)
    expected : float
    """
    x = np.asarray(samples, dtype=float)
    if len(x) < 2 or not np.isfinite(x).all():
        return 0.0
    return z_pvalue(x.mean(), expected, x.std(ddof=1) / np.sqrt(len(x)))
