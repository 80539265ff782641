"""A bounding volume hierarchy (BVH) for closest-hit queries on large triangle meshes.

Brute force (:class:`~photonlab.geometry.triangles.TriangleSet`) tests every ray against
every triangle, so its cost grows linearly with the mesh. A BVH groups nearby triangles in
a binary tree of axis-aligned boxes: a ray that misses a box cannot hit anything inside
it, so whole subtrees are skipped with one cheap ray/box test. A ray typically visits a
few dozen nodes, roughly ``log2(T)`` of them on its way down, whatever the mesh size.

:class:`BVH` runs three steps, one module each:

1. :mod:`.build`: the binary tree, split top-down by the binned surface area heuristic
   (SAH), all nodes of a level at once; leaves padded to ``leaf_size`` triangles;
2. :mod:`.collapse`: the binary tree collapsed into a 4-wide one (every second level left
   out), with single-precision, padded copies of its boxes;
3. :mod:`.traverse`: the walk, batches of (ray, node) pairs on a work stack, slab tests
   in float32, triangle tests in float64.

A batch of a handful of rays (fewer than ``_FEW_RAYS_TRIANGLES / T``) skips the tree:
brute force is cheaper than the walk's fixed steps.
"""

from __future__ import annotations

import time

import numpy as np

from ..triangles import (
    T_EPS_REL,
    TriangleSet,
    check_rays,
    check_triangles,
    scene_scale,
    triangle_planes,
)
# The knobs of each step are re-exported, so that ``bvh._SAH_LEVELS`` and the like read
# them here (to change one, set it on its own module).
from .build import _SAH_LEVELS, BinaryBVH, build_tree, empty_tree  # noqa: F401
from .collapse import _WIDE_LEVELS, collapse_to_wide, float32_boxes
from .traverse import _SLAB_SMALL, _WORK_PAIRS, walk  # noqa: F401

__all__ = ["BVH", "make_accelerator", "SMALL_MESH_TRIANGLES"]

#: Up to this many triangles brute force beats the tree. Measured with
#: :func:`photonlab.geometry.bench_accel.bench_crossover` (the Cornell box plus a
#: tessellated sphere, photon-like rays, one core): the two break even near 300 triangles,
#: brute force being 5x faster on the bare box (32) and 1.5x faster at 190.
SMALL_MESH_TRIANGLES = 300

# Rays traversed together. Measured on the fractal Box, the Matterhorn and the Mies house
# photon rays: 16 K to 64 K rays per batch are within noise of each other.
_RAY_BATCH = 32768

# Batches with at most this many ray-triangle pairs go to brute force. Measured with
# photon rays on the Mies house (1 240 triangles) and on heightfields of 10 000 and 40 000:
# a walk costs 150-250 us even for one ray, brute force about 25 ns per ray and triangle,
# so they break even near 6 000-10 000 pairs.
_FEW_RAYS_TRIANGLES = 6000


class BVH:
    """Bounding volume hierarchy over a triangle mesh, with batched closest-hit queries.

    Same constructor and :meth:`intersect` semantics as
    :class:`~photonlab.geometry.triangles.TriangleSet`: closest hit with
    ``eps < t < t_max``, two-sided triangles, unnormalised directions allowed, degenerate
    triangles never hit, ``(inf, -1)`` for a miss.

    Parameters
    ----------
    v0, v1, v2 : array_like, shape (T, 3)
        Triangle corners.
    leaf_size : int, optional
        Maximum number of triangles in a leaf. Every leaf is padded to exactly this many
        (with triangles that never hit) so that leaf tests of many rays form one
        rectangular array. 4 measured fastest; 2 and 8 are within about 15 %.
    n_bins : int, optional
        Number of SAH bins per node and level.
    small : int or None, optional
        With at most ``small`` triangles no tree is built and queries go to a
        :class:`TriangleSet` (brute force is faster there). Default
        :data:`SMALL_MESH_TRIANGLES`; pass 0 to always build the tree.

    Attributes
    ----------
    v0, v1, v2 : ndarray, shape (T, 3), float64
        Copies of the corners.
    scale, eps : float
        As in :class:`TriangleSet`.
    leaf_size, n_bins : int
        The build parameters.
    degenerate : ndarray, shape (T,), bool
        Zero-area triangles (left out of the tree).
    node_lo, node_hi : ndarray, shape (K, 3), float64
        Box corners of the ``K`` nodes; node 0 is the root. Boxes are padded by a tiny
        margin so that rounding in the slab test cannot lose a hit on a box face.
    node_left, node_right : ndarray, shape (K,), int64
        Children of an interior node; ``-1`` for leaves. Nodes are numbered in depth-first
        order, so ``node_left`` of an interior node is always the node's own id plus one.
    node_leaf : ndarray, shape (K,), int64
        Leaf number of a leaf node; ``-1`` for interior nodes.
    leaf_tris : ndarray, shape (n_leaves, leaf_size), int64
        Triangle indices of each leaf, ``-1`` for padding.
    depth : int
        Number of levels of the tree (1 for a root that is a leaf).
    build_seconds : float
        Wall-clock time the build took.
    """

    def __init__(self, v0, v1, v2, leaf_size=4, n_bins=16, small=None):
        start = time.perf_counter()
        self.v0, self.v1, self.v2 = check_triangles(v0, v1, v2)
        if leaf_size < 1 or n_bins < 2:
            raise ValueError("leaf_size must be >= 1 and n_bins >= 2")
        self.leaf_size = int(leaf_size)
        self.n_bins = int(n_bins)
        self.scale = scene_scale(self.v0, self.v1, self.v2)
        self.eps = T_EPS_REL * self.scale
        planes, self.degenerate = triangle_planes(self.v0, self.v1, self.v2)
        small = SMALL_MESH_TRIANGLES if small is None else small
        self._brute = TriangleSet(self.v0, self.v1, self.v2) if len(self.v0) <= small else None
        self._few = None  # brute force for tiny batches, built on first use
        if self._brute is None:
            self._build(planes)
        else:
            self._empty_tree()
        self.build_seconds = time.perf_counter() - start

    def __len__(self):
        return len(self.v0)

    def __repr__(self):
        if self._brute is not None:
            return f"BVH({len(self)} triangles, brute force)"
        return (f"BVH({len(self)} triangles, {len(self.node_lo)} nodes, "
                f"{len(self.leaf_tris)} leaves of <= {self.leaf_size}, depth {self.depth})")

    # ------------------------------------------------------------------ building

    def _empty_tree(self):
        self._set_tree(empty_tree(self.leaf_size))

    def _set_tree(self, tree):
        """Keep the binary tree's arrays as attributes (their names as in :class:`BinaryBVH`)."""
        (self.node_lo, self.node_hi, self.node_left, self.node_right, self.node_leaf,
         self.leaf_tris, self._leaf_m, self.depth) = tree

    def _build(self, planes):
        tree = build_tree(self.v0, self.v1, self.v2, planes, self.degenerate, self.leaf_size,
                          self.n_bins, self.scale)
        self._set_tree(tree)
        if tree.depth == 0:
            return
        # A "code" names what a child is: c >= 0 an interior node, c < 0 the leaf ~c. The
        # traversal tells leaves from interior nodes by sign, without a lookup.
        self._wide_child, self._wide_box, self._root = collapse_to_wide(tree, _WIDE_LEVELS)
        self._centre, self._box32, self._root_lo, self._root_hi = float32_boxes(
            self._wide_box, self.node_lo[0], self.node_hi[0], self.scale)

    def intersect(self, origin, direction, t_max=None):
        """Closest hit of each ray, found by walking the tree.

        The query of :meth:`TriangleSet.intersect
        <photonlab.geometry.triangles.TriangleSet.intersect>`, whose docstring gives the
        parameters and results, only faster on a large mesh: the same rays ``origin``,
        ``direction`` of shape (N, 3) and limit ``t_max`` give the same ``t`` of shape (N,)
        (``inf`` for a miss) and triangle ``index`` of shape (N,) (``-1`` for a miss).
        """
        return self._cast(origin, direction, t_max, any_hit=False)

    def occluded(self, origin, direction, t_max=None):
        """Whether anything lies on each ray before ``t_max``: the shadow-ray query.

        Same rays as :meth:`intersect`, but a ray is finished by the first triangle found
        in front of ``t_max``, not the closest one: its remaining pairs are all dropped.

        Returns
        -------
        ndarray, shape (N,), bool
            ``True`` where some triangle is hit with ``eps < t < t_max``.
        """
        return self._cast(origin, direction, t_max, any_hit=True)[1] >= 0

    def _cast(self, origin, direction, t_max, any_hit):
        """:meth:`intersect` (``any_hit=False``) or the hit test of :meth:`occluded`."""
        if self._brute is not None:
            return self._brute.intersect(origin, direction, t_max)
        o, d, tm = check_rays(origin, direction, t_max)
        n = len(o)
        if 0 < n * len(self.v0) <= _FEW_RAYS_TRIANGLES:
            # A handful of rays (the last photons of a batch, say one trapped in a glass
            # pane by total internal reflection): a walk costs its ~depth steps of NumPy
            # calls whatever the number of rays, testing every triangle costs less.
            if self._few is None:
                self._few = TriangleSet(self.v0, self.v1, self.v2)
            return self._few.intersect(o, d, tm)
        t_best = np.full(n, np.inf)
        i_best = np.full(n, -1, dtype=np.int64)
        if n == 0 or len(self.node_lo) == 0:
            return t_best, i_best
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            for s in range(0, n, _RAY_BATCH):
                e = min(n, s + _RAY_BATCH)
                t_best[s:e], i_best[s:e] = walk(self, o[s:e], d[s:e], tm[s:e], any_hit)
        return t_best, i_best


def make_accelerator(v0, v1, v2):
    """The faster closest-hit structure for a mesh of this size.

    Parameters
    ----------
    v0, v1, v2 : array_like, shape (T, 3)
        Triangle corners.

    Returns
    -------
    TriangleSet or BVH
        :class:`TriangleSet` (brute force) for at most :data:`SMALL_MESH_TRIANGLES`
        triangles, a :class:`BVH` otherwise. Both have the same ``intersect``.
    """
    n = len(np.asarray(v0))
    if n <= SMALL_MESH_TRIANGLES:
        return TriangleSet(v0, v1, v2)
    return BVH(v0, v1, v2, small=0)
