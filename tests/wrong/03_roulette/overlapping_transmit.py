"""Wrong: transmits when ξ < P_T, an interval that overlaps the reflection's."""
import numpy as np

from _common import scales

EXPECT = {"glass_events": "overlaps"}


def russian_roulette(reflectance, transmittance, xi):
    pr, pt = reflectance.max(axis=1), transmittance.max(axis=1)
    event = np.where(xi < pr, 1, np.where(xi < pt, 2, 0))
    return event, scales(event, reflectance, transmittance, pr, pt)
