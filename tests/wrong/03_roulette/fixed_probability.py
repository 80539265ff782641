"""Wrong: keeps the power but survives with the wrong probability (one half, whatever R is)."""
import numpy as np

EXPECT = {"grey_probability": "probability 1/2", "closed_box": "stored 2.0"}


def russian_roulette(reflectance, transmittance, xi):
    event = np.where(xi < 0.5, 1, 0)
    return event, np.where((event == 1)[:, None], reflectance / reflectance.max(axis=1, keepdims=True), 0.0)
