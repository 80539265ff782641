"""Correct, written another way: R'² = R² (1 − (1 − α) M / (N + M)), one row at a time."""
import numpy as np

EXPECT = {}


def sppm_update(radius, count, flux, new_count, new_flux, alpha):
    radius, count, new_count = (np.array(a, dtype=float) for a in (radius, count, new_count))
    flux = np.array(flux, dtype=float) + new_flux
    shrink = np.ones_like(radius)
    for i in range(len(radius)):
        if count[i] + new_count[i] > 0:
            shrink[i] = 1 - (1 - alpha) * new_count[i] / (count[i] + new_count[i])
    return radius * np.sqrt(shrink), count + alpha * new_count, flux * shrink[:, None]


def sppm_radiance(flux, radius, n_emitted):
    area = np.pi * np.square(radius)
    return np.asarray(flux) / area[:, None] / n_emitted
