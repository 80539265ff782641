"""Aiming caustic photons at the specular objects.

A caustic photon is only useful if its first hit is specular, so the caustic pass sends
photons towards the specular objects instead of all over the scene (Jensen uses a
projection map; photonlab uses one bounding sphere per specular object). A photon aimed this
way is drawn from the aiming density ``q(ω)`` instead of the light's own ``p(ω)``, so its
power is multiplied by ``p(ω) / q(ω)`` and the expected power it delivers is unchanged.

With several specular objects, photon ``i`` picks sphere ``j`` with probability ``c_j``
(proportional to its solid angle) and a direction uniform in the cone around it; the density
of that direction is the mixture over all cones that contain it,

    q(ω) = Σ_j c_j · [ω in cone_j] / (2π (1 − cos θ_j)),

which stays correct where cones overlap.
"""

import numpy as np

from .sampling import orthonormal_basis, to_world, uniform_cone


def _cones(origin, centers, radii):
    to_c = centers[None, :, :] - origin[:, None, :]
    dist = np.linalg.norm(to_c, axis=2)
    axis = to_c / np.maximum(dist, 1e-300)[:, :, None]
    inside = dist <= radii[None, :]
    sin2 = np.minimum(1.0, (radii[None, :] / np.maximum(dist, 1e-300)) ** 2)
    cos_max = np.where(inside, -1.0, np.sqrt(1.0 - sin2))
    return axis, cos_max


def aim_at_spheres(origin, centers, radii, rng):
    """Directions aimed at a set of bounding spheres, with their density.

    Parameters
    ----------
    origin : ndarray of shape (N, 3)
        Where the photons start.
    centers : ndarray of shape (K, 3)
    radii : ndarray of shape (K,)
    rng : numpy.random.Generator

    Returns
    -------
    direction : ndarray of shape (N, 3)
        Unit directions, each inside the cone of at least one sphere.
    pdf : ndarray of shape (N,)
        The aiming density ``q(ω)`` over solid angle.
    """
    n = len(origin)
    axis, cos_max = _cones(origin, centers, radii)
    solid = 2.0 * np.pi * (1.0 - cos_max)
    choice_p = solid / solid.sum(axis=1, keepdims=True)
    # Pick a sphere per photon by inverting the cumulative choice probabilities.
    pick = (rng.random(n)[:, None] > np.cumsum(choice_p, axis=1)).sum(axis=1)
    pick = np.minimum(pick, len(radii) - 1)
    rows = np.arange(n)
    uv = rng.random((n, 2))
    direction = to_world(uniform_cone(uv[:, 0], uv[:, 1], cos_max[rows, pick]), axis[rows, pick])
    in_cone = np.einsum("nkj,nj->nk", axis, direction) >= cos_max - 1e-12
    pdf = (choice_p / solid * in_cone).sum(axis=1)
    return direction, pdf


def aim_parallel(direction, center, radius, centers, radii, n, rng):
    """Starting points of parallel (sun) photons aimed at a set of bounding spheres.

    The sun's photons start uniformly on a disk of ``radius`` (density ``1 / (π R²)``);
    aimed ones start on the smaller disks that the spheres project onto it, chosen with
    probability proportional to their area.

    Parameters
    ----------
    direction : ndarray of shape (3,)
        Unit direction of travel of the sunlight.
    center : ndarray of shape (3,)
    radius : float
        The scene's bounding sphere, whose disk the sun's photons cross.
    centers : ndarray of shape (K, 3)
    radii : ndarray of shape (K,)
    n : int
    rng : numpy.random.Generator

    Returns
    -------
    origin : ndarray of shape (n, 3)
    weight : ndarray of shape (n,)
        ``p / q``: the factor for each photon's power relative to an unaimed sun photon.
    """
    # The sun's one direction for every photon: the sky's aiming, with equal directions.
    direction = np.broadcast_to(np.asarray(direction, dtype=float), (n, 3))
    return aim_parallel_each(direction, center, radius, centers, radii, rng)


def aim_parallel_each(direction, center, radius, centers, radii, rng):
    """:func:`aim_parallel` for a direction per photon (the sky's caustic photons).

    Photon i crosses the disk of ``radius`` across ``direction[i]`` (density ``1 / (π R²)``
    there); aimed, it starts on one of the disks the specular spheres project onto it,
    picked in proportion to their area, with density q = Σ over the disks holding it.

    Returns
    -------
    origin : ndarray of shape (n, 3)
    weight : ndarray of shape (n,)
        ``p / q``.
    """
    n = len(direction)
    t, b = orthonormal_basis(direction)
    rel = centers - center
    proj = np.stack([t @ rel.T, b @ rel.T], axis=2)  # (n, K, 2)
    area = np.pi * radii**2
    choice_p = area / area.sum()
    pick = np.minimum((rng.random(n)[:, None] > np.cumsum(choice_p)).sum(axis=1), len(radii) - 1)
    uv = rng.random((n, 2))
    rr = radii[pick] * np.sqrt(uv[:, 0])
    phi = 2 * np.pi * uv[:, 1]
    rows = np.arange(n)
    xy = proj[rows, pick] + np.stack([rr * np.cos(phi), rr * np.sin(phi)], axis=1)
    inside = ((xy[:, None, :] - proj) ** 2).sum(axis=2) <= radii[None] ** 2 * (1 + 1e-12)
    q = (inside * (choice_p / area)[None]).sum(axis=1)
    origin = center + xy[:, :1] * t + xy[:, 1:] * b - 1.01 * radius * direction
    return origin, (1.0 / (np.pi * radius**2)) / q
