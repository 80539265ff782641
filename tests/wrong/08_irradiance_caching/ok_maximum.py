"""Correct, written differently: the dot products by a sum of products (another rounding than the
reference's einsum) and √max(0, 1 − n · n_i) instead of clipping n · n_i."""
import numpy as np

from _cache import make

EXPECT = {}

_, _interpolate = make()


def ward_weight(point, normal, rec_position, rec_normal, rec_radius):
    d = np.linalg.norm(point[:, None, :] - rec_position, axis=2)
    dot = (normal[:, None, :] * rec_normal).sum(axis=2)
    with np.errstate(divide="ignore"):
        return 1.0 / (d / rec_radius + np.sqrt(np.maximum(0.0, 1.0 - dot)))


def interpolate_irradiance(point, normal, rec_position, rec_normal, rec_irradiance, rec_radius, a):
    return _interpolate(point, normal, rec_position, rec_normal, rec_irradiance, rec_radius, a)
