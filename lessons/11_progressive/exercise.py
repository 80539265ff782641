"""Lesson 11 -- progressive photon mapping: fill in the update and the estimate, then
``photonlab check progressive``.

Every visible point keeps a radius R, a photon count N and a flux τ (already weighted by
the BRDF ρ/π). After each pass of photons, M of them landed within R, bringing flux Φ_M:
the update keeps a fraction α of them and shrinks the disk. Render with your functions::

    photonlab render box --method sppm --iterations 16 --use exercise.py
"""

import numpy as np


def sppm_update(radius, count, flux, new_count, new_flux, alpha):
    """One progressive pass at each visible point: shrink the radius, keep α of the photons.

        N' = N + α M
        R' = R √((N + α M) / (N + M))
        τ' = (τ + Φ_M) R'² / R²

    The ratio of the radii uses the count *before* the pass's photons are added (N, not N').
    A point that has seen no photon yet (N + M = 0) keeps its radius.

    Parameters
    ----------
    radius : ndarray of shape (m,)
        R, the current radius of each point's disk (> 0).
    count : ndarray of shape (m,)
        N, the photons accumulated so far (a real number: α M need not be whole).
    flux : ndarray of shape (m, 3)
        τ, the RGB flux accumulated so far, already weighted by the BRDF.
    new_count : ndarray of shape (m,)
        M, the photons of this pass that landed within R.
    new_flux : ndarray of shape (m, 3)
        Φ_M, the sum of those photons' powers times the BRDF at the point.
    alpha : float
        The fraction of new photons kept, in (0, 1); 0.7 in the papers.

    Returns
    -------
    radius : ndarray of shape (m,)
        R'.
    count : ndarray of shape (m,)
        N'.
    flux : ndarray of shape (m, 3)
        τ'.
    """
    raise NotImplementedError("sppm_update: N' = N + alpha M, R' = R sqrt((N + alpha M) / (N + M)), tau' = (tau + Phi_M) R'^2 / R^2")


def sppm_radiance(flux, radius, n_emitted):
    """The progressive estimate of the reflected radiance at each visible point.

        L(x) = τ / (π R² N_e)

    τ already holds the BRDF (f_r = ρ / π at a diffuse point, applied as photons are
    added), and the photons' powers are the lights' full flux Φ (not Φ / N_e): dividing by
    N_e, the photons emitted in all passes together, is what makes it an average.

    Parameters
    ----------
    flux : ndarray of shape (m, 3)
        τ, the accumulated BRDF-weighted flux of each point.
    radius : ndarray of shape (m,)
        R, each point's current radius (> 0).
    n_emitted : int
        N_e, the photons emitted by all passes so far (> 0).

    Returns
    -------
    ndarray of shape (m, 3)
        Radiance L.
    """
    raise NotImplementedError("sppm_radiance: L = tau / (pi R^2 N_e)")
