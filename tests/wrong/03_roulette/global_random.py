"""Wrong: ignores xi and draws its own numbers from np.random; the frequencies are right."""
import numpy as np

from _common import choose, scales

EXPECT = {"xi_stream": "not with numbers drawn from np.random"}


def russian_roulette(reflectance, transmittance, xi):
    pr, pt = reflectance.max(axis=1), transmittance.max(axis=1)
    over = np.maximum(pr + pt, 1.0)
    pr, pt = pr / over, pt / over
    event = choose(pr, pt, np.random.random(len(xi)))
    return event, scales(event, reflectance, transmittance, pr, pt)
