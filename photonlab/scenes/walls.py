"""Point lights on walls (docs/scene-format.md, "lights"): the planes a light touches and
its photons turned into the open side.

These functions read the scene's data and cast rays through the ``geom`` they are given
(:func:`photonlab.geometry.scene_geometry`), so the scenes layer never imports the
geometry above it. Results are cached in the scene's cache, per light position.
"""

import numpy as np


def touching_planes(scene, geom, position):
    """The planes a point light at ``position`` lies on, each as the unit normal of its open side.

    A light exactly on a wall (or within ``1e-9`` of the scene's size of it) cannot shine
    into the wall: its photons would cross it at t ≈ 0 and leave a closed room. Probe rays
    in the 26 directions of a cube's faces, edges and corners find every surface that
    touches the light. Which side is open is not in the geometry of one sheet (a room's
    floor is a single two-sided quad), so it is the side facing the centre of the scene's
    bounds: the inside of a room's walls, the top of the ground. Computed once per light.

    Parameters
    ----------
    scene : Scene
    geom : SceneGeometry
        The scene's ray caster (:func:`photonlab.geometry.scene_geometry`).
    position : ndarray of shape (3,)

    Returns
    -------
    ndarray of shape (k, 3)
        ``k`` (usually 0, 1 on a wall, 2 or 3 in a corner) open-side normals.
    """
    key = ("touching", tuple(np.asarray(position, float)))
    if key in scene._cache:
        return scene._cache[key]
    axes = np.array([(x, y, z) for x in (-1, 0, 1) for y in (-1, 0, 1) for z in (-1, 0, 1) if (x, y, z) != (0, 0, 0)],
                    dtype=float)
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    # Each probe starts a hair behind the light, so that a surface through the light (at
    # t = 0, which casts do not count) is found at t ≈ reach.
    reach = 1e-9 * scene.scale
    origin = np.asarray(position, float) - reach * axes
    hit = geom.intersect(origin, axes)
    near = hit.hit & (hit.t <= 2 * reach)
    center = scene.bounding_sphere[0]
    planes = []
    for n, d in zip(hit.normal[near], axes[near]):
        toward = float(n @ (center - position))
        n = n * (np.sign(toward) if toward != 0 else -np.sign(n @ d))
        if not any(abs(n @ m) > 1 - 1e-9 for m in planes):
            planes.append(n)
    out = np.array(planes, dtype=float).reshape(-1, 3)
    scene._cache[key] = out
    return out


def _perpendicular(planes):
    """bool: the touching planes meet at right angles (or there is at most one)."""
    g = planes @ planes.T
    return bool(np.all(np.abs(g - np.diag(np.diag(g))) < 1e-9))


def _sphere_quadrature(count=1 << 20):
    """``count`` near-uniform unit directions (a spherical Fibonacci lattice), each standing
    for ``4π / count`` sr: a deterministic rule whose error on a cone bounded by great
    circles is about 1e-5 of its solid angle at this count."""
    i = np.arange(count) + 0.5
    z = 1.0 - 2.0 * i / count
    phi = np.pi * (3.0 - np.sqrt(5.0)) * i
    r = np.sqrt(1.0 - z * z)
    return np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=1)


def open_fraction(scene, geom, position, density, key):
    """The share of a light's own directional ``density`` that points into the open side
    of the planes it touches, ``∫_open p dω / ∫ p dω``, by :func:`_sphere_quadrature`
    (cached per light under ``key``); in closed form for an isotropic light. Rejection of
    the closed directions divides by it."""
    cache_key = ("open_fraction", tuple(np.asarray(position, float)), key)
    if cache_key in scene._cache:
        return scene._cache[cache_key]
    planes = touching_planes(scene, geom, position)
    w = _sphere_quadrature()
    p = density(w)
    inside = np.all(w @ planes.T > 0, axis=1)
    frac = float(p[inside].sum() / p.sum()) if p.sum() > 0 else 1.0
    if key == "isotropic" and len(planes) in (2, 3):
        # Exact for an isotropic light: the open cone of two planes is a lune of area 2α,
        # of three a spherical triangle of area α₁₂ + α₁₃ + α₂₃ − π (Girard), with α the
        # open dihedral angles π − acos(n_i · n_j). Girard holds only if all three planes
        # bound the cone; the quadrature says whether they do.
        alpha = [np.pi - np.arccos(np.clip(planes[i] @ planes[j], -1.0, 1.0))
                 for i in range(len(planes)) for j in range(i + 1, len(planes))]
        exact = (2 * alpha[0] if len(planes) == 2 else sum(alpha) - np.pi) / (4 * np.pi)
        if abs(exact - frac) < 1e-3:
            frac = float(exact)
    scene._cache[cache_key] = frac
    return frac


def open_side(scene, geom, position, direction, density=None, key=None):
    """Turn a point light's photons away from the surfaces it lies on.

    - One plane, or planes at right angles (a room's edges and corners): each photon
      heading into a touching plane is mirrored about it, so the whole flux leaves into the
      open side; the directions stay uniform there, with ``2^k`` times the density for k
      planes. Exact, and no photon is lost.
    - Planes at any other angle (a light on the edge of a wedge): mirror images of the open
      cone no longer tile the sphere, so the photons into a closed side are dropped (weight
      0) and the others carry ``1 / f`` of their power, ``f`` the open share of the light's
      density (:func:`open_fraction`). Exact for a point light; for a spot light up to the
      quadrature of ``f`` (about 1e-5).

    The open side is the intersection of the planes' open half spaces (see
    :func:`touching_planes`): right for a light in a concave edge or corner, not for a light
    on a convex edge (the outside of a box), whose open side is their union.

    Parameters
    ----------
    scene : Scene
    geom : SceneGeometry
    position : ndarray of shape (3,)
    direction : ndarray of shape (n, 3)
    density : callable, optional
        The light's own directional density (see :func:`open_density`); needed only for
        planes that are not perpendicular (isotropic if not given).
    key : hashable, optional
        Names the density in the cache of :func:`open_fraction`.

    Returns
    -------
    origin, direction : ndarray of shape (n, 3)
        Origins moved off the planes to the open side (by the floating-point error bound),
        and the turned directions.
    weight : ndarray of shape (n,)
        Factor on each photon's power: 1 with mirroring, else ``1_open / f``.
    """
    planes = touching_planes(scene, geom, position)
    origin = np.broadcast_to(np.asarray(position, float), direction.shape).copy()
    weight = np.ones(len(direction))
    if _perpendicular(planes):
        for n in planes:
            cos = direction @ n
            direction = np.where((cos < 0)[:, None], direction - 2.0 * cos[:, None] * n, direction)
    else:
        if density is None:
            density, key = isotropic_density, "isotropic"
        f = open_fraction(scene, geom, position, density, key)
        weight = np.all(direction @ planes.T > 0, axis=1) / f
    for n in planes:
        origin = geom.offset_origin(origin, np.broadcast_to(n, origin.shape), np.broadcast_to(n, origin.shape))
    return origin, direction, weight


def isotropic_density(w):
    """A point light's own directional density, ``1 / (4π)`` per steradian (w (m, 3))."""
    return np.full(len(w), 1.0 / (4 * np.pi))


def open_density(scene, geom, position, towards, density, key=None):
    """A point light's directional density after :func:`open_side` turned its photons.

    With mirroring, a direction ω into the open side receives the photons first emitted
    along ω and along each of its mirror images in the touching planes, so its density is
    the sum of ``density`` over them; with planes that are not perpendicular it is
    ``density / f`` in the open side. Directions into a plane receive none.

    Parameters
    ----------
    scene : Scene
    geom : SceneGeometry
        Casts the probe rays of :func:`touching_planes`.
    position : ndarray of shape (3,)
    towards : ndarray of shape (m, 3)
        Unit directions from the light.
    density : callable
        ``density(directions (m, 3)) -> (m,)``: the light's own density (per steradian,
        or any quantity proportional to it, such as the intensity over the flux).
    key : hashable, optional
        Names the density in the cache of :func:`open_fraction` (the same as for
        :func:`open_side`).

    Returns
    -------
    ndarray of shape (m,)
    """
    planes = touching_planes(scene, geom, position)
    if len(planes) == 0:
        return density(towards)
    open_ = np.all(towards @ planes.T > 0, axis=1)
    if not _perpendicular(planes):
        return density(towards) * open_ / open_fraction(scene, geom, position, density, key)
    total = np.zeros(len(towards))
    for signs in range(2 ** len(planes)):
        image = towards
        for i, n in enumerate(planes):
            if signs >> i & 1:
                image = image - 2.0 * (image @ n)[:, None] * n
        total += density(image)
    return total * open_
