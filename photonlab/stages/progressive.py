"""Progressive photon mapping (appendix slide "Progressive photon mapping"; Hachisuka, Ogaki
and Jensen 2008, and the stochastic form of Hachisuka and Jensen 2009).

Jensen's radiance estimate blurs over a fixed disk: at a fixed photon count its bias never
goes away. Progressive photon mapping keeps, at every visible point x seen by the eye, a
radius R(x), a photon count N(x) and the flux τ(x) that arrived in the disk of radius R,
and after every pass of M new photons in the disk shrinks the disk while keeping only the
fraction α of the new photons:

    N' = N + α M
    R' = R √((N + α M) / (N + M))
    τ' = (τ + Φ_M) R'² / R²

Φ_M = Σ_p f_r(x) Φ_p is the flux the M new photons brought, each weighted by the BRDF at x
(here the diffuse f_r = ρ / π, applied when a photon is added). After the passes, with N_e
photons emitted in all of them,

    L(x) = τ / (π R² N_e).

The radius shrinks to zero (the bias goes) while N grows without bound (the noise goes):
the estimate is consistent, as path tracing is, but keeps photon mapping's caustics.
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
    radius, count, new_count = (np.asarray(a, dtype=float) for a in (radius, count, new_count))
    flux, new_flux = np.asarray(flux, dtype=float), np.asarray(new_flux, dtype=float)
    kept = count + alpha * new_count
    total = count + new_count
    # A point no photon has reached keeps its disk: the ratio would be 0 / 0.
    ratio = np.divide(kept, total, out=np.ones_like(kept), where=total > 0)
    return radius * np.sqrt(ratio), kept, (flux + new_flux) * ratio[:, None]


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
    flux, radius = np.asarray(flux, dtype=float), np.asarray(radius, dtype=float)
    return flux / (np.pi * radius**2 * n_emitted)[:, None]
