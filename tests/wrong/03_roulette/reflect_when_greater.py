"""Wrong: reflects when ξ > R, i.e. with probability 1 − R."""
import numpy as np

from _common import scales

EXPECT = {"grey_probability": "probability 1 − R"}


def russian_roulette(reflectance, transmittance, xi):
    pr, pt = reflectance.max(axis=1), transmittance.max(axis=1)
    event = np.where(xi > pr, 1, 0)
    return event, scales(event, reflectance, transmittance, pr, pt)
