"""Statistical comparisons for judges, each returning a p-value, and the diagnoses that
turn a rejection into feedback.

The tests are the project's own (:mod:`photonlab.stats`: Pearson's chi-square with pooled
low-count bins) plus a few more for the grader: a two-sample (homogeneity) chi-square against
stored reference counts, a chi-square for Bernoulli trials of varying probability, and
z-tests of means. Bins are pooled to at least :data:`MIN_EXPECTED` expected counts, more
than the usual 5, because the lesson levels are far in the tail (~1e-4) where the
chi-square approximation needs larger counts to hold.
"""

from __future__ import annotations

import numpy as np

from ..stats import chi_square, expected_sphere_bins, sphere_bins

MIN_EXPECTED = 20.0


def _local(directions, axis):
    """Directions in a frame whose z is ``axis``."""
    from ..stages.sampling import orthonormal_basis

    a = np.asarray(axis, dtype=float)
    a = a / np.linalg.norm(a)
    t, b = orthonormal_basis(a[None])
    d = np.asarray(directions, dtype=float)
    return np.stack([d @ t[0], d @ b[0], d @ a], axis=1)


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


def _expected(pdf, n, n_theta, n_phi, resolution, cos_range):
    if isinstance(pdf, CosCDF):
        edges = np.linspace(cos_range[0], cos_range[1], n_theta + 1)
        band = np.diff(np.asarray(pdf.cdf(edges), dtype=float))
        return n * np.repeat(band[:, None] / n_phi, n_phi, axis=1)
    return expected_sphere_bins(pdf, n, n_theta, n_phi, resolution, cos_range)


def direction_pvalue(directions, pdf, axis=(0.0, 0.0, 1.0), n_theta=16, n_phi=32, cos_range=(-1.0, 1.0),
                     resolution=8):
    """Chi-square p-value of unit directions against a density over solid angle.

    Directions are binned in (cos θ, φ) about ``axis`` over ``cos_range``; directions
    outside it form one more bin whose expectation is what the density leaves outside.

    Parameters
    ----------
    directions : ndarray of shape (N, 3)
    pdf : callable or CosCDF
        ``pdf(local directions (K, 3)) -> (K,)``, in the frame whose z is ``axis``.
    axis : array_like of shape (3,)
    n_theta, n_phi, resolution : int
    cos_range : (float, float)

    Returns
    -------
    float
    """
    local = _local(directions, axis)
    n = len(local)
    observed = sphere_bins(local, n_theta, n_phi, cos_range=cos_range)
    expected = _expected(pdf, n, n_theta, n_phi, resolution, cos_range)
    outside_o = n - observed.sum()
    outside_e = max(n - expected.sum(), 0.0)
    if tuple(cos_range) != (-1.0, 1.0) or outside_o:
        observed = np.append(observed.ravel(), outside_o)
        expected = np.append(expected.ravel(), outside_e)
    return chi_square(observed, expected, MIN_EXPECTED).p_value


def closest(directions, candidates, axis=(0.0, 0.0, 1.0), threshold=1e-6, **bins):
    """The message of the candidate density that fits the directions, or None.

    A diagnosis, not a test: a wrong implementation that matches a known mistake's density
    (p above ``threshold``) gets that mistake's feedback.

    Parameters
    ----------
    directions : ndarray of shape (N, 3)
    candidates : list of (str, callable)
        ``(feedback, pdf)`` pairs.
    """
    best, best_p = None, threshold
    for message, pdf in candidates:
        p = direction_pvalue(directions, pdf, axis, **bins)
        if p > best_p:
            best, best_p = message, p
    return best


def describe_cos_theta(directions, pdf, axis=(0.0, 0.0, 1.0), what="the axis", n_bands=8):
    """Where the distribution of cos θ about ``axis`` differs most from the density's.

    Returns
    -------
    str
        For example ``"31% of them have cos θ > 0.75 (angle under 41° to the normal), 19%
        are expected"``.
    """
    local = _local(directions, axis)
    edges = np.linspace(-1, 1, 2 * n_bands + 1)
    obs, _ = np.histogram(np.clip(local[:, 2], -1, 1), bins=edges)
    obs = obs / max(len(local), 1)
    exp = _expected(pdf, 1, 2 * n_bands, 8, 8, (-1.0, 1.0)).sum(axis=1)
    i = int(np.argmax(np.abs(obs - exp)))
    lo, hi = edges[i], edges[i + 1]
    angles = np.degrees(np.arccos([hi, lo]))
    return (f"{100 * obs[i]:.1f}% of them have {lo:.3g} < cos θ < {hi:.3g} (angles {angles[0]:.0f}° to "
            f"{angles[1]:.0f}° from {what}) where {100 * exp[i]:.1f}% are expected")


def pool(expected, min_expected=MIN_EXPECTED):
    """Group bins so that every group expects at least ``min_expected``, as
    :func:`photonlab.stats.chi_square` pools: small bins in ascending order of expectation
    until a group is large enough; a remainder joins the last group formed (or, if none
    was, the smallest large bin).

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


def homogeneity_pvalue(counts, reference, min_expected=MIN_EXPECTED):
    """Two-sample chi-square: are ``counts`` drawn from the distribution of ``reference``?

    The reference counts come from the reference implementation with many more samples;
    this test accounts for their own noise (the 2 × K contingency table of the two
    samples), so a stored reference does not make correct students fail more often.

    Parameters
    ----------
    counts, reference : ndarray of shape (K,)

    Returns
    -------
    float
    """
    from scipy.stats import chi2

    a = np.asarray(counts, dtype=float).ravel()
    b = np.asarray(reference, dtype=float).ravel()
    na, nb = a.sum(), b.sum()
    if na == 0:
        return 0.0
    total = a + b
    exp_a = total * na / (na + nb)
    groups = pool(np.minimum(exp_a, total * nb / (na + nb)), min_expected)
    a = np.bincount(groups, weights=a)
    b = np.bincount(groups, weights=b)
    keep = (a + b) > 0
    a, b = a[keep], b[keep]
    if len(a) < 2:
        return 1.0
    total = a + b
    ea, eb = total * na / (na + nb), total * nb / (na + nb)
    stat = float((((a - ea) ** 2) / ea).sum() + (((b - eb) ** 2) / eb).sum())
    return float(chi2.sf(stat, len(a) - 1))


def multinomial_pvalue(counts, probabilities, min_expected=MIN_EXPECTED):
    """Chi-square p-value of counts against known probabilities (summing to one)."""
    counts = np.asarray(counts, dtype=float)
    return chi_square(counts, counts.sum() * np.asarray(probabilities, dtype=float), min_expected).p_value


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


def percent(x):
    return f"{100 * x:.1f}%"


def describe_voxels(counts, reference, scene, what="photons"):
    """Where a student's voxel counts differ most from the reference's, in words.

    Parameters
    ----------
    counts, reference : ndarray of shape (VOXELS³ + 1,)
        Counts per voxel of :func:`photonlab.grading.scenes.voxel`; the last bin is "none"
        (missed the scene, or stored nothing).
    scene : Scene
    """
    from .scenes import VOXELS

    a = np.asarray(counts, dtype=float)
    b = np.asarray(reference, dtype=float)
    pa, pb = a / max(a.sum(), 1), b / max(b.sum(), 1)
    # The largest deviation in units of its standard error.
    se = np.sqrt(np.maximum(pb, 1e-12) / max(a.sum(), 1))
    i = int(np.argmax(np.abs(pa - pb) / se))
    if i == VOXELS**3:
        where = "with no hit (they escaped the scene or stored nothing)"
    else:
        lo, hi = scene.bounds
        cell = np.array([i // VOXELS**2, (i // VOXELS) % VOXELS, i % VOXELS])
        center = lo + (cell + 0.5) * (hi - lo) / VOXELS
        layer = {0: "near the floor", VOXELS - 1: "near the ceiling"}.get(int(cell[1]), "at mid height")
        where = (f"in the cell around ({center[0]:.0f}, {center[1]:.0f}, {center[2]:.0f}), {layer}")
    return f"{percent(pa[i])} of your {what} are {where}, where the reference has {percent(pb[i])}"


def azimuth_hint(directions, cos_cdf, axis=(0.0, 0.0, 1.0), what="the normal", threshold=1e-6, bins=16):
    """Feedback for directions whose polar angle is right but whose azimuth is not, or None.

    A wrong azimuth (φ = π·v, or φ from the same number as θ) leaves the distribution of
    cos θ intact: it must not be reported as "not cosine-weighted". The two marginals are
    tested apart (at the diagnosis ``threshold``, not at the lesson's level).

    Parameters
    ----------
    directions : ndarray of shape (N, 3)
    cos_cdf : CosCDF
        The expected distribution of cos θ about ``axis``.
    axis : array_like of shape (3,)
    what : str
        The axis's name in the feedback.

    Returns
    -------
    str or None
    """
    local = _local(directions, axis)
    n = len(local)
    if n < 50 * bins:
        return None
    edges = np.linspace(-1, 1, bins + 1)
    cos_counts, _ = np.histogram(np.clip(local[:, 2], -1, 1), bins=edges)
    p_cos = multinomial_pvalue(cos_counts, np.diff(np.asarray(cos_cdf.cdf(edges), dtype=float)))
    phi = np.arctan2(local[:, 1], local[:, 0])
    phi_counts = np.bincount(np.clip(((phi + np.pi) / (2 * np.pi) * bins).astype(int), 0, bins - 1), minlength=bins)
    p_phi = multinomial_pvalue(phi_counts, np.full(bins, 1 / bins))
    if not (p_cos > threshold and p_phi < threshold):
        # The azimuth may also be right on its own but tied to θ (φ and θ from one number).
        tied = abs(np.corrcoef(local[:, 2], np.cos(phi))[0, 1]) + abs(np.corrcoef(local[:, 2], np.sin(phi))[0, 1])
        if p_cos > threshold and p_phi > threshold and tied > 0.2:
            return (f"cos θ about {what} and the azimuth φ each have the right distribution, but they are not "
                    "independent: draw φ = 2π·v and θ from two different random numbers u and v")
        return None
    i = int(np.argmax(np.abs(phi_counts - n / bins)))
    lo, hi = np.degrees(-np.pi + 2 * np.pi * i / bins), np.degrees(-np.pi + 2 * np.pi * (i + 1) / bins)
    empty = int((phi_counts < 0.05 * n / bins).sum())
    more = f"; {empty} of {bins} equal sectors are (almost) empty" if empty else ""
    return (f"the angle to {what} is right (cos θ has the expected distribution), but the azimuth φ about it is "
            f"not uniform in [0, 2π): {percent(phi_counts[i] / n)} of the directions have φ between {lo:.0f}° and "
            f"{hi:.0f}° where {percent(1 / bins)} are expected{more}. Use φ = 2π·v with v uniform in [0, 1)")
