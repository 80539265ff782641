"""A sample_brdf with switches for the typical mistakes (not a submission)."""
import numpy as np

from photonlab.stages.sampling import phong_lobe, to_world
from photonlab.stages.scattering import reflect


def make(hemisphere="cosine", normalise=True, divide=True, lobe_axis="mirror", lobe_power="n+1"):
    def sample_brdf(direction, normal, diffuse, specular, weights, exponent, rng):
        n = len(direction)
        u = rng.random((n, 3))
        w1, w2 = weights[:, 0], weights[:, 1]
        r = u[:, 0] * (w1 + w2) if normalise else u[:, 0]
        is_specular = r >= w1
        a, phi = u[:, 1], 2 * np.pi * u[:, 2]
        if hemisphere == "cosine":
            s, z = np.sqrt(a), np.sqrt(1 - a)
        elif hemisphere == "uniform":
            z = a
            s = np.sqrt(1 - z * z)
        else:                                   # u where √u belongs
            s, z = a, np.sqrt(1 - a * a)
        out = to_world(np.stack([np.cos(phi) * s, np.sin(phi) * s, z], axis=1), normal)
        spec = is_specular
        if spec.any():
            mirror = reflect(direction[spec], normal[spec])
            e = exponent[spec]
            glossy = np.isfinite(e)
            axis = mirror if lobe_axis == "mirror" else normal[spec]
            ee = np.where(glossy, e, 0.0)
            if lobe_power == "n":
                ee = np.maximum(ee - 1, 0)
            lobe = to_world(phong_lobe(u[spec, 1], u[spec, 2], ee), axis)
            out[spec] = np.where(glossy[:, None], lobe, mirror)
        total = diffuse + specular
        chosen = np.where(is_specular[:, None], specular, diffuse)
        p_choice = np.where(is_specular, w2, w1) / (w1 + w2)
        with np.errstate(divide="ignore", invalid="ignore"):
            scale = np.where(total > 0, chosen / total, 0.0)
            if divide:
                scale = scale / p_choice[:, None]
        scale[np.einsum("ij,ij->i", out, normal) <= 0] = 0.0
        return out, np.nan_to_num(scale, nan=0.0, posinf=0.0), is_specular

    return sample_brdf
