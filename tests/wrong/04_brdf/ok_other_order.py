"""Correct, written differently: the component is chosen after the directions are drawn,
with separate calls to the generator, the diffuse lobe by Malley's method and the glossy lobe
by inverting its CDF in cos α."""
import numpy as np

from photonlab.stages.sampling import to_world

EXPECT = {}


def sample_brdf(direction, normal, diffuse, specular, weights, exponent, rng):
    n = len(direction)
    r = np.sqrt(rng.random(n))
    phi = 2 * np.pi * rng.random(n)
    x, y = r * np.cos(phi), r * np.sin(phi)
    out = to_world(np.stack([x, y, np.sqrt(np.clip(1 - x * x - y * y, 0, None))], axis=1), normal)
    w1, w2 = weights[:, 0], weights[:, 1]
    spec = rng.uniform(0, w1 + w2) >= w1
    mirror = direction - 2 * (direction * normal).sum(axis=1, keepdims=True) * normal
    if spec.any():
        e = exponent[spec]
        v1, v2 = rng.random(spec.sum()), rng.random(spec.sum())
        cos_a = np.where(np.isfinite(e), (1 - v1) ** (1 / (np.where(np.isfinite(e), e, 0) + 1)), 1.0)
        sin_a = np.sqrt(np.clip(1 - cos_a**2, 0, None))
        lobe = np.stack([sin_a * np.cos(2 * np.pi * v2), sin_a * np.sin(2 * np.pi * v2), cos_a], axis=1)
        out[spec] = to_world(lobe, mirror[spec])
    total = diffuse + specular
    safe = np.where(total > 0, total, 1.0)
    share = np.where(spec[:, None], specular, diffuse) / safe * (total > 0)
    prob = np.where(spec, w2, w1) / (w1 + w2)
    scale = share / prob[:, None]
    scale[(out * normal).sum(axis=1) <= 0] = 0
    return out / np.linalg.norm(out, axis=1, keepdims=True), scale, spec
