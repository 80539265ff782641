"""Wrong: a point of the cube normalised without the rejection loop."""
import numpy as np

from photonlab.stages.emission import square_emission  # noqa: F401

EXPECT = {"point_directions": "normalised without rejection", "box_point": "land elsewhere"}


def point_emission(position, flux, n, rng):
    d = 2.0 * rng.random((n, 3)) - 1.0
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    return np.tile(position, (n, 1)), d, np.tile(flux / n, (n, 1))
