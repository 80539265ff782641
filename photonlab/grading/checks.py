"""The grader's side of the statistics: p-values for judges, and the diagnoses that turn a
rejection into feedback.

The tests themselves are the project's own, in :mod:`photonlab.stats` (Pearson's chi-square
with pooled low-count bins, the chi-square test of directions against a density, the
two-sample, Bernoulli and mean tests), the same code the project's tests use. Here they
are held to the grader's pooling: bins are pooled to at least :data:`MIN_EXPECTED` expected
counts, more than the usual 5, because the lesson levels are far in the tail (~1e-4) where
the chi-square approximation needs larger counts to hold.
"""

from __future__ import annotations

import numpy as np

from .. import stats
# CosCDF and the mean, z and Bernoulli tests are re-exported: the suites take every statistic from here.
from ..stats import CosCDF, bernoulli_pvalue, chi_square, local_frame, mean_pvalue, z_pvalue  # noqa: F401

MIN_EXPECTED = 20.0

#: cos θ/π about the axis: P(cos θ ≤ z) = z² for z ≥ 0 -- exact bins, no quadrature.
COSINE = CosCDF(lambda z: np.clip(z, 0, 1) ** 2)


def cosine_pdf(local):
    """``cos θ / π`` of local directions (N, 3) about their +z: the diffuse density."""
    from ..stages.sampling import cosine_hemisphere_pdf

    return cosine_hemisphere_pdf(local[:, 2])


def direction_pvalue(directions, pdf, axis=(0.0, 0.0, 1.0), n_theta=16, n_phi=32, cos_range=(-1.0, 1.0),
                     resolution=8):
    """Chi-square p-value of unit directions (N, 3) against a density over solid angle,
    about ``axis``: :func:`photonlab.stats.chi2_directions` (same arguments) with bins
    pooled to :data:`MIN_EXPECTED`."""
    return stats.chi2_directions(directions, pdf, axis, n_theta, n_phi, cos_range, resolution,
                                 MIN_EXPECTED).p_value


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


def hemisphere_hint(directions, normal, uniform):
    """Why directions about ``normal`` are not cosine-weighted, or None.

    A diagnosis, not a test: ``uniform`` if they fit directions uniform over the hemisphere
    (p above 1e-6), else a wrong azimuth's feedback (:func:`azimuth_hint`).

    Parameters
    ----------
    directions : ndarray of shape (N, 3)
    normal : array_like of shape (3,)
    uniform : str
        The feedback for uniform directions.
    """
    p = direction_pvalue(directions, lambda v: np.where(v[:, 2] > 0, 1 / (2 * np.pi), 0.0), normal)
    return uniform if p > 1e-6 else azimuth_hint(directions, COSINE, normal)


def known_mistake(value, known, tol):
    """The feedback of the first known mistake that gives about ``value``, or None.

    A diagnosis, not a test: a mean (of estimates, of AO values) within ``tol`` of what a
    known mistake gives gets that mistake's feedback.

    Parameters
    ----------
    value : float
    known : list of (float, str)
        ``(what the mistake gives, feedback)`` pairs.
    tol : float
    """
    for want, message in known:
        if abs(value - want) < tol:
            return message
    return None


def bernoulli_hint(events, candidates, threshold=1e-6):
    """The message of the first candidate probability that the events follow, or None.

    A diagnosis, not a test: a wrong implementation whose events fit a known mistake's
    probabilities (Bernoulli p above ``threshold``) gets that mistake's feedback.

    Parameters
    ----------
    events : ndarray of bool, shape (N,)
    candidates : list of (str, ndarray of shape (N,))
        ``(feedback, probability of each event)`` pairs; probabilities are clipped to [0, 1].
    """
    for message, prob in candidates:
        if bernoulli_pvalue(events, np.clip(prob, 0, 1)) > threshold:
            return message
    return None


def describe_cos_theta(directions, pdf, axis=(0.0, 0.0, 1.0), what="the axis", n_bands=8):
    """Where the distribution of cos θ about ``axis`` differs most from the density's.

    Returns
    -------
    str
        For example ``"31% of them have cos θ > 0.75 (angle under 41° to the normal), 19%
        are expected"``.
    """
    local = local_frame(directions, axis)
    edges = np.linspace(-1, 1, 2 * n_bands + 1)
    obs, _ = np.histogram(np.clip(local[:, 2], -1, 1), bins=edges)
    obs = obs / max(len(local), 1)
    exp = stats.expected_direction_bins(pdf, 1, 2 * n_bands, 8, 8, (-1.0, 1.0)).sum(axis=1)
    i = int(np.argmax(np.abs(obs - exp)))
    lo, hi = edges[i], edges[i + 1]
    angles = np.degrees(np.arccos([hi, lo]))
    return (f"{100 * obs[i]:.1f}% of them have {lo:.3g} < cos θ < {hi:.3g} (angles {angles[0]:.0f}° to "
            f"{angles[1]:.0f}° from {what}) where {100 * exp[i]:.1f}% are expected")


def require_cosine(ctx, directions, normal, mistakes, what, noun="directions", other=None):
    """The judge of directions that must be cosine-weighted about ``normal``.

    Fails (through ``ctx.require``) with the first diagnosis that fits: a known mistake's
    density (``closest``), a wrong azimuth (:func:`azimuth_hint`), ``other()``, and else
    where cos θ is off (:func:`describe_cos_theta`).

    Parameters
    ----------
    ctx : the judge's context
    directions : ndarray of shape (N, 3)
    normal : array_like of shape (3,)
    mistakes : list of (str, callable or CosCDF)
        For :func:`closest`.
    what : str
        The comparison's name for ``ctx.require``.
    noun : str
        What the directions are, in the feedback ("the reflected directions ...").
    other : callable, optional
        ``other() -> str or None``, a diagnosis of the lesson's own.

    Returns
    -------
    str
        The passing message.
    """
    p = direction_pvalue(directions, COSINE, axis=normal)

    def why():
        hint = closest(directions, mistakes, axis=normal) or azimuth_hint(directions, COSINE, normal)
        if not hint and other is not None:
            hint = other()
        return hint or (f"the {noun} are not cosine-weighted about the normal (chi-square p = {p:.2g}): "
                        f"{describe_cos_theta(directions, cosine_pdf, normal, 'the normal')}")

    ctx.require(p, why, what)
    return f"cosine-weighted (chi-square p = {p:.2g})"


def homogeneity_pvalue(counts, reference, min_expected=MIN_EXPECTED):
    """Two-sample chi-square p-value: are ``counts`` drawn from the distribution of
    ``reference``? (:func:`photonlab.stats.homogeneity_chi2` at the grader's pooling.)

    The reference counts come from the reference implementation with many more samples;
    the test accounts for their own noise, so a stored reference does not make correct
    students fail more often.

    Parameters
    ----------
    counts, reference : ndarray of shape (K,)

    Returns
    -------
    float
    """
    return stats.homogeneity_chi2(counts, reference, min_expected).p_value


def multinomial_pvalue(counts, probabilities, min_expected=MIN_EXPECTED):
    """Chi-square p-value of counts against known probabilities (summing to one)."""
    counts = np.asarray(counts, dtype=float)
    return chi_square(counts, counts.sum() * np.asarray(probabilities, dtype=float), min_expected).p_value


def grid_counts(unit, cells):
    """How many points fall in each of the ``cells``^d equal cells of the unit cube [0, 1]^d.

    Parameters
    ----------
    unit : ndarray of shape (d, N)
        The points' coordinates in [0, 1], one row an axis (a value of 1 counts in the last
        cell).
    cells : int
        Cells along each axis.

    Returns
    -------
    ndarray of shape (cells^d,)
        Row-major: the first axis varies slowest.
    """
    idx = np.clip((unit * cells).astype(int), 0, cells - 1)
    return np.bincount(np.ravel_multi_index(tuple(idx), (cells,) * len(idx)), minlength=cells ** len(idx))


def uniform_pvalue(counts):
    """Chi-square p-value of counts against equal probabilities (points uniform over cells)."""
    return multinomial_pvalue(counts, np.full(len(counts), 1 / len(counts)))


def require_uniform(ctx, counts, what, uneven, other=None):
    """The judge of points that must be uniform over equal cells (a chi-square test).

    Fails (through ``ctx.require``) with ``other()`` if that gives a diagnosis, and else
    with ``uneven`` about the cell farthest from its share.

    Parameters
    ----------
    ctx : the judge's context
    counts : ndarray of shape (K,)
        The points in each cell (:func:`grid_counts`).
    what : str
        The comparison's name for ``ctx.require``.
    uneven : str
        The feedback, a format string with the fields ``p``, ``cells`` (K), ``count`` (the
        farthest cell's) and ``expected`` (a cell's share).
    other : callable, optional
        ``other() -> str or None``, a diagnosis of the lesson's own.

    Returns
    -------
    float
        The p-value.
    """
    p = uniform_pvalue(counts)

    def why():
        hint = other() if other is not None else None
        if hint:
            return hint
        expected = counts.sum() / len(counts)
        worst = int(np.argmax(np.abs(counts - expected)))
        return uneven.format(p=p, cells=len(counts), count=counts[worst], expected=expected)

    ctx.require(p, why, what)
    return p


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
    local = local_frame(directions, axis)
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
