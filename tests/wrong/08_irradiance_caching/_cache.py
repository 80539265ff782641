"""Lesson 08's functions with switches for the typical mistakes (not a submission)."""
import numpy as np


def make(sqrt=True, over_r=True, threshold=True, normalise=True, in_front=True, clip=True):
    def ward_weight(point, normal, rec_position, rec_normal, rec_radius):
        d = np.sqrt(((point[:, None, :] - rec_position) ** 2).sum(axis=2))
        dot = np.einsum("mj,mkj->mk", normal, rec_normal)
        one = 1 - (np.clip(dot, -1, 1) if clip else dot)
        with np.errstate(divide="ignore", invalid="ignore"):
            return 1 / ((d / rec_radius if over_r else d) + (np.sqrt(one) if sqrt else one))

    def interpolate_irradiance(point, normal, rec_position, rec_normal, rec_irradiance, rec_radius, a):
        w = np.minimum(ward_weight(point, normal, rec_position, rec_normal, rec_radius), 1e12)
        valid = np.einsum("mj,mkj->mk", normal, rec_normal) > 0
        if threshold:
            valid &= w > 1 / a
        if in_front:
            dn = np.einsum("mkj,mkj->mk", point[:, None] - rec_position,
                           (rec_normal + normal[:, None]) / 2)
            valid &= dn >= -1e-6 * rec_radius
        w = w * valid
        covered = valid.any(axis=1)
        e = np.einsum("mk,mkj->mj", w, rec_irradiance)
        if normalise:
            e[covered] /= w[covered].sum(axis=1)[:, None]
        return e, covered

    return ward_weight, interpolate_irradiance
