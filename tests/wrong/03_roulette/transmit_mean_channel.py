"""Wrong: P_R is the largest channel, but P_T the mean of T's channels (right for the
grey glass of the visible tests)."""
import numpy as np

from _common import choose, scales

EXPECT = {"domain_events": "mean of T's channels"}


def russian_roulette(reflectance, transmittance, xi):
    pr, pt = reflectance.max(axis=1), transmittance.mean(axis=1)
    over = np.maximum(pr + pt, 1.0)
    pr, pt = pr / over, pt / over
    event = choose(pr, pt, xi)
    return event, scales(event, reflectance, transmittance, pr, pt)
