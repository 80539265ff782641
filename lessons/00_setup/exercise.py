"""Lesson 00 -- setting up: rows of vectors, and random numbers from a generator.

Fill in the two functions below, then check them::

    photonlab check setup

Every function in photonlab works on whole arrays: N photons are N rows of an (N, 3)
array, never a Python loop over photons. And every function that needs randomness takes a
``numpy.random.Generator`` called ``rng`` and draws from it only, so a run can be repeated
exactly from its seed.
"""

import numpy as np


def normalize(v):
    """Unit vectors along the rows of ``v``.

    Parameters
    ----------
    v : ndarray of shape (N, 3)
        Non-zero vectors, one per row.

    Returns
    -------
    ndarray of shape (N, 3)
        ``v[i] / |v[i]|`` for every row ``i``.

    Examples
    --------
    >>> normalize(np.array([[3.0, 0.0, 4.0]]))
    array([[0.6, 0. , 0.8]])
    """
    raise NotImplementedError("normalize: divide each row by its length")


def cube_points(n, rng):
    """``n`` points uniform in the cube ``[-1, 1]³``.

    This is the first line of the lecture's loop for a random direction::

        x = 2.0*random()-1.0;  y = 2.0*random()-1.0;  z = 2.0*random()-1.0;

    done for ``n`` points at once.

    Parameters
    ----------
    n : int
        Number of points.
    rng : numpy.random.Generator
        The only source of random numbers to use (``rng.random(shape)`` is uniform on
        [0, 1)).

    Returns
    -------
    ndarray of shape (n, 3)
    """
    raise NotImplementedError("cube_points: n points uniform in [-1, 1]^3 from rng")
