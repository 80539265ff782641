"""Lesson 01 -- photon emission: fill in the two lights, then ``photonlab check emission``.

You may use the frame helpers of :mod:`photonlab.stages.sampling` (``orthonormal_basis``,
``to_world``) to turn a direction about +z into one about a normal; write the sampling
itself yourself.
"""

import numpy as np


def point_emission(position, flux, n, rng):
    """Emit ``n`` photons from an isotropic point light.

    The direction is the slide's rejection sample: ``x, y, z = 2·random() − 1`` until
    ``x² + y² + z² ≤ 1``, then normalised, which is uniform over the sphere of directions.

    Parameters
    ----------
    position : ndarray of shape (3,)
    flux : ndarray of shape (3,)
        RGB power Φ of the light (W).
    n : int
    rng : numpy.random.Generator

    Returns
    -------
    origin, direction, power : ndarray of shape (n, 3)
        Every origin is ``position``; the directions are unit vectors uniform over the
        sphere; every photon carries ``Φ / n``.
    """
    raise NotImplementedError("point_emission: directions uniform on the sphere by rejection, power flux / n")


def square_emission(corner, edge_u, edge_v, flux, n, rng):
    """Emit ``n`` photons from a one-sided diffuse square (parallelogram) light.

    The position is uniform on the square, ``p = corner + s·edge_u + t·edge_v``, and the
    direction is the slide's diffuse direction about the normal ``edge_u × edge_v``::

        u = random(); v = 2π·random()
        d = (cos(v)·√u, sin(v)·√u, √(1 − u))

    Parameters
    ----------
    corner, edge_u, edge_v : ndarray of shape (3,)
    flux : ndarray of shape (3,)
        RGB power ``Φ = π · area · L`` of the light.
    n : int
    rng : numpy.random.Generator

    Returns
    -------
    origin, direction, power : ndarray of shape (n, 3)
    """
    raise NotImplementedError("square_emission: uniform points on the light, cosine-weighted directions")
