"""Wrong: entering glass is right, but leaving it (eta > 1) the index is inverted, "to keep
eta below one"; no photon ever reaches the critical angle. That is not "Snell's law
without total internal reflection", and the feedback must not say so."""
import numpy as np

from photonlab.stages.scattering import fresnel, reflect  # noqa: F401
from photonlab.stages.scattering import refract as _refract

EXPECT = {"refract_tir": "upside down when the photon leaves"}


def refract(direction, normal, eta):
    eta = np.where(eta > 1, 1 / eta, eta)
    return _refract(direction, normal, eta)
