"""Wrong (lesson 03): the survivors' power is not divided by the probability of surviving."""
import numpy as np

from _reference import *  # noqa: F401,F403
from _reference import russian_roulette as _roulette

EXPECT = {"photon_maps": "03_roulette (russian_roulette)"}


def russian_roulette(reflectance, transmittance, xi):
    event, _ = _roulette(reflectance, transmittance, xi)
    scale = np.where((event == 1)[:, None], reflectance, np.where((event == 2)[:, None], transmittance, 0.0))
    return event, scale
