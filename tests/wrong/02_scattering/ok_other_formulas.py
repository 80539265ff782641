"""Correct, written differently: reflection via a Householder matrix product, refraction with
the angle computed through sin θ_t, Fresnel through the angles themselves."""
import numpy as np

EXPECT = {}


def reflect(direction, normal):
    return direction - 2.0 * (direction * normal).sum(axis=1, keepdims=True) * normal


def refract(direction, normal, eta):
    cos_i = -(direction * normal).sum(axis=1)
    tangent = direction + cos_i[:, None] * normal
    sin_t2 = eta**2 * (1 - cos_i**2)
    tir = sin_t2 > 1
    t = eta[:, None] * tangent - np.sqrt(np.clip(1 - sin_t2, 0, None))[:, None] * normal
    t = np.where(tir[:, None], reflect(direction, normal), t)
    return t / np.linalg.norm(t, axis=1, keepdims=True), tir


def fresnel(cos_i, eta):
    ti = np.arccos(np.clip(cos_i, 0, 1))
    st = eta * np.sin(ti)
    out = np.ones_like(ti)
    ok = st < 1
    tt = np.arcsin(st[ok])
    a, b = ti[ok], tt
    with np.errstate(invalid="ignore", divide="ignore"):
        rs = (np.sin(a - b) / np.sin(a + b)) ** 2
        rp = (np.tan(a - b) / np.tan(a + b)) ** 2
    head_on = ~np.isfinite(rs) | ~np.isfinite(rp) | (a < 1e-8)
    r0 = ((1 - eta[ok]) / (1 + eta[ok])) ** 2
    out[ok] = np.where(head_on, r0, 0.5 * (np.nan_to_num(rs) + np.nan_to_num(rp)))
    return out
