"""The photon map: stored photons plus a nearest-neighbour search structure.

A photon map (Jensen 2001, ch. 5-6) is the list of photons left behind by
the photon-tracing pass.  Each photon records *where* it landed, *which way
it was travelling*, and *how much flux* it carries.  The rendering pass then
asks, at every shaded point, for the ``k`` photons nearest to it, and
estimates the reflected radiance from their flux.

:class:`PhotonMap` keeps every photon as one 24-byte record, as Jensen does
(:mod:`~photonlab.photonmap.packing`: float32 position, RGBE power, θ/φ bytes
for the direction and the normal), and decodes only the rows a query reads:
``photon_map.power[index]`` decodes those photons' power.  It answers the
nearest-neighbour questions with one of two interchangeable backends:

``"kdtree"``
    :class:`~photonlab.photonmap.kdtree.BalancedKDTree`, Jensen's balanced
    kd-tree searched in batches in NumPy.  To learn how the search works, read
    :mod:`~photonlab.photonmap.jensen_kdtree`, the same tree written plainly.
``"ckdtree"``
    :class:`scipy.spatial.cKDTree`, compiled C++.  Use it when you want
    speed.  Both return the same answers, so you can switch freely.
"""

import time

import numpy as np

from .kdtree import BalancedKDTree
from .packing import DECODERS, pack_photons
from .validate import _as_points, _check_k, _check_radius, _squared_distance

__all__ = ["PhotonMap", "PhotonRows", "PackedColumn", "BACKENDS", "benchmark_knn"]

#: Names accepted by the ``backend`` argument of :class:`PhotonMap`.
BACKENDS = ("ckdtree", "kdtree")


def _as_attribute(name, array, n):
    """Validate a per-photon (n, 3) attribute array: finite, one row per photon."""
    out = _as_points(name, array)
    if len(out) != n:
        raise ValueError(
            f"{name} must have one row per photon: position has {n} rows "
            f"but {name} has {len(out)}."
        )
    return out


class PackedColumn(np.lib.mixins.NDArrayOperatorsMixin):
    """One attribute of a map's packed photons, read like an array, decoded when read.

    ``column[rows]`` decodes only the records of ``rows`` (any NumPy index: an int, a
    slice, a mask, an (m, k) array of photon indices), so a radiance estimate decodes the
    k photons it sums and no float copy of the whole map is kept. Everything else an array
    does (``np.asarray(column)``, ``column.sum(axis=0)``, ``column * 2``) works on the
    whole column, decoded for that call.

    Parameters
    ----------
    records : ndarray of PHOTON_DTYPE, shape (n,)
    field : str
        A field of the records: ``"position"``, ``"direction"``, ``"power"``,
        ``"normal"``, ``"surface"``.
    """

    def __init__(self, records, field):
        self.records, self.field = records, field
        vector = records.dtype[field].shape != ()
        self.shape = (len(records), 3) if vector else (len(records),)
        self.ndim = len(self.shape)
        self.dtype = np.dtype(np.float64 if vector else np.int64)

    def __len__(self):
        return self.shape[0]

    def __getitem__(self, key):
        rows, rest = (key[0], key[1:]) if isinstance(key, tuple) else (key, ())
        if isinstance(rows, np.ndarray) and rows.dtype.kind in "iu":
            # The estimate's (m, k) photon indices: take() gathers them several times
            # faster than fancy indexing does, and it gathers whole records, then the field.
            # On the field's own view (strided, one column of the records) take() first
            # copies the whole column of the map: 26 times slower for k = 50 on 1.8 M photons.
            raw = self.records.take(rows, axis=0)[self.field]
        else:
            raw = self.records[self.field][rows]
        out = DECODERS[self.field](raw)
        if rest:
            # The row index may have added axes ((m, k) indices): keep those, then the rest.
            out = out[(slice(None),) * (out.ndim - self.ndim + 1) + rest]
        return out

    def __array__(self, dtype=None, copy=None):
        out = DECODERS[self.field](self.records[self.field])
        return out if dtype is None else out.astype(dtype)

    def __array_ufunc__(self, ufunc, method, *inputs, **kwargs):
        inputs = tuple(np.asarray(a) if isinstance(a, PackedColumn) else a for a in inputs)
        return getattr(ufunc, method)(*inputs, **kwargs)

    def __getattr__(self, name):
        # Array methods (sum, mean, copy, ...) of the decoded column. Private names are not
        # forwarded: unpickling looks some up before __init__ has run.
        if name.startswith("_") or name in ("records", "field"):
            raise AttributeError(name)
        return getattr(np.asarray(self), name)

    def __repr__(self):
        return f"PackedColumn({self.field!r}, shape={self.shape})"


class PhotonRows:
    """Some photons of a map, gathered once (:meth:`PhotonMap.take`); each field decoded when
    first read, and kept."""

    def __init__(self, records, has_normal, has_surface):
        self.records, self._has = records, {"normal": has_normal, "surface": has_surface}

    def __len__(self):
        return len(self.records)

    def __getattr__(self, name):
        if name not in DECODERS or name == "bounces":
            raise AttributeError(name)
        value = DECODERS[name](self.records[name]) if self._has.get(name, True) else None
        # Kept as an attribute: the next read finds it without calling __getattr__ again.
        setattr(self, name, value)
        return value


class PhotonMap:
    """Photons stored for radiance estimation, with k-nearest-neighbour search.

    Parameters
    ----------
    position : array_like, shape (n, 3)
        Where each photon hit a surface.  Kept as float32, Jensen's
        ``float x, y, z`` (7 significant digits).
    direction : array_like, shape (n, 3)
        Direction each photon was *travelling* when it arrived (pointing
        into the surface, i.e. the negative of the usual "incoming
        direction" ``omega_i`` that points away from the surface).  Kept as
        Jensen's θ/φ bytes: a unit vector within 1.05° of the given
        direction (a zero vector stays zero).
    power : array_like, shape (n, 3)
        RGB flux carried by each photon, in watts, ``>= 0``.  Kept as RGBE,
        dithered: unbiased, every channel within 1/127.5 of the photon's largest.
    backend : {"ckdtree", "kdtree"}, optional
        Nearest-neighbour structure.  ``"ckdtree"`` (default) is SciPy's
        compiled tree; ``"kdtree"`` is this package's NumPy implementation
        of Jensen's balanced kd-tree.
    normal : array_like, shape (n, 3), optional
        The surface normal at each photon, on the side it arrived from,
        kept like ``direction``.  It lets the radiance estimate leave out
        photons on other surfaces (a wall meeting the floor).
    surface : array_like, shape (n,) int, optional
        The object each photon was stored on (``-1 ... 32767``).

    Attributes
    ----------
    records : ndarray of PHOTON_DTYPE, shape (n,)
        The photons, 24 bytes each (:mod:`~photonlab.photonmap.packing`).
        Read-only, because the search structure indexes into them.
    position, direction, power : PackedColumn, shape (n, 3)
        The records' fields, decoded to float64 when read: ``power[index]``
        decodes those rows only.
    normal : PackedColumn of shape (n, 3), or None
    surface : PackedColumn of shape (n,) (int64), or None
    backend : str
        The backend in use.
    tree : BalancedKDTree or scipy.spatial.cKDTree
        The search structure itself, for the curious.  It holds the stored
        (float32) positions as float64, so the neighbours found are those of
        the photons as stored.

    Raises
    ------
    ValueError
        If an array does not have shape (n, 3), the three arrays disagree on
        ``n``, any value is NaN or infinite, a power is negative, or
        ``backend`` is unknown.

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> n = 1000
    >>> pm = PhotonMap(rng.random((n, 3)), -np.tile([0, 0, 1.0], (n, 1)),
    ...                np.full((n, 3), 1.0 / n), backend="kdtree")
    >>> len(pm), pm.records.itemsize
    (1000, 24)
    >>> dist2, index = pm.nearest(np.array([[0.5, 0.5, 0.5]]), k=20,
    ...                           max_radius=0.2)
    >>> flux = pm.power[index[index >= 0]].sum(axis=0)   # padding is -1
    """

    def __init__(self, position, direction, power, backend="ckdtree", normal=None, surface=None):
        if backend not in BACKENDS:
            raise ValueError(
                f"unknown backend {backend!r}; choose one of {BACKENDS}."
            )
        position = _as_points("position", position)
        n = len(position)
        direction = _as_attribute("direction", direction, n)
        power = _as_attribute("power", power, n)
        normal = None if normal is None else _as_attribute("normal", normal, n)
        # The object each photon was stored on: an estimate for a point of one object then
        # never takes photons of another (the wall's far side, the ground under a floor).
        surface = None if surface is None else np.asarray(surface).reshape(n)
        self.records = pack_photons(position, direction, power, normal, surface)
        self.records.flags.writeable = False
        self.position, self.direction, self.power = (PackedColumn(self.records, f)
                                                     for f in ("position", "direction", "power"))
        self.normal = None if normal is None else PackedColumn(self.records, "normal")
        self.surface = None if surface is None else PackedColumn(self.records, "surface")
        self.backend = backend
        # Both trees search the photons as stored (float32 positions, in float64: exact).
        stored = np.asarray(self.position)
        if backend == "kdtree":
            self.tree = BalancedKDTree(stored)
        else:
            # SciPy is imported here, not with the module: writing a photon-map file
            # (photonlab trace) needs no tree, and importing scipy.spatial costs a third
            # of a second.
            from scipy.spatial import cKDTree

            self.tree = cKDTree(stored)

    def __len__(self):
        return len(self.records)

    def __repr__(self):
        return f"PhotonMap(n={len(self)}, backend={self.backend!r})"

    def take(self, index):
        """The photons ``index``, gathered once, read like the map: ``pm.take(i).power``.

        A radiance estimate reads four fields of the same photons. ``pm.power[i]`` and
        ``pm.direction[i]`` each gather the photons' 24-byte records anew; ``take`` gathers
        them once and each field read decodes from that copy.

        Parameters
        ----------
        index : ndarray of int, any shape
            Photon numbers (no ``-1`` padding: mask it out first).

        Returns
        -------
        PhotonRows
            ``position``, ``direction``, ``power`` (float64, ``index.shape + (3,)``),
            ``normal`` and ``surface`` (None where the map keeps none), decoded when read.
        """
        return PhotonRows(self.records.take(index, axis=0), self.normal is not None, self.surface is not None)

    def nearest(self, points, k, max_radius=np.inf, exact=True):
        """Find the ``k`` photons nearest to each query point.

        Parameters
        ----------
        points : array_like, shape (m, 3)
            Query positions, e.g. the surface points being shaded.
        k : int
            Number of photons wanted per point, ``k >= 1``.  May exceed the
            number of photons; the result is then padded.
        max_radius : float, optional
            Ignore photons farther than this (distance ``<= max_radius`` is
            kept).  Default ``numpy.inf``.  In a radiance estimate this is
            the largest disc you are willing to average over.
        exact : bool, optional
            With the ``ckdtree`` backend, ``False`` returns cKDTree's own
            distances and tie order (photons closer than ``max_radius`` by
            cKDTree's strict test), skipping the re-sort that makes both
            backends agree bit for bit. The renderer uses it: it is about
            three times faster and ties do not change an estimate.

        Returns
        -------
        dist2 : ndarray of float64, shape (m, k)
            Squared distances, ascending along each row (ties ordered by
            photon index), padded with ``inf`` where fewer than ``k``
            photons lie within ``max_radius``.  Squared, because the
            radiance estimate divides by the disc area ``pi * r**2``, so the
            square root is rarely needed.
        index : ndarray of intp, shape (m, k)
            Indices into ``position``/``direction``/``power``, padded with
            ``-1``.  Mask with ``index >= 0`` before using them as indices:
            ``-1`` would silently select the last photon.

        Raises
        ------
        ValueError
            If ``points`` is not (m, 3) or not finite, ``k`` is not a
            positive integer, or ``max_radius`` is negative or NaN.

        Notes
        -----
        Both backends give identical results, except which photon wins when
        several are exactly equally far away at the k-th place.
        """
        points = _as_points("points", points)
        k = _check_k(k)
        r = _check_radius(max_radius)
        if self.backend == "kdtree":
            return self.tree.query(points, k, r)
        if not exact:
            return self._nearest_ckdtree_fast(points, k, r)
        return self._nearest_ckdtree(points, k, r)

    def _nearest_ckdtree_fast(self, points, k, r):
        m, n = len(points), len(self)
        k_eff = min(k, n)
        if m == 0 or k_eff == 0:
            return np.full((m, k), np.inf), np.full((m, k), -1, dtype=np.intp)
        d, idx = self.tree.query(points, k=k_eff, distance_upper_bound=r)
        d, idx = d.reshape(m, k_eff), idx.reshape(m, k_eff)
        # cKDTree pads with distance inf and index n; inf squared stays inf.
        d *= d
        np.putmask(idx, idx >= n, -1)
        if k_eff == k:
            return d, idx
        dist2 = np.full((m, k), np.inf)
        index = np.full((m, k), -1, dtype=np.intp)
        dist2[:, :k_eff], index[:, :k_eff] = d, idx
        return dist2, index

    def _nearest_ckdtree(self, points, k, r):
        """``nearest`` via cKDTree, converted to this package's conventions."""
        m, n = len(points), len(self)
        dist2 = np.full((m, k), np.inf)
        index = np.full((m, k), -1, dtype=np.intp)
        k_eff = min(k, n)
        if m == 0 or k_eff == 0:
            return dist2, index

        # cKDTree keeps only distances strictly below distance_upper_bound
        # (compared after squaring, in its own rounding).  Ask for a hair
        # more -- the extra 1e-150 survives squaring, so r = 0 still finds
        # photons at distance 0 -- and apply our "<= max_radius" rule
        # exactly, below.  Any bound >= r gives correct results.
        upper = r * (1 + 1e-9) + 1e-150 if np.isfinite(r) else np.inf
        _, idx = self.tree.query(points, k=k_eff, distance_upper_bound=upper)
        idx = idx.reshape(m, k_eff)          # k=1 comes back as shape (m,)
        valid = idx < n                      # cKDTree pads with index n

        # Recompute the squared distances with the same formula as the
        # NumPy tree, so both backends agree to the last bit.
        safe = np.where(valid, idx, 0)
        d2 = _squared_distance(points[:, None, :], self.tree.data.take(safe, axis=0))
        valid &= d2 <= r * r
        d2 = np.where(valid, d2, np.inf)
        idx = np.where(valid, idx, -1)

        # Re-sort each row by (distance², index): cKDTree orders ties
        # arbitrarily.  Invalid slots have d2 = inf and sort to the end.
        order = np.lexsort((np.where(valid, idx, n), d2), axis=1)
        dist2[:, :k_eff] = np.take_along_axis(d2, order, axis=1)
        index[:, :k_eff] = np.take_along_axis(idx, order, axis=1)
        return dist2, index


def benchmark_knn(n=200_000, m=10_000, k=50, *, seed=0):
    """Time building and querying the photon map with each backend.

    The photons and query points are spread uniformly over the six faces of
    the unit cube, which mimics photons stored on the walls of a box-shaped
    room (photons live on surfaces, not in the volume).

    Parameters
    ----------
    n : int, optional
        Number of photons.
    m : int, optional
        Number of query points.
    k : int, optional
        Neighbours per query.
    seed : int, optional
        Seed for the random positions, so runs are comparable.

    Returns
    -------
    dict
        ``{backend: {"build_s": float, "query_s": float}}`` for every name
        in :data:`BACKENDS`; wall-clock seconds for constructing the
        :class:`PhotonMap` and for one ``nearest(points, k)`` call with no
        radius limit.
    """
    rng = np.random.default_rng(seed)

    def on_cube_faces(count):
        pts = rng.random((count, 3))
        face = rng.integers(0, 6, count)
        pts[np.arange(count), face // 2] = face % 2    # pin one coordinate to 0 or 1
        return pts

    position = on_cube_faces(n)
    direction = np.tile([0.0, 0.0, -1.0], (n, 1))
    power = np.full((n, 3), 1.0 / max(n, 1))
    points = on_cube_faces(m)

    results = {}
    for backend in BACKENDS:
        t0 = time.perf_counter()
        pm = PhotonMap(position, direction, power, backend=backend)
        t1 = time.perf_counter()
        pm.nearest(points, k)
        t2 = time.perf_counter()
        results[backend] = {"build_s": t1 - t0, "query_s": t2 - t1}
    return results
