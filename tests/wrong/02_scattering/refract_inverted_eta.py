"""Wrong: η used upside down (η₂/η₁), with total internal reflection handled for it."""
import numpy as np

from photonlab.stages.scattering import fresnel, reflect  # noqa: F401
from photonlab.stages.scattering import refract as _refract

EXPECT = {"refract_snell": "cannot happen going into a denser medium"}


def refract(direction, normal, eta):
    return _refract(direction, normal, 1.0 / eta)
