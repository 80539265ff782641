"""Wrong: draws its random numbers from np.random instead of the rng it is given; the
statistics are right, but a run cannot be repeated."""
import numpy as np

from photonlab.stages.emission import square_emission  # noqa: F401
from photonlab.stages.sampling import rejection_sphere

EXPECT = {"point_stream": "not from np.random"}


def point_emission(position, flux, n, rng):
    origin = np.tile(np.asarray(position, float), (n, 1))
    return origin, rejection_sphere(n, np.random.default_rng()), np.tile(np.asarray(flux, float) / n, (n, 1))
