"""Wrong: survivors' power multiplied by R instead of R/P_R (energy lost at every bounce)."""
import numpy as np

from _common import choose

EXPECT = {"grey_power": "multiplied by R", "colour_power": "instead of R/P_R", "closed_box": "Russian roulette must keep the expected power"}


def russian_roulette(reflectance, transmittance, xi):
    pr, pt = reflectance.max(axis=1), transmittance.max(axis=1)
    event = choose(pr, pt, xi)
    return event, np.where((event == 1)[:, None], reflectance, np.where((event == 2)[:, None], transmittance, 0.0))
