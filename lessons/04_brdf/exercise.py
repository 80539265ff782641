"""Lesson 04 -- sampling a BRDF: fill in the function, then ``photonlab check brdf``.

You may use the frame helpers of :mod:`photonlab.stages.sampling` (``orthonormal_basis``,
``to_world``) and your own ``reflect`` from lesson 02.
"""

import numpy as np


def sample_brdf(direction, normal, diffuse, specular, weights, exponent, rng):
    """Reflect photons off a diffuse + specular surface, choosing the component by weight.

    ``r = random()·(w1 + w2)``; ``r < w1`` reflects diffusely (cosine-weighted about the
    normal), otherwise specularly (the mirror direction, or a Phong lobe
    ``(n + 1)/(2π)·cos^n α`` about it for a finite exponent). The photon's power is
    multiplied by the chosen component's share of the reflectance over the probability of
    choosing it, ``(A_i / (A_d + A_s)) / (w_i / (w1 + w2))``.

    Parameters
    ----------
    direction : ndarray of shape (N, 3)
        Incoming directions of travel.
    normal : ndarray of shape (N, 3)
        Unit normals on the side the photons arrive from.
    diffuse, specular : ndarray of shape (N, 3)
        The components' RGB albedos ``A_d`` and ``A_s``.
    weights : ndarray of shape (N, 2)
        ``(w1, w2)``, the weights that choose the diffuse or the specular component.
    exponent : ndarray of shape (N,)
        Phong exponent of the specular lobe; ``inf`` for a perfect mirror.
    rng : numpy.random.Generator

    Returns
    -------
    direction : ndarray of shape (N, 3)
        The reflected directions.
    power_scale : ndarray of shape (N, 3)
        The factor for each photon's power (1 for a grey single-component surface; 0 where
        a glossy sample fell below the surface and the photon is absorbed).
    is_specular : ndarray of shape (N,) bool
        The specular component was taken.
    """
    raise NotImplementedError("sample_brdf: pick diffuse or specular by r * (w1 + w2)")
