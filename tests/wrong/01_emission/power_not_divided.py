"""Wrong: every photon carries the light's whole flux (power not divided by the photons emitted)."""
import numpy as np

from photonlab.stages.emission import square_emission  # noqa: F401
from photonlab.stages.sampling import rejection_sphere

EXPECT = {"point_origin_power": "whole flux"}


def point_emission(position, flux, n, rng):
    return np.tile(position, (n, 1)), rejection_sphere(n, rng), np.tile(flux, (n, 1)).astype(float)
