"""Helpers shared by the wrong roulettes (not a submission)."""
import numpy as np


def choose(p_reflect, p_transmit, xi):
    return np.where(xi < p_reflect, 1, np.where(xi < p_reflect + p_transmit, 2, 0))


def scales(event, reflectance, transmittance, p_reflect, p_transmit):
    with np.errstate(divide="ignore", invalid="ignore"):
        r = np.nan_to_num(reflectance / p_reflect[:, None])
        t = np.nan_to_num(transmittance / p_transmit[:, None])
    return np.where((event == 1)[:, None], r, np.where((event == 2)[:, None], t, 0.0))
