"""Correct, written differently: frames by Gram-Schmidt from the axis least parallel to the
normal (or the mirror direction), the component chosen with its own random number, and a
glossy sample below the surface absorbed by a mask written out."""
import numpy as np

EXPECT = {}


def _to_world(local, axis):
    helper = np.eye(3)[np.argmin(np.abs(axis), axis=1)]
    t = helper - np.einsum("ij,ij->i", helper, axis)[:, None] * axis
    t /= np.linalg.norm(t, axis=1, keepdims=True)
    b = np.cross(axis, t)
    return local[:, :1] * t + local[:, 1:2] * b + local[:, 2:] * axis


def sample_brdf(direction, normal, diffuse, specular, weights, exponent, rng):
    n = len(direction)
    w1, w2 = weights[:, 0], weights[:, 1]
    spec = rng.random(n) * (w1 + w2) >= w1
    u, v = rng.random((2, n))
    phi = 2 * np.pi * v
    cosine = np.stack([np.cos(phi) * np.sqrt(u), np.sin(phi) * np.sqrt(u), np.sqrt(1 - u)], axis=1)
    out = _to_world(cosine, normal)
    mirror = direction - 2 * np.einsum("ij,ij->i", direction, normal)[:, None] * normal
    glossy = spec & np.isfinite(exponent)
    if glossy.any():
        e = exponent[glossy]
        ca = u[glossy] ** (1 / (e + 1))
        sa = np.sqrt(np.maximum(0, 1 - ca**2))
        lobe = np.stack([np.cos(phi[glossy]) * sa, np.sin(phi[glossy]) * sa, ca], axis=1)
        out[glossy] = _to_world(lobe, mirror[glossy])
    out[spec & ~np.isfinite(exponent)] = mirror[spec & ~np.isfinite(exponent)]
    total = diffuse + specular
    chosen = np.where(spec[:, None], specular, diffuse)
    prob = np.where(spec, w2, w1) / (w1 + w2)
    scale = np.zeros_like(total)
    ok = total > 0
    scale[ok] = (chosen[ok] / total[ok])
    scale = scale / prob[:, None]
    absorbed = np.einsum("ij,ij->i", out, normal) <= 0
    scale[absorbed] = 0.0
    return out, scale, spec
