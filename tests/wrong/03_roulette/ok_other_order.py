"""Correct, written differently: the events take the top of [0, 1) (reflect when
ξ ≥ 1 − P_R), transmit below it, and the loops run per event."""
import numpy as np

EXPECT = {}


def russian_roulette(reflectance, transmittance, xi):
    pr = reflectance.max(axis=1)
    pt = transmittance.max(axis=1)
    total = pr + pt
    shrink = np.where(total > 1, 1 / np.where(total > 0, total, 1), 1.0)
    pr, pt = pr * shrink, pt * shrink
    event = np.zeros(len(xi), dtype=np.int64)
    event[xi >= 1 - pr] = 1
    event[(xi >= 1 - pr - pt) & (xi < 1 - pr)] = 2
    scale = np.zeros_like(reflectance)
    for e, comp, p in ((1, reflectance, pr), (2, transmittance, pt)):
        rows = event == e
        scale[rows] = comp[rows] / p[rows, None]
    return event, scale
