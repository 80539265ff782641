"""Wrong: returns the transmitted fraction 1 − F."""
from photonlab.stages.scattering import fresnel as _fresnel
from photonlab.stages.scattering import reflect, refract  # noqa: F401

EXPECT = {"fresnel_values": "1 − F", "box_caustics": "caustic"}


def fresnel(cos_i, eta):
    return 1.0 - _fresnel(cos_i, eta)
