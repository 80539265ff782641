"""Wrong: 'the simple way' -- every photon reflects, with power R·Φ."""
import numpy as np

EXPECT = {"grey_probability": "simple way"}


def russian_roulette(reflectance, transmittance, xi):
    return np.ones(len(xi), dtype=int), reflectance.copy()
