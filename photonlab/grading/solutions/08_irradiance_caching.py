"""Reference solution of lesson 08: Ward's weights and the interpolation of an irradiance
cache, as :meth:`photonlab.render.irradiance_cache.IrradianceCache.interpolate` does it
(over all records instead of the nearest ones found by a kd-tree)."""

import numpy as np


def ward_weight(point, normal, rec_position, rec_normal, rec_radius):
    """w_i(x, n) = 1 / (|x − x_i| / R_i + √(1 − n · n_i)) for every point and record."""
    dist = np.linalg.norm(point[:, None, :] - rec_position[None, :, :], axis=2)
    cos = np.clip(normal @ rec_normal.T, -1.0, 1.0)
    with np.errstate(divide="ignore"):
        return 1.0 / (dist / rec_radius[None, :] + np.sqrt(1.0 - cos))


def interpolate_irradiance(point, normal, rec_position, rec_normal, rec_irradiance, rec_radius, a):
    """Σ w_i E_i / Σ w_i over the valid records in front of nothing (see the exercise)."""
    w = ward_weight(point, normal, rec_position, rec_normal, rec_radius)
    w = np.where(np.isfinite(w), w, 1e12)
    n_mean = 0.5 * (rec_normal[None, :, :] + normal[:, None, :])
    in_front = np.einsum("mkj,mkj->mk", point[:, None, :] - rec_position[None, :, :], n_mean)
    cos = normal @ rec_normal.T
    valid = (w > 1.0 / a) & (in_front >= -1e-6 * rec_radius[None, :]) & (cos > 0)
    w = np.where(valid, w, 0.0)
    total = w.sum(axis=1)
    covered = total > 0
    e = w @ rec_irradiance
    e[covered] /= total[covered, None]
    return e, covered
