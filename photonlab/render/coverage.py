"""How much of a photon estimate's disc lies on its own surface (boundary bias).

Jensen's estimate divides the photons' flux by the area of the disc they were found in,
π r². Where the disc reaches past the end of its surface, part of it can hold no photon:

- at an open edge (the front of the Cornell box, the top edge of a block), the surface stops;
- in a corner, where a floor meets a wall, the part of the floor's disc behind the wall is
  not floor;
- under an object that stands on the surface, photons cannot land.

There the estimate is too dark by the fraction of the disc that is missing: at the foot of a
wall, half the disc lies behind it and the estimate is half the irradiance. With the covered
fraction ``c`` of the disc D,

    E(x) ≈ Σ_p Φ_p / (c π r²),    c = |D ∩ S(x)| / |D|,

where S(x) is the part of x's own surface that x sees along it: the photons the estimate
keeps (:func:`photonlab.render.estimate.on_surface`) can only lie there.

``c`` is measured by probes: M points y_j spread evenly over the disc (a Fibonacci spiral at
radii ``r √((j + ½) / M)``, turned by a random angle per point, so that a straight edge is
met at every angle). A probe counts when both hold:

- *the surface is there*: a ray from ``h_j`` above y_j along −n meets a surface within ``2 h_j``,
  ``h_j = PLANE_SLOPE · |y_j − x|``, the slab the estimate takes photons from;
- *nothing is in between*: the segment from x to ``h_j`` above y_j meets no surface (a wall,
  an object on the floor).

Where the second test fails the disc reaches into a crease, where the irradiance changes on a
scale smaller than the disc: the corrected estimate is then the mean over the part of the disc
away from the crease, which is brighter than at the crease (see :class:`.gather.PrecomputedIrradiance`,
which gathers at such points instead).
"""

import numpy as np

from ..stages.sampling import orthonormal_basis
from .estimate import PLANE_SLOPE

GOLDEN_ANGLE = np.pi * (3.0 - np.sqrt(5.0))


def disc_probes(n_points, probes, rng):
    """Probe positions in the unit disc: a Fibonacci spiral turned at random for each point.

    Parameters
    ----------
    n_points, probes : int
    rng : numpy.random.Generator

    Returns
    -------
    ndarray of shape (n_points, probes, 2)
        Equal areas of the disc hold equally many probes (radius ``√((j + ½) / M)``).
    """
    j = np.arange(probes) + 0.5
    rho = np.sqrt(j / probes)
    angle = j * GOLDEN_ANGLE + rng.uniform(0.0, 2.0 * np.pi, (n_points, 1))
    return np.stack([rho * np.cos(angle), rho * np.sin(angle)], axis=-1)


def disc_coverage(geom, point, normal, radius, rng, probes=16):
    """The fraction of each estimate's disc on the point's own surface, and whether it meets another.

    Parameters
    ----------
    geom : photonlab.geometry.SceneGeometry
    point : ndarray of shape (m, 3)
        Points on surfaces (as exact as the scene gives them: a probe's segment starts here).
    normal : ndarray of shape (m, 3)
        Unit normals, on the side the estimate is for.
    radius : ndarray of shape (m,)
        The discs' radii ``r``.
    rng : numpy.random.Generator
    probes : int
        Probes per disc (two rays each, at most).

    Returns
    -------
    coverage : ndarray of shape (m,)
        ``c``, in steps of ``1 / probes``; 1 where ``r`` is 0.
    crease : ndarray of shape (m,) bool
        Whether a probe's segment met another surface.
    """
    m = len(point)
    if m == 0 or probes < 1:
        return np.ones(m), np.zeros(m, dtype=bool)
    uv = disc_probes(m, probes, rng)
    tangent, bitangent = orthonormal_basis(normal)
    r = np.asarray(radius, dtype=float)[:, None]
    offset = r[..., None] * (uv[..., :1] * tangent[:, None] + uv[..., 1:] * bitangent[:, None])
    height = PLANE_SLOPE * r * np.linalg.norm(uv, axis=-1)
    above = (point[:, None] + offset + height[..., None] * normal[:, None]).reshape(-1, 3)
    origin = np.repeat(geom.offset_origin(point, normal, normal), probes, axis=0)
    segment = above - origin
    length = np.linalg.norm(segment, axis=1)
    ok = length > 0
    blocked = np.zeros(m * probes, dtype=bool)
    blocked[ok] = geom.occluded(origin[ok], segment[ok] / length[ok, None], length[ok])
    there = np.zeros(m * probes, dtype=bool)
    rows = np.flatnonzero(~blocked & ok)
    down = -np.repeat(normal, probes, axis=0)[rows]
    there[rows] = geom.occluded(above[rows], down, 2.0 * height.ravel()[rows])
    coverage = there.reshape(m, probes).mean(axis=1)
    flat = r[:, 0] <= 0
    coverage[flat] = 1.0
    return coverage, blocked.reshape(m, probes).any(axis=1) & ~flat
