"""What the renderer needs to know about the surface at a hit: material rows and the
normal facing the incoming ray; and emission seen along a ray."""

import numpy as np

from ..scenes.model import SkyLight, SquareLight


def facing_normal(normal, direction):
    """Flip each normal to the side the ray arrives from.

    Parameters
    ----------
    normal, direction : ndarray of shape (N, 3)

    Returns
    -------
    ndarray of shape (N, 3)
    """
    flip = np.einsum("ij,ij->i", normal, direction) > 0
    return np.where(flip[:, None], -normal, normal)


def emitted_radiance(scene, origin, direction, hit):
    """Radiance emitted towards the ray by the square lights it hits first.

    A square light is one-sided: it emits only to the side of its normal.

    Parameters
    ----------
    scene : Scene
    origin, direction : ndarray of shape (N, 3)
    hit : photonlab.geometry.Hit

    Returns
    -------
    ndarray of shape (N, 3)
    """
    out = np.zeros((len(direction), 3))
    for light in scene.lights:
        if not isinstance(light, SquareLight):
            continue
        n = light.normal
        denom = direction @ n
        with np.errstate(divide="ignore", invalid="ignore"):
            t = ((light.corner - origin) @ n) / denom
        p = origin + direction * t[:, None] - light.corner
        eu, ev = light.edge_u, light.edge_v
        s = p @ eu / (eu @ eu)
        r = p @ ev / (ev @ ev)
        # Within a hair of the first hit: the light itself, not a light behind a wall.
        sees = (denom < 0) & (s >= 0) & (s <= 1) & (r >= 0) & (r <= 1) & (t > 0)
        sees &= ~hit.hit | (t <= hit.t * (1 + 1e-6) + 1e-6 * scene.scale)
        out[sees] += light.radiance
    return out


def environment_radiance(scene, direction):
    """Radiance of the sky seen by rays that leave the scene along ``direction`` (N, 3).

    Returns
    -------
    ndarray of shape (N, 3)
        Zero for scenes without a sky light.
    """
    out = np.zeros((len(direction), 3))
    for light in scene.lights:
        if isinstance(light, SkyLight):
            out += light.radiance_towards(direction)
    return out


def has_environment(scene):
    """bool: the scene has a sky that rays leaving it can see."""
    return any(isinstance(light, SkyLight) for light in scene.lights)
