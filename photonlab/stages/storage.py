"""Photon storage (slides "Surface interactions", "Practical two-pass photon mapping").

A photon is stored wherever it hits a diffuse surface, before Russian roulette decides
what happens next. Two maps are kept:

- the **global photon map** holds every photon stored at a diffuse surface, direct hits
  included (light paths ``L {S|D}* D``);
- the **caustics photon map** holds the photons whose path is the light, one or more
  specular bounces, then the diffuse surface (``L S+ D``).

Specular surfaces (mirror, glass) store nothing: the photon's chance of landing in any one
direction there is zero, so a radiance estimate from photons would be useless; the renderer
traces rays there instead.
"""

import numpy as np


def store_photon(diffuse, specular_bounces, diffuse_bounces):
    """Decide which photons are stored, and in which map.

    A photon is stored where it hits a diffuse surface (some channel of ``diffuse`` above
    zero): always in the global map (paths ``L {S|D}* D``), and also in the caustics map
    when its path is ``L S+ D``, one or more specular bounces and no diffuse one before this
    surface. Purely specular surfaces store nothing.

    Parameters
    ----------
    diffuse : ndarray of shape (N, 3)
        Diffuse albedo at each photon's hit; zero for purely specular surfaces.
    specular_bounces : ndarray of shape (N,) int
        Specular reflections and refractions the photon has made since it left the light.
    diffuse_bounces : ndarray of shape (N,) int
        Diffuse reflections it has made.

    Returns
    -------
    global_map : ndarray of shape (N,) bool
        Store this photon in the global map.
    caustic_map : ndarray of shape (N,) bool
        Store it in the caustics map.
    """
    at_diffuse = (diffuse[:, 0] > 0) | (diffuse[:, 1] > 0) | (diffuse[:, 2] > 0)
    caustic = at_diffuse & (specular_bounces > 0) & (diffuse_bounces == 0)
    return at_diffuse, caustic
