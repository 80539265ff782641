"""Wrong: a glossy sample that falls below the surface keeps its power (the energy of
the lobe's lower part leaks through the surface)."""
import numpy as np

from photonlab.stages.sampling import cosine_hemisphere, phong_lobe, to_world
from photonlab.stages.scattering import reflect

EXPECT = {"domain_surfaces": "fell below the surface kept their power"}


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
    return out, np.nan_to_num(scale), spec
