"""Wrong: a frame helper that handles every normal but −z, where it returns the +z frame
(the diffuse directions of a ceiling go up, into the ceiling)."""
import numpy as np

from photonlab.stages.sampling import cosine_hemisphere, phong_lobe
from photonlab.stages.sampling import to_world as _to_world
from photonlab.stages.scattering import reflect

EXPECT = {"domain_surfaces": "a frame that leaves ±z unrotated"}


def to_world(local, normal):
    out = _to_world(local, normal)
    down = normal[:, 2] < -0.999
    out[down] = local[down]
    return out


def sample_brdf(direction, normal, diffuse, specular, weights, exponent, rng):
    n = len(direction)
    u = rng.random((n, 3))
    w1, w2 = weights[:, 0], weights[:, 1]
    spec = u[:, 0] * (w1 + w2) >= w1
    out = to_world(cosine_hemisphere(u[:, 1], u[:, 2]), normal)
    mirror = reflect(direction, normal)
    e = np.where(np.isfinite(exponent), exponent, 0.0)
    lobe = to_world(phong_lobe(u[:, 1], u[:, 2], e), mirror)
    out = np.where((spec & np.isfinite(exponent))[:, None], lobe, out)
    out = np.where((spec & ~np.isfinite(exponent))[:, None], mirror, out)
    total = diffuse + specular
    chosen = np.where(spec[:, None], specular, diffuse)
    p = np.where(spec, w2, w1) / (w1 + w2)
    with np.errstate(divide="ignore", invalid="ignore"):
        scale = np.where(total > 0, chosen / total, 0.0) / p[:, None]
    scale[np.einsum("ij,ij->i", out, normal) <= 0] = 0.0
    return out, np.nan_to_num(scale), spec
