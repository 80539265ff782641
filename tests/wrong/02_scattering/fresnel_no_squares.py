"""Wrong: averages r_s and r_p instead of their squares."""
import numpy as np

from photonlab.stages.scattering import reflect, refract  # noqa: F401

EXPECT = {"fresnel_values": "averages their squares"}


def fresnel(cos_i, eta):
    sin2_t = eta**2 * (1.0 - cos_i**2)
    cos_t = np.sqrt(np.maximum(0.0, 1.0 - sin2_t))
    r_s = (eta * cos_i - cos_t) / (eta * cos_i + cos_t)
    r_p = (cos_i - eta * cos_t) / (cos_i + eta * cos_t)
    return np.where(sin2_t >= 1.0, 1.0, np.abs(0.5 * (r_s + r_p)))
