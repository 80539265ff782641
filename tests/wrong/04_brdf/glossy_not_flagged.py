"""Wrong: is_specular is set for mirror photons only, not for those that took a glossy
(Phong) lobe; directions and power are right."""
import numpy as np

from photonlab.stages.brdf import sample_brdf as _reference

EXPECT = {"domain_surfaces": "is_specular is False for the photons of glossy"}


def sample_brdf(direction, normal, diffuse, specular, weights, exponent, rng):
    out, scale, spec = _reference(direction, normal, diffuse, specular, weights, exponent, rng)
    return out, scale, spec & ~np.isfinite(exponent)
