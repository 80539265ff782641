"""Wrong: scales both probabilities down where P_R + P_T > 1, but divides the survivor's
power by the unscaled max(R) or max(T); the mean of the visible over-one test (which only
looks at R + T in sum) happens to hide it only in part."""
import numpy as np

from _common import choose, scales

EXPECT = {"domain_events": "instead of the scaled-down"}


def russian_roulette(reflectance, transmittance, xi):
    pr0, pt0 = reflectance.max(axis=1), transmittance.max(axis=1)
    over = np.maximum(pr0 + pt0, 1.0)
    event = choose(pr0 / over, pt0 / over, xi)
    return event, scales(event, reflectance, transmittance, pr0, pt0)
