"""Wrong: the normal term with the wrong sign, so the 'refracted' ray stays on the incoming side."""
import numpy as np

from photonlab.stages.scattering import fresnel, reflect  # noqa: F401

EXPECT = {"refract_snell": "do not cross the surface"}


def refract(direction, normal, eta):
    cos_i = -np.einsum("ij,ij->i", direction, normal)
    sin2_t = eta**2 * (1.0 - cos_i**2)
    total = sin2_t > 1.0
    cos_t = np.sqrt(np.maximum(0.0, 1.0 - sin2_t))
    t = eta[:, None] * direction + (eta * cos_i + cos_t)[:, None] * normal
    t = np.where(total[:, None], reflect(direction, normal), t)
    return t / np.linalg.norm(t, axis=1, keepdims=True), total
