"""Wrong: Snell's law without total internal reflection (NaN beyond the critical angle)."""
import numpy as np

from photonlab.stages.scattering import fresnel, reflect  # noqa: F401

EXPECT = {"refract_tir": "Snell's law without total internal reflection"}


def refract(direction, normal, eta):
    cos_i = -np.einsum("ij,ij->i", direction, normal)
    with np.errstate(invalid="ignore"):
        cos_t = np.sqrt(1.0 - eta**2 * (1.0 - cos_i**2))
    t = eta[:, None] * direction + (eta * cos_i - cos_t)[:, None] * normal
    return t, np.zeros(len(direction), dtype=bool)
