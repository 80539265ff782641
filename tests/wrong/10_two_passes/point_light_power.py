"""Wrong (lesson 01): the point light's photons carry Φ/(4π N), a radiant intensity rather
than a power; the Box of the visible tests has no point light, so only the scene with
several lights shows it."""
import numpy as np

from _reference import *  # noqa: F401,F403
from _reference import point_emission as _point

EXPECT = {"three_lights": "with only lesson 01's emission yours the scene already differs"}


def point_emission(position, flux, n, rng):
    o, d, p = _point(position, flux, n, rng)
    return o, d, p / (4 * np.pi)
