"""What the renderer needs to know about the surface at a hit: material rows and the
normal facing the incoming ray; and emission seen along a ray."""

import numpy as np

from ..stages.media import AIR, glass_crossing  # noqa: F401  (re-exported: the renderer's modules use them)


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
    """Radiance emitted towards the ray by the lights it hits first (square lights,
    :meth:`~photonlab.scenes.model.Light.radiance_seen`).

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
        out += light.radiance_seen(origin, direction, hit)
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
        out += light.radiance_towards(direction)
    return out


def has_environment(scene):
    """bool: the scene has a sky that rays leaving it can see."""
    return any(light.environment for light in scene.lights)


def hit_surfaces(hit, ok, direction, materials):
    """The surfaces that the rays ``ok`` of a batch hit, and their materials.

    Parameters
    ----------
    hit : photonlab.geometry.Hit
    ok : ndarray of shape (N,) bool
        The rays to keep (those that hit).
    direction : ndarray of shape (k, 3)
        The kept rays' directions.
    materials : photonlab.scenes.model.Materials

    Returns
    -------
    point, material, geometric_normal, normal, diffuse, specular, ior
        The hit points (k, 3), material indices (k,), geometric normals (k, 3), normals
        facing the rays (k, 3), and the materials' diffuse and specular albedo (k, 3) and
        index of refraction (k,).
    """
    # compress() and take() gather rows three to four times faster than a[mask] and a[index].
    point, mat, geo_n = hit.point.compress(ok, axis=0), hit.material.compress(ok), hit.normal.compress(ok, axis=0)
    normal = facing_normal(geo_n, direction)
    return (point, mat, geo_n, normal, materials.diffuse.take(mat, axis=0), materials.specular.take(mat, axis=0),
            materials.ior.take(mat))
