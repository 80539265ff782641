"""Lesson 03 -- Russian roulette: fill in the function, then ``photonlab check roulette``."""

import numpy as np

ABSORB, REFLECT, TRANSMIT = 0, 1, 2


def russian_roulette(reflectance, transmittance, xi):
    """Choose absorb, reflect or transmit for each photon with one uniform number.

    ``ξ < P_R`` reflects, ``P_R ≤ ξ < P_R + P_T`` transmits, anything else absorbs. The
    probabilities are the largest channels, ``P_R = max(R_r, R_g, R_b)`` and
    ``P_T = max(T_r, T_g, T_b)``, both scaled down together where ``P_R + P_T > 1``; a
    survivor's power is multiplied by ``R / P_R`` (or ``T / P_T``) so that its expectation
    is unchanged.

    Parameters
    ----------
    reflectance : ndarray of shape (N, 3)
        RGB reflectance R at each photon's hit (all reflective components together).
    transmittance : ndarray of shape (N, 3)
        RGB transmittance T (zero for opaque surfaces).
    xi : ndarray of shape (N,)
        Uniform numbers in [0, 1).

    Returns
    -------
    event : ndarray of shape (N,) int
        ``ABSORB`` (0), ``REFLECT`` (1) or ``TRANSMIT`` (2).
    power_scale : ndarray of shape (N, 3)
        What the survivor's power is multiplied by: ``R / P_R`` or ``T / P_T``, zero for
        absorbed photons.
    """
    raise NotImplementedError("russian_roulette: absorb, reflect or transmit from one uniform number")
