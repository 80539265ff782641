"""Wrong: a sign error in reflection, ω_r = 2(ω·n)n − ω (the formula for ω pointing away)."""
import numpy as np

from photonlab.stages.scattering import fresnel, refract  # noqa: F401

EXPECT = {"reflect_formula": "go into the surface"}


def reflect(direction, normal):
    cos = np.einsum("ij,ij->i", direction, normal)
    return 2.0 * cos[:, None] * normal - direction
