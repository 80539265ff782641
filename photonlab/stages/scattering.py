"""Photon scattering (slides "Photon scattering"): photons are reflected like rays, but
carry flux.

Specular reflection sends ``ω`` to ``ω_r = −2(ω·n)n + ω`` and scales the flux by the
surface's reflectance, ``Φ_r(x, ω_r) = R_s · Φ_i(x, ω)``. Glass reflects with the Fresnel
reflectance and refracts by Snell's law, ``η_1 sin θ_1 = η_2 sin θ_2``.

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
    cos = np.einsum("ij,ij->i", direction, normal)
    return direction - 2.0 * cos[:, None] * normal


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
    cos_i = -np.einsum("ij,ij->i", direction, normal)
    sin2_t = eta**2 * (1.0 - cos_i**2)
    total = sin2_t > 1.0
    cos_t = np.sqrt(np.maximum(0.0, 1.0 - sin2_t))
    refracted = eta[:, None] * direction + (eta * cos_i - cos_t)[:, None] * normal
    refracted = np.where(total[:, None], reflect(direction, normal), refracted)
    return refracted / np.linalg.norm(refracted, axis=1, keepdims=True), total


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
    cos_i = np.clip(cos_i, 0.0, 1.0)
    sin2_t = eta**2 * (1.0 - cos_i**2)
    cos_t = np.sqrt(np.maximum(0.0, 1.0 - sin2_t))
    # Divide through by η_2: only the ratio η enters.
    r_s = (eta * cos_i - cos_t) / (eta * cos_i + cos_t)
    r_p = (cos_i - eta * cos_t) / (cos_i + eta * cos_t)
    f = 0.5 * (r_s**2 + r_p**2)
    return np.where(sin2_t >= 1.0, 1.0, f)
