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


#: The medium of a ray that is in no glass.
AIR = -1


def glass_crossing(medium, material, ior_table):
    """Relative index of refraction at glass, and the medium a transmitted ray goes on in.

    Whether a ray enters or leaves glass is decided by the medium it travels in, never by
    the winding of the triangle it hits: every ray starts in air, entering glass of
    material m puts it in m, and the next surface of m it meets lets it out. So a slab wound
    inwards, outwards or both ways refracts the same. An open glass surface (a single
    sheet) is a way in; the ray is inside until it meets that material again.

    Parameters
    ----------
    medium : ndarray of shape (N,) int
        The material index of the glass each ray is in, ``AIR`` (-1) outside all glass.
    material : ndarray of shape (N,) int
        The glass material hit.
    ior_table : ndarray of shape (M,)
        Index of refraction of every material (0 for opaque ones).

    Returns
    -------
    eta : ndarray of shape (N,)
        ``η_1 / η_2``: the index the ray leaves over the index it enters.
    after : ndarray of shape (N,) int
        The medium after transmission (reflected rays keep ``medium``).
    """
    leaving = medium == material
    n_from = np.where(medium >= 0, ior_table[np.maximum(medium, 0)], 1.0)
    n_to = np.where(leaving, 1.0, ior_table[material])
    return n_from / n_to, np.where(leaving, AIR, material)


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
        sees &= ~hit.hit | (t <= hit.t * (1 + 1e-6))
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
