"""Wrong (lesson 01): the square light's photons each carry the whole flux Φ, not Φ/N."""
from _reference import *  # noqa: F401,F403
from _reference import square_emission as _square

EXPECT = {"photon_maps": "01_emission (point_emission, square_emission)", "rendering": "indirect light"}


def square_emission(corner, edge_u, edge_v, flux, n, rng):
    o, d, p = _square(corner, edge_u, edge_v, flux, n, rng)
    return o, d, p * n
