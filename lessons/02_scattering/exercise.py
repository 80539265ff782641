"""Lesson 02 -- photon scattering: fill in the three functions, then ``photonlab check scattering``.

Convention: ``direction`` is the photon's direction of travel and ``normal`` the unit normal
on the side the photon arrives from (``direction · normal < 0``).
"""

import numpy as np


def reflect(direction, normal):
    """Mirror reflection, ``ω_r = −2(ω·n)n + ω``.

    Parameters
    ----------
    direction : ndarray of shape (N, 3)
        Incoming directions of travel ω.
    normal : ndarray of shape (N, 3)
        Unit normals n.

    Returns
    -------
    ndarray of shape (N, 3)
    """
    raise NotImplementedError("reflect: d - 2 (d . n) n")


def refract(direction, normal, eta):
    """Refraction by Snell's law, with total internal reflection.

    With ``cos θ_i = −ω·n`` and ``sin² θ_t = η² (1 − cos² θ_i)`` for the relative index
    ``η = η_1 / η_2``, the refracted direction is

        ω_t = η ω + (η cos θ_i − √(1 − sin² θ_t)) n.

    Where ``sin² θ_t > 1`` no refracted ray exists (total internal reflection); there the
    mirror direction is returned and the flag is set.

    Parameters
    ----------
    direction : ndarray of shape (N, 3)
    normal : ndarray of shape (N, 3)
        On the incoming side.
    eta : ndarray of shape (N,)
        ``η_1 / η_2``, the index the photon leaves over the index it enters.

    Returns
    -------
    refracted : ndarray of shape (N, 3)
    total_internal : ndarray of shape (N,) bool
    """
    raise NotImplementedError("refract: Snell's law, and where total internal reflection happens")


def fresnel(cos_i, eta):
    """Fresnel reflectance of a smooth dielectric for unpolarised light.

    ``F = (r_s² + r_p²) / 2`` with ``r_s = (η_1 cos θ_i − η_2 cos θ_t)/(η_1 cos θ_i + η_2
    cos θ_t)`` and ``r_p = (η_2 cos θ_i − η_1 cos θ_t)/(η_2 cos θ_i + η_1 cos θ_t)``;
    ``F = 1`` under total internal reflection. The transmitted fraction is ``1 − F``.

    Parameters
    ----------
    cos_i : ndarray of shape (N,)
        Cosine of the angle of incidence, in [0, 1].
    eta : ndarray of shape (N,)
        ``η_1 / η_2``.

    Returns
    -------
    ndarray of shape (N,)
    """
    raise NotImplementedError("fresnel: the unpolarised Fresnel reflectance")
