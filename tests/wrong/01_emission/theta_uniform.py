"""Wrong: θ uniform in [0, π] (directions bunch at the poles)."""
import numpy as np

from photonlab.stages.emission import square_emission  # noqa: F401

EXPECT = {"point_directions": "θ was drawn uniformly"}


def point_emission(position, flux, n, rng):
    theta = np.pi * rng.random(n)
    phi = 2 * np.pi * rng.random(n)
    d = np.stack([np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi), np.cos(theta)], axis=1)
    return np.tile(position, (n, 1)), d, np.tile(flux / n, (n, 1))
