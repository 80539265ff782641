"""Wrong: Schlick's approximation instead of the Fresnel equations."""
import numpy as np

from photonlab.stages.scattering import reflect, refract  # noqa: F401

EXPECT = {"fresnel_values": "Schlick"}


def fresnel(cos_i, eta):
    r0 = ((1 - eta) / (1 + eta)) ** 2
    return r0 + (1 - r0) * (1 - cos_i) ** 5
