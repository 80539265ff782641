"""Wrong: the survival probability is the mean of the channels, not the largest."""
import numpy as np

from _common import choose, scales

EXPECT = {"colour_probability": "mean of the channels"}


def russian_roulette(reflectance, transmittance, xi):
    pr, pt = reflectance.mean(axis=1), transmittance.mean(axis=1)
    event = choose(pr, pt, xi)
    return event, scales(event, reflectance, transmittance, pr, pt)
