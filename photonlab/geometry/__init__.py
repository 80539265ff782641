"""Batched ray casting: every query takes whole arrays of rays, never one ray at a time.

- :mod:`.triangles` a brute-force kernel for small triangle sets (the Cornell box),
- :mod:`.bvh` a bounding volume hierarchy for meshes of many triangles,
- :mod:`.spheres` analytic spheres,
- :class:`SceneGeometry` the closest hit over all of a scene's surfaces, built once per
  scene by :func:`scene_geometry`.
"""

from dataclasses import dataclass

import numpy as np

from .spheres import intersect_spheres


def take_rows(a, rows):
    """``a[rows]`` for an array of shape (n,) or (n, 3), the rows column-major.

    The photon tracer keeps its (n, 3) arrays column by column (``order="F"``): NumPy then
    runs each operation over three long contiguous columns instead of n rows of three,
    several times faster. ``np.take`` keeps that layout and is faster than ``a[rows]``.

    Parameters
    ----------
    a : ndarray of shape (n,) or (n, 3)
    rows : ndarray of shape (m,) int

    Returns
    -------
    ndarray of shape (m,) or (m, 3)
    """
    if a.ndim == 1:
        return a.take(rows)
    return a.T.take(rows, axis=1).T


def put_rows(a, rows, values):
    """``a[rows] = values`` for arrays of shape (n, 3), one column at a time (twice as fast
    as NumPy's assignment of rows of three).

    Parameters
    ----------
    a : ndarray of shape (n, 3)
        Written in place.
    rows : ndarray of shape (m,) int
    values : ndarray of shape (m, 3)
    """
    for k in range(a.shape[1]):
        column = a[:, k]
        column[rows] = values[:, k]


@dataclass
class Hit:
    """The closest hits of a batch of N rays (entries of missed rays are undefined).

    Attributes
    ----------
    t : ndarray of shape (N,)
        Distance along the ray, ``inf`` where it missed.
    primitive : ndarray of shape (N,) int
        Triangles are ``0..T-1``, spheres ``T..T+S-1``; ``-1`` where the ray missed.
    point : ndarray of shape (N, 3)
    normal : ndarray of shape (N, 3)
        The geometric unit normal, outward for spheres, ``e1 × e2`` for triangles; not
        flipped towards the ray.
    material : ndarray of shape (N,) int
    """

    t: np.ndarray
    primitive: np.ndarray
    point: np.ndarray
    normal: np.ndarray
    material: np.ndarray

    @property
    def hit(self):
        return self.primitive >= 0


def scene_geometry(scene):
    """The ray-casting structure of ``scene``: built on first use, then kept in its cache.

    Parameters
    ----------
    scene : Scene

    Returns
    -------
    SceneGeometry
    """
    if "geometry" not in scene._cache:
        scene._cache["geometry"] = SceneGeometry(scene)
    return scene._cache["geometry"]


class SceneGeometry:
    """The ray-casting view of a :class:`~photonlab.scenes.Scene`.

    Triangles go to :func:`~photonlab.geometry.bvh.make_accelerator` (brute force when
    there are few, a BVH when there are many); spheres are intersected analytically.
    """

    def __init__(self, scene):
        from .bvh import make_accelerator

        tri = scene.triangles
        self.n_triangles = len(tri)
        self.accelerator = make_accelerator(tri[:, 0], tri[:, 1], tri[:, 2]) if len(tri) else None
        n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]) if len(tri) else np.zeros((0, 3))
        length = np.linalg.norm(n, axis=1, keepdims=True)
        self.triangle_normal = n / np.where(length > 0, length, 1.0)
        self.sphere_center = scene.sphere_center
        self.sphere_radius = scene.sphere_radius
        self.material = np.concatenate([scene.triangle_material, scene.sphere_material]).astype(np.int64)
        self.object = np.concatenate([scene.triangle_object, scene.sphere_object]).astype(np.int64)
        # Rays start off the surface they leave by the floating-point error of the points of
        # this scene (see offset_origin). Every coordinate that enters a hit (vertices,
        # sphere centres, ray origins up to the sun's disk beyond the bounding sphere, hit
        # points) is at most `magnitude` in size, per axis.
        lo, hi = scene.bounds
        center, radius = scene.bounding_sphere
        self.magnitude = np.maximum(np.abs(lo), np.abs(hi)) + 2.5 * radius
        self.error = ERROR_GAMMA * self.magnitude
        # Kept for callers that ask for a length below which nothing is resolved: the
        # rounding error of a coordinate here, never a fraction of the scene's size.
        self.epsilon = float(self.error.max())

    def intersect(self, origin, direction, t_max=None):
        """Closest hit of each ray.

        Parameters
        ----------
        origin, direction : ndarray of shape (N, 3)
            ``direction`` should be unit length, so ``t`` is a distance.
        t_max : ndarray of shape (N,), optional
            Only hits closer than this count (shadow rays).

        Returns
        -------
        Hit
        """
        origin = np.asarray(origin, dtype=float)
        direction = np.asarray(direction, dtype=float)
        t, prim = self.closest_hit(origin, direction, t_max)
        hit = prim >= 0
        point = origin + direction * np.where(hit, t, 0.0)[:, None]
        safe = np.where(hit, prim, 0)
        if len(self.sphere_radius) == 0:
            normal = np.take(self.triangle_normal, safe, axis=0)
        else:
            normal = np.zeros((len(origin), 3))
            rows = np.flatnonzero(hit)
            normal[rows] = self.normal_at(np.take(prim, rows), np.take(point, rows, axis=0))
        material = np.where(hit, np.take(self.material, safe), -1)
        return Hit(t, prim, point, normal, material)

    def closest_hit(self, origin, direction, t_max=None):
        """Distance to each ray's closest hit and what it hit, no more: the photon tracer's
        query, which needs hit points, normals and materials only for the rays that hit.

        Parameters
        ----------
        origin, direction : ndarray of shape (N, 3)
        t_max : ndarray of shape (N,), optional

        Returns
        -------
        t : ndarray of shape (N,)
            ``inf`` where the ray missed.
        primitive : ndarray of shape (N,) int
            As :attr:`Hit.primitive`: triangles first, then spheres; ``-1`` for a miss.
        """
        n = len(origin)
        if self.accelerator is not None:
            t, prim = self.accelerator.intersect(origin, direction, t_max)
        else:
            t, prim = np.full(n, np.inf), np.full(n, -1, dtype=np.int64)
        if len(self.sphere_radius):
            ts, si = intersect_spheres(origin, direction, self.sphere_center, self.sphere_radius)
            if t_max is not None:
                ts = np.where(ts < t_max, ts, np.inf)
            closer = ts < t
            t = np.where(closer, ts, t)
            prim = np.where(closer, si + self.n_triangles, prim)
        return t, prim

    def normal_at(self, primitive, point):
        """The geometric unit normals (as :attr:`Hit.normal`) at points on primitives.

        Parameters
        ----------
        primitive : ndarray of shape (N,) int
            Primitives hit, every one ``>= 0``.
        point : ndarray of shape (N, 3)
            The hit points.

        Returns
        -------
        ndarray of shape (N, 3)
            Column-major, as the tracer keeps its arrays (see :func:`take_rows`).
        """
        if len(self.sphere_radius) == 0:
            return take_rows(self.triangle_normal, primitive)
        sphere = primitive >= self.n_triangles
        if self.n_triangles:
            normal = take_rows(self.triangle_normal, np.where(sphere, 0, primitive))
        else:
            normal = np.empty((len(primitive), 3), order="F")
        if sphere.any():
            rows = np.flatnonzero(sphere)
            s = np.take(primitive, rows) - self.n_triangles
            put_rows(normal, rows, (take_rows(point, rows) - take_rows(self.sphere_center, s))
                     / self.sphere_radius[s, None])
        return normal

    def occluded(self, origin, direction, t_max):
        """Whether each ray meets any surface before ``t_max``: the shadow-ray query.

        Cheaper than :meth:`intersect` for a mesh: a ray is done at the first surface found
        in front of ``t_max``, and no hit point or normal is computed.

        Parameters
        ----------
        origin, direction : ndarray of shape (N, 3)
        t_max : float or ndarray of shape (N,)

        Returns
        -------
        ndarray of shape (N,) bool
        """
        origin = np.asarray(origin, dtype=float)
        direction = np.asarray(direction, dtype=float)
        t_max = np.broadcast_to(np.asarray(t_max, dtype=float), (len(origin),))
        blocked = np.zeros(len(origin), dtype=bool)
        if len(self.sphere_radius):
            ts, _ = intersect_spheres(origin, direction, self.sphere_center, self.sphere_radius)
            blocked = ts < t_max
        if self.accelerator is not None:
            rest = np.flatnonzero(~blocked)
            if len(rest):
                # (np.take gathers rows two to three times faster than origin[rest].)
                blocked[rest] = self.accelerator.occluded(np.take(origin, rest, axis=0), np.take(direction, rest, axis=0),
                                                          np.take(t_max, rest))
        return blocked

    def offset_origin(self, point, normal, direction):
        """Move ray origins off the surface, to the side ``direction`` leaves into.

        A ray that starts exactly on its surface may hit that surface again at t ≈ 0
        through round-off ("shadow acne"). Following pbrt-v4 (Pharr, Jakob and Humphreys,
        *Physically Based Rendering*, 4th ed., 6.8.6) the origin moves along the normal by
        the floating-point error of the point projected on the normal,
        ``d = Σ_i |n_i| δ_i``, and then one more ULP away in every coordinate. Here the
        error bound is ``δ_i = γ_64 · M_i`` (``γ_n = n ε / (1 − n ε)``, ε the unit round-off):
        ``M_i`` bounds every coordinate that enters a hit (vertices, ray origins, ray
        lengths), and each of the few dozen operations from the scene's numbers to a hit
        point, or to the sign of a ray/plane or ray/sphere test from an offset origin,
        errs by at most ε times such a number. So the offset is a few 1e-15 of the scene's
        coordinates: a 5 mm room in a 1 km scene and a sub-millimetre detail keep their
        surfaces, where an offset of a fixed fraction of the scene's size would step
        through them.

        Parameters
        ----------
        point, normal, direction : ndarray of shape (N, 3)

        Returns
        -------
        ndarray of shape (N, 3)
        """
        # Coordinate by coordinate (columns of the (N, 3) arrays): as fast for every layout
        # of the arrays, a light's normal broadcast to all its photons included.
        columns = range(3)
        side = np.sign(sum(normal[:, i] * direction[:, i] for i in columns))
        d = sum(np.abs(normal[:, i]) * self.error[i] for i in columns)
        moved = np.empty_like(point)
        for i in columns:
            offset = d * side * normal[:, i]
            # One ULP further from the surface, so rounding the sum towards the surface
            # cannot undo it.
            moved[:, i] = next_float(point[:, i] + offset, np.sign(offset))
        return moved


def next_float(x, step):
    """The neighbouring float of ``x`` on the side of ``step``: ``np.nextafter(x, x + step)``.

    The bits of a float read as an integer count its ULPs away from zero, so adding ±1 to
    them gives a neighbour: +1 moves away from zero, -1 towards it (pbrt-v4's
    ``NextFloatUp`` and ``NextFloatDown``). Only a zero needs care: its neighbours lie
    across the sign. Several times faster than ``np.nextafter``, which NumPy runs through the
    C library one number at a time.

    Parameters
    ----------
    x : ndarray of shape (N,)
        Finite floats.
    step : ndarray of shape (N,)
        -1, 0 or 1: the direction to move in (0 keeps ``x``).

    Returns
    -------
    ndarray of shape (N,)
    """
    away_from_zero = np.sign(step * x)
    out = (x.view(np.int64) + away_from_zero.astype(np.int64)).view(np.float64)
    # 0 and -0 move to the smallest subnormal on the side of the step.
    zero = x == 0
    if zero.any():
        out[zero] = step[zero] * np.finfo(np.float64).smallest_subnormal
    return out


#: n of the error bound γ_n of offset_origin: generous for the ~10 operations of a hit point
#: and the ~10 of a ray/plane or ray/sphere test, each of which errs by ε times a
#: coordinate no larger than the bound M.
ERROR_N = 64
_EPS = np.finfo(float).eps / 2
ERROR_GAMMA = ERROR_N * _EPS / (1 - ERROR_N * _EPS)
