"""A bounding volume hierarchy (BVH) for closest-hit queries on large triangle meshes.

Brute force (:class:`~photonlab.geometry.triangles.TriangleSet`) tests every ray against
every triangle, so its cost grows linearly with the mesh. A BVH groups nearby triangles in
a binary tree of axis-aligned boxes: a ray that misses a box cannot hit anything inside
it, so whole subtrees are skipped with one cheap ray/box test. A ray typically visits a
few dozen nodes, roughly ``log2(T)`` of them on its way down, whatever the mesh size.

Building: binned surface area heuristic (SAH)
---------------------------------------------
Nodes are split top-down, one *level* of the tree at a time, with NumPy operating on all
nodes of the level at once. For each node we project triangle centroids on the axis where
they spread most, drop them into ``n_bins`` equal bins and evaluate, for every boundary
between bins, the SAH cost ``area(left box) * count(left) + area(right box) * count(right)``.
The probability that a random ray through the parent also crosses a child box is
proportional to the child's surface area, so the SAH estimates the expected number of
triangle tests below the node; the cheapest boundary is the split. Nodes with at most
``leaf_size`` triangles become leaves.

Traversal: a 4-wide tree and a work stack of (ray, node) pairs
--------------------------------------------------------------
A scalar ray tracer walks the tree depth-first, one ray at a time. NumPy wants the
opposite: few calls, each over many values. So the traversal works on *pairs* (ray, node):
"this ray still has to look into this node". A *work item* is a batch of such pairs (three
arrays: ray ids, nodes, and the distances at which the rays enter the nodes' boxes); a ray
may appear in many pairs. The walk starts with one item, every ray paired with the root,
and repeats until the stack of items is empty:

1. pop an item; if it holds more than ``_WORK_PAIRS`` pairs, halve it and push the halves
   (its temporaries would fall out of the cache);
2. pairs at a *leaf* whose box starts before the ray's best hit so far test its
   ``leaf_size`` triangles (all leaves are padded to that size, so the triangles of all
   these leaves form one rectangular array); when a ray finishes several leaves at once
   the closest hit wins (``np.minimum.at``);
3. pairs at an *interior* node slab-test all the node's children in one vectorised step;
   every child hit before the ray's best hit becomes a pair of a new item, pushed on the
   stack.

The item pushed last is taken first, so the walk goes deep early, finds hits early, and the
hits prune the pairs still waiting on the stack (steps 2 and 3). All rays advance together, but
not in lock-step: a ray is never waited for, it is simply in no pair any more. Every step
costs a fixed number of NumPy calls, whatever its size, and the number of steps for a
small batch of rays is about the depth of the tree. (A lock-step walk with one stack per
ray, which this replaced, took as many steps as its busiest ray visits nodes, several
hundred: a batch of 5 rays cost as much as 5000.)

The tree walked is not the binary tree the SAH builds but a *4-wide* one: every second
level is left out, so that each node has the four grandchildren as its children (a leaf met
one level early takes a slot itself; unused slots have NaN boxes, never hit). That halves
the number of steps and of work items, while the slab tests per ray stay about the same.
(An 8-wide tree is faster for a handful of rays only. A depth-first walk of the 4-wide
tree with per-ray stacks and near-first ordering of the children was slower than the
binary one: sorting four children per ray costs more than it saves.)

The slab tests run in single precision on padded boxes (see ``BVH._prepare_float32`` for
why no hit can be lost); only the triangle tests, which decide hits and distances, run in
double precision. A batch of fewer than ``_FEW_RAYS_TRIANGLES / T`` rays (the last photons
of a batch) skips the tree altogether: brute force is cheaper than the walk's fixed steps.

What it costs (``photonlab bench scenes``, one core): about 14 pair visits (56 box tests)
and 2 leaves (8 triangle tests) per photon ray in the fractal Box's 163 842 triangles,
1.6 µs; two descents per ray, one near where it starts, one near where it lands. Tried and
measured slower: starting rays at the leaf of the triangle they leave and slab-testing all
the slots off its path at once (as many box tests, 20 % slower); leaves of 2, 3, 6 or 8
triangles; an 8-wide tree; int32 work items; leaf tests as row arithmetic instead of one
batched matmul; items kept sorted by ray.

Two NumPy lessons shaped the code. Element-wise work runs along long contiguous rows
(arrays of shape (..., P) for P pairs), because NumPy's inner loops over short trailing
axes of length 2 or 3 are several times slower; and it goes one axis at a time on (W, P)
arrays rather than on (3, W, P) ones, whose temporaries are three times as large. And
boolean-mask indexing, ``np.where`` with unpredictable masks and ``np.nonzero`` of 2-d
masks are slow; ``np.flatnonzero`` once, then integer gathers, are fast.
"""

from __future__ import annotations

import time

import numpy as np

from .triangles import (
    BARY_TOL,
    T_EPS_REL,
    TriangleSet,
    check_rays,
    check_triangles,
    scene_scale,
    triangle_planes,
)

__all__ = ["BVH", "make_accelerator", "SMALL_MESH_TRIANGLES"]

#: Up to this many triangles brute force beats the tree. Measured with
#: :func:`photonlab.geometry.bench_accel.bench_crossover` (the Cornell box plus a
#: tessellated sphere, photon-like rays, one core): the two break even near 300 triangles,
#: brute force being 5x faster on the bare box (32) and 1.5x faster at 190.
SMALL_MESH_TRIANGLES = 300

# Tree levels split by the SAH; deeper levels use median splits (see _build_sah).
_SAH_LEVELS = 48

# Binary levels per level of the tree the queries walk: 2 collapses the binary tree into a
# 4-wide one. 3 (8-wide) is faster only for a handful of rays, slower for large batches.
_WIDE_LEVELS = 2

# Rays traversed together, and the largest work item (ray, node pairs) processed in one
# step; bigger items are halved. Each step costs a fixed number of NumPy calls, so items
# should be large, but an item's temporaries (a few dozen values per pair) should stay in
# the cache. Measured on the fractal Box, the Matterhorn and the Mies house photon rays:
# 8 K to 32 K pairs, and 16 K to 64 K rays per batch, are within noise of each other; one
# item for all 32 K rays of a batch (no halving) is 10-20 % slower.
_RAY_BATCH = 32768
_WORK_PAIRS = 16384

# Up to this many ray/box tests per call, _slab works on all three axes at once.
_SLAB_SMALL = 1024

# Batches with at most this many ray-triangle pairs go to brute force. Measured with
# photon rays on the Mies house (1 240 triangles) and on heightfields of 10 000 and 40 000:
# a walk costs 150-250 us even for one ray, brute force about 25 ns per ray and triangle,
# so they break even near 6 000-10 000 pairs.
_FEW_RAYS_TRIANGLES = 6000

# Padding of the float32 boxes, relative to the scene's size (see BVH._prepare_float32).
_BOX_PAD_REL = 1e-5

# The float32 copy of a ray's best hit is raised by this factor, so that rounding it can
# never make the walk skip a box that holds a closer hit.
_BEST_SLACK = 1.0 + 1e-6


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
        self.node_lo = np.zeros((0, 3))
        self.node_hi = np.zeros((0, 3))
        self.node_left = np.zeros(0, dtype=np.int64)
        self.node_right = np.zeros(0, dtype=np.int64)
        self.node_leaf = np.zeros(0, dtype=np.int64)
        self.leaf_tris = np.zeros((0, self.leaf_size), dtype=np.int64)
        self.depth = 0

    def _build(self, planes):
        ids = np.flatnonzero(~self.degenerate)
        if len(ids) == 0:
            self._empty_tree()
            return
        v0, v1, v2 = self.v0[ids], self.v1[ids], self.v2[ids]
        lo = np.minimum(np.minimum(v0, v1), v2)
        hi = np.maximum(np.maximum(v0, v1), v2)
        (node_lo, node_hi, node_left, node_leaf, leaf_start, leaf_count, perm,
         self.depth) = _build_sah(lo, hi, (lo + hi) * 0.5, self.leaf_size, self.n_bins)

        # Renumber the nodes in depth-first order: a subtree then occupies one contiguous
        # stretch of every node array, so rays working in the same region of the mesh
        # touch the same cache lines.
        order = _preorder(node_left)
        new_id = np.empty_like(order)
        new_id[order] = np.arange(len(order))
        self.node_lo = node_lo[order]
        self.node_hi = node_hi[order]
        self.node_leaf = node_leaf[order]
        left_old = node_left[order]
        inner = left_old >= 0
        self.node_left = np.full(len(order), -1, dtype=np.int64)
        self.node_right = np.full(len(order), -1, dtype=np.int64)
        self.node_left[inner] = new_id[left_old[inner]]
        self.node_right[inner] = new_id[left_old[inner] + 1]

        # Pad every box by a hair: the slab test and the triangle test round differently,
        # and a triangle lying in a box face must not be lost to that.
        pad = 1e-9 * self.scale
        self.node_lo -= pad
        self.node_hi += pad

        L = self.leaf_size
        slot = np.arange(L)
        filled = slot < leaf_count[:, None]
        local = perm[np.minimum(leaf_start[:, None] + slot, len(perm) - 1)]
        self.leaf_tris = np.where(filled, ids[local], -1).astype(np.int64)

        # Per leaf, the plane/barycentric rows of its triangles as one (3L, 4) matrix, row
        # r * L + j for row r of slot j, so that one matmul with the 4 x 2 matrix
        # [[o, d], [1, 0]] gives, for the L triangles at once, the origin terms
        # (n·o - n·v0, Uo, Vo) and the direction terms (n·d, Ud, Vd). Padding rows are
        # zero: t = 0/0 = NaN fails every test, so padding never hits.
        p = np.zeros((len(self.leaf_tris), L, 3, 4))
        p[filled] = planes[self.leaf_tris[filled]]
        self._leaf_m = np.ascontiguousarray(p.transpose(0, 2, 1, 3)).reshape(-1, 3 * L, 4)

        # A "code" names what a child is: c >= 0 an interior node, c < 0 the leaf ~c. The
        # traversal tells leaves from interior nodes by sign, without a lookup.
        self._wide_child, self._wide_box, self._root = self._collapse(_WIDE_LEVELS)
        self._prepare_float32()

    def _prepare_float32(self):
        """The copy of the wide tree the slab tests read: float32 boxes around the root's centre.

        The slab test only decides *which* nodes a ray looks into; the triangles inside are
        tested in float64. So the boxes may be rounded, as long as no box ever comes out
        smaller than it is. Single precision halves the bytes every gather moves and doubles
        the numbers each vector instruction handles.

        Why the boxes stay conservative: coordinates are taken relative to the centre of the
        root box (so they are at most about ``scale`` in size whatever the scene's offset),
        and rays that start outside the root box start the walk at their entry point. Then
        every rounded quantity in a slab test is off by at most a few ``2**-24 * scale`` (in
        units of distance along the unit direction), and padding each box by
        ``_BOX_PAD_REL * scale = 1e-5 * scale``, a hundred times more, keeps every computed
        slab interval around the exact one.
        """
        pad = _BOX_PAD_REL * self.scale
        self._centre = 0.5 * (self.node_lo[0] + self.node_hi[0])
        box = self._wide_box - self._centre[None, :, None, None]
        box[0] -= pad
        box[1] += pad
        self._box32 = np.ascontiguousarray(box, dtype=np.float32)
        self._root_lo = self.node_lo[0] - self._centre - pad
        self._root_hi = self.node_hi[0] - self._centre + pad

    def _collapse(self, levels):
        """The wide tree the queries walk: the binary tree with every ``levels``-th level kept.

        Each node of the wide tree is an interior node of the binary tree whose depth is a
        multiple of ``levels``; its ``W = 2**levels`` slots hold its descendants ``levels``
        levels down. A leaf met higher up takes one slot itself, and the slots it leaves
        unused get NaN boxes, which are never hit.

        Parameters
        ----------
        levels : int
            Binary levels per wide level (2 gives the 4-wide tree).

        Returns
        -------
        child : ndarray, shape (M * W,), int64
            Codes of the slots of wide node ``m`` in ``child[m*W : m*W + W]``: ``c >= 0``
            the wide node ``c``, ``c < 0`` the leaf ``~c``.
        box : ndarray, shape (2, 3, W, M), float64
            The slots' boxes (lo/hi, axis, slot, node): one ``np.take`` along the last
            axis fetches all a step needs, and the slab arithmetic then runs along long
            contiguous rows.
        root : int
            Code of the root.
        """
        K = len(self.node_lo)
        is_leaf = self.node_leaf >= 0
        inner = ~is_leaf
        code = np.where(is_leaf, ~self.node_leaf, np.arange(K))
        kids = np.zeros((K, 2), dtype=np.int64)  # binary children, as codes
        kids[inner, 0] = code[self.node_left[inner]]
        kids[inner, 1] = code[self.node_right[inner]]
        codes, valid = kids.copy(), np.repeat(inner[:, None], 2, axis=1)
        for _ in range(levels - 1):  # replace every interior slot by its two children
            deeper = valid & (codes >= 0)
            k2 = kids[np.where(deeper, codes, 0)]  # (K, w, 2)
            codes = np.stack([np.where(deeper, k2[..., 0], codes),
                              np.where(deeper, k2[..., 1], codes)], axis=-1).reshape(K, -1)
            valid = np.stack([valid, deeper], axis=-1).reshape(K, -1)
        W = codes.shape[1]

        # Keep the nodes the root reaches (binary depths 0, levels, 2 levels, ...), in
        # their depth-first order, and renumber them 0 .. M-1.
        reach = np.zeros(K, dtype=bool)
        frontier = np.zeros(1 if inner[0] else 0, dtype=np.int64)
        while len(frontier):
            reach[frontier] = True
            c = codes[frontier][valid[frontier]]
            frontier = c[c >= 0]
        keep = np.flatnonzero(reach)
        new_id = np.full(K, -1, dtype=np.int64)
        new_id[keep] = np.arange(len(keep))
        codes, valid = codes[keep], valid[keep]
        codes = np.where(codes >= 0, new_id[np.maximum(codes, 0)], codes)
        codes[~valid] = 0

        leaf_node = np.empty(len(self.leaf_tris), dtype=np.int64)
        leaf_node[self.node_leaf[is_leaf]] = np.flatnonzero(is_leaf)
        node = np.where(codes >= 0, keep[np.maximum(codes, 0)], leaf_node[np.where(codes < 0, ~codes, 0)])
        box = np.empty((2, 3, W, len(keep)))
        for j, corner in enumerate((self.node_lo, self.node_hi)):
            c = corner[node]  # (M, W, 3)
            c[~valid] = np.nan
            box[j] = c.transpose(2, 1, 0)
        root = 0 if inner[0] else int(code[0])
        return codes.reshape(-1), box, root

    # ------------------------------------------------------------------ queries

    def intersect(self, origin, direction, t_max=None):
        """Closest hit of each ray.

        Parameters
        ----------
        origin : array_like, shape (N, 3)
            Ray origins.
        direction : array_like, shape (N, 3)
            Ray directions, not necessarily normalised; ``t`` is in units of their length.
        t_max : None, float or array_like, shape (N,), optional
            Only hits with ``t < t_max`` count; ``None`` means no limit.

        Returns
        -------
        t : ndarray, shape (N,), float64
            Ray parameter of the closest hit; ``inf`` where the ray hits nothing.
        index : ndarray, shape (N,), int64
            Index of the triangle hit; ``-1`` where the ray hits nothing.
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
                t_best[s:e], i_best[s:e] = self._traverse(o[s:e], d[s:e], tm[s:e], any_hit)
        return t_best, i_best

    def _traverse(self, o, d, tm, any_hit=False):
        """Walk the 4-wide tree with a work stack of (ray, node) pairs (module docstring).

        A work item is three arrays of equal length: ray ids ``pr``, node codes ``pn`` and
        the distances ``pt`` at which the rays enter those nodes' boxes. A ray may appear
        in many pairs of an item and in many items. With ``any_hit`` a ray's first hit ends
        its walk (its pairs left on the stack fail their next test).
        """
        n = len(o)
        # The slab tests run in float32 on unit directions (see _prepare_float32), with
        # distances ``s = t * |d|`` measured from where the ray enters the root box:
        # ``s_best`` is the best hit ``t`` in those units, ``s = (t |d| - s_in) * slack``.
        length = np.sqrt(np.einsum("ij,ij->i", d, d))
        unit = d / length[:, None]  # zero or NaN directions give NaN: never a hit
        # A direction component of exactly zero would give inf * 0 = NaN in the slab test
        # for a ray starting on a box face. Nudging it to +-1e-30 keeps 1/d finite (and
        # within float32): the slab of that axis then spans nothing or practically all s.
        inv = 1.0 / np.where(np.abs(unit) < 1e-30, np.copysign(1e-30, unit), unit)
        rel = o - self._centre
        t0 = (self._root_lo - rel) * inv
        t1 = (self._root_hi - rel) * inv
        s_in = np.maximum(np.minimum(t0, t1).max(axis=1), 0.0)
        s_out = np.minimum(np.maximum(t0, t1).min(axis=1), tm * length)
        enters = s_in <= s_out
        s_in = np.where(enters, s_in, 0.0)
        rel += unit * s_in[:, None]  # origins outside the root box move to its surface
        o_rows = np.ascontiguousarray(rel.T, dtype=np.float32)  # (3, n): row gathers
        inv_rows = np.ascontiguousarray(inv.T, dtype=np.float32)
        od = np.zeros((n, 4, 2))  # per ray the 4 x 2 matrix [[o, d], [1, 0]] (float64)
        od[:, :3, 0] = o
        od[:, 3, 0] = 1.0
        od[:, :3, 1] = d
        best = tm.copy()  # a hit must beat t_max first, then the best hit so far
        s_best = ((tm * length - s_in) * _BEST_SLACK).astype(np.float32)
        hit = np.full(n, -1, dtype=np.int64)  # leaf slot (leaf * L + j) of the best hit

        rid = np.flatnonzero(enters)
        work = [(rid, np.full(len(rid), self._root, dtype=np.int64), np.zeros(len(rid), np.float32))]
        child, box = self._wide_child, self._box32
        W = box.shape[2]
        L = self.leaf_size
        cap = _WORK_PAIRS
        while work:
            pr, pn, pt = work.pop()
            if len(pr) > cap:  # too big to stay in the cache: halve it, first half first
                h = len(pr) // 2
                work.append((pr[h:], pn[h:], pt[h:]))
                work.append((pr[:h], pn[:h], pt[:h]))
                continue
            is_leaf = pn < 0
            li = np.flatnonzero(is_leaf)
            if len(li):
                # 1. leaves: unless a hit closer than the box entry was found since the
                #    pair was made, test their L triangles (in float64, with the original
                #    ray)
                r = pr[li]
                q = np.flatnonzero(pt[li] < s_best[r])
                r, lf = r[q], ~pn[li[q]]
                tk, k = self._leaf_test(od, r, lf)
                q = np.flatnonzero(tk < best[r])  # strictly closer: keeps earlier equal hits
                if len(q):
                    # A ray may finish several leaves in one step: the smallest t wins (and
                    # of equal ones the last written, deterministically).
                    rq, tq = r[q], tk[q]
                    np.minimum.at(best, rq, tq)
                    w = q[tq == best[rq]]
                    hit[r[w]] = lf[w] * L + k[w]
                    if any_hit:
                        s_best[rq] = -1.0  # below every box entry (>= 0): nothing passes
                    else:
                        s_best[rq] = (best[rq] * length[rq] - s_in[rq]) * _BEST_SLACK
                if len(li) == len(pr):
                    continue
                ii = np.flatnonzero(~is_leaf)
                pr, pn = pr[ii], pn[ii]

            # 2. interior nodes: slab-test the W slots, hits become the next work item.
            #    (Pairs whose box starts beyond a newer best hit are not weeded out first:
            #    their slab test, which compares with the best hit, drops their children.)
            bx = np.take(box, pn, axis=3)  # (2, 3, W, P)
            # (W, P): entry of every slot, and whether it is hit before the best hit
            tn, h = _slab(np.take(o_rows, pr, axis=1), np.take(inv_rows, pr, axis=1), bx[0], bx[1], s_best[pr])
            f = np.flatnonzero(h)  # much faster than np.nonzero of the 2-d mask
            if len(f):
                P = len(pr)
                w = f // P
                j = f - w * P
                work.append((pr[j], child[pn[j] * W + w], tn.reshape(-1)[f]))

        found = hit >= 0
        idx = np.full(n, -1, dtype=np.int64)
        idx[found] = self.leaf_tris.reshape(-1)[hit[found]]
        best[~found] = np.inf
        return best, idx

    def _leaf_test(self, od, r, lf):
        """Closest hit of rays ``r`` among the ``leaf_size`` triangles of leaves ``lf``.

        Parameters
        ----------
        od : ndarray, shape (n, 4, 2)
            Per ray the matrix ``[[o, d], [1, 0]]``.
        r, lf : ndarray, shape (P,), int64
            Ray and leaf of each pair.

        Returns
        -------
        tk : ndarray, shape (P,)
            Closest ``t > eps`` in the leaf (``inf`` if none).
        k : ndarray, shape (P,), int64
            Its slot in the leaf (meaningless where ``tk`` is ``inf``).
        """
        L = self.leaf_size
        res = np.matmul(np.take(self._leaf_m, lf, axis=0), np.take(od, r, axis=0))  # (P, 3L, 2)
        # (P, 3L, 2) -> (2, 3, L, P): the arithmetic below then runs along rows of
        # length P instead of NumPy's slow inner loops of length L.
        res = np.ascontiguousarray(res.transpose(2, 1, 0)).reshape(2, 3, L, len(r))
        po, pd = res
        t = np.divide(po[0], pd[0])  # po[0] = n·o - n·v0, so t = -po[0] / pd[0]
        np.negative(t, out=t)
        u = pd[1]
        u *= t
        u += po[1]
        v = pd[2]
        v *= t
        v += po[2]
        ok = t > self.eps
        ok &= u >= -BARY_TOL
        ok &= v >= -BARY_TOL
        u += v
        ok &= u <= 1.0 + BARY_TOL
        key = np.where(ok, t, np.inf)  # (L, P)
        k = key.argmin(axis=0)
        return key[k, np.arange(len(r))], k


def _slab(o, inv, lo, hi, t_max):
    """Ray/box slab test, rays along the last axis.

    Parameters
    ----------
    o, inv : ndarray, shape (3, P)
        Ray origins and reciprocal directions (finite), one column per ray.
    lo, hi : ndarray, shape (3, C, P) or (3, C, 1)
        Corners of ``C`` boxes per ray (or the same for all). NaN corners make a box
        that is never hit.
    t_max : ndarray, shape (P,)
        Only the part ``0 <= t <= t_max`` of each ray counts.

    Returns
    -------
    t_near : ndarray, shape (C, P)
        Where the ray enters box ``c`` (at least 0).
    hit : ndarray, shape (C, P), bool
        Whether it does, before ``t_max``: the intersection of the three axis slabs
        ``(lo - o) / d .. (hi - o) / d`` and of ``[0, t_max]`` is not empty.

    Notes
    -----
    One axis at a time, accumulating into two (C, P) arrays: about three times faster
    than the same arithmetic on (3, C, P) arrays, whose temporaries are three times larger
    and fall out of the cache. Only for at most ``_SLAB_SMALL`` boxes in all, where the
    cost is NumPy's per-call overhead, the three axes go together, in half as many calls.
    """
    shape = np.broadcast_shapes(lo.shape[1:], o.shape[1:])
    if shape[0] * shape[1] <= _SLAB_SMALL:  # few boxes: fewer, larger NumPy calls
        t0 = (lo - o[:, None, :]) * inv[:, None, :]
        t1 = (hi - o[:, None, :]) * inv[:, None, :]
        near = np.minimum(t0, t1)
        far = np.maximum(t0, t1, out=t0)
        t_near = np.maximum(np.maximum(near[0], near[1]), np.maximum(near[2], 0.0))
        t_far = np.minimum(np.minimum(far[0], far[1]), np.minimum(far[2], t_max))
        return t_near, t_near <= t_far
    dtype = lo.dtype
    t_near = np.zeros(shape, dtype)
    t_far = np.empty(shape, dtype)
    t_far[...] = t_max
    a = np.empty(shape, dtype)
    b = np.empty(shape, dtype)
    for k in range(3):
        np.subtract(lo[k], o[k], out=a)
        a *= inv[k]
        np.subtract(hi[k], o[k], out=b)
        b *= inv[k]
        np.maximum(t_near, np.minimum(a, b), out=t_near)
        np.minimum(t_far, np.maximum(a, b, out=a), out=t_far)
    return t_near, t_near <= t_far


def _preorder(left):
    """Depth-first (pre-order) listing of a binary tree given by first-child indices.

    Parameters
    ----------
    left : ndarray, shape (K,), int64
        First child of each node (the second is ``left + 1``), ``-1`` for leaves.

    Returns
    -------
    order : ndarray, shape (K,), int64
        Node ids in pre-order: node, its left subtree, its right subtree.
    """
    K = len(left)
    levels = []  # interior nodes, one array per tree level, top-down
    frontier = np.array([0])
    while True:
        inner = frontier[left[frontier] >= 0]
        if len(inner) == 0:
            break
        levels.append(inner)
        frontier = np.concatenate([left[inner], left[inner] + 1])
    size = np.ones(K, dtype=np.int64)  # nodes in each subtree, summed bottom-up
    for nodes in reversed(levels):
        size[nodes] += size[left[nodes]] + size[left[nodes] + 1]
    # A left child comes right after its parent; a right child after the parent and the
    # whole left subtree.
    pos = np.zeros(K, dtype=np.int64)
    for nodes in levels:
        lc = left[nodes]
        pos[lc] = pos[nodes] + 1
        pos[lc + 1] = pos[nodes] + 1 + size[lc]
    order = np.empty(K, dtype=np.int64)
    order[pos] = np.arange(K)
    return order


def _build_sah(lo, hi, cen, leaf_size, n_bins):
    """Top-down binned-SAH build, one tree level per iteration.

    Parameters
    ----------
    lo, hi : ndarray, shape (T, 3)
        Bounding boxes of the triangles.
    cen : ndarray, shape (T, 3)
        Their centroids (box centres), the points that are binned.
    leaf_size : int
        Nodes with at most this many triangles become leaves.
    n_bins : int
        SAH bins per node.

    Returns
    -------
    node_lo, node_hi : ndarray, shape (K, 3)
    node_left, node_leaf : ndarray, shape (K,), int64
    leaf_start, leaf_count : ndarray, shape (n_leaves,), int64
        Each leaf owns ``perm[leaf_start : leaf_start + leaf_count]``.
    perm : ndarray, shape (T,), int64
        Triangle order in which every node owns a contiguous range.
    depth : int
    """
    T = len(lo)
    K_max = 2 * T - 1  # a binary tree with T leaves at most
    node_lo = np.empty((K_max, 3))
    node_hi = np.empty((K_max, 3))
    node_left = np.full(K_max, -1, dtype=np.int64)
    node_leaf = np.full(K_max, -1, dtype=np.int64)
    leaf_start, leaf_count = [], []
    n_leaves = 0
    perm = np.arange(T)

    ids = np.array([0])  # nodes of the current level
    start = np.array([0])
    count = np.array([T])
    n_nodes = 1
    depth = 0
    nb = n_bins
    while len(ids):
        depth += 1
        M = len(ids)
        off = np.cumsum(count) - count
        total = int(count.sum())
        seg = np.repeat(np.arange(M), count)  # which node of the level each triangle is in
        pos = np.repeat(start - off, count) + np.arange(total)  # its position in perm
        tri = perm[pos]
        node_lo[ids] = np.minimum.reduceat(lo[tri], off, axis=0)
        node_hi[ids] = np.maximum.reduceat(hi[tri], off, axis=0)

        is_leaf = count <= leaf_size
        nl = int(is_leaf.sum())
        node_leaf[ids[is_leaf]] = np.arange(n_leaves, n_leaves + nl)
        n_leaves += nl
        leaf_start.append(start[is_leaf])
        leaf_count.append(count[is_leaf])
        split = ~is_leaf
        if not split.any():
            break

        # --- bin the centroids along each node's widest centroid axis
        c = cen[tri]
        cmin = np.minimum.reduceat(c, off, axis=0)
        cmax = np.maximum.reduceat(c, off, axis=0)
        axis = np.argmax(cmax - cmin, axis=1)
        rows = np.arange(M)
        base = cmin[rows, axis]
        ext = cmax[rows, axis] - base
        scale = np.where(ext > 0, nb / np.where(ext > 0, ext, 1.0), 0.0)
        b = ((c[np.arange(total), axis[seg]] - base[seg]) * scale[seg]).astype(np.int64)
        np.clip(b, 0, nb - 1, out=b)

        # --- per (node, bin): triangle count and bounding box
        key = seg * nb + b
        order = np.argsort(key, kind="stable")
        ks = key[order]
        gstart = np.flatnonzero(np.r_[True, ks[1:] != ks[:-1]])
        gkey = ks[gstart]
        ts = tri[order]
        bin_lo = np.full((M * nb, 3), np.inf)
        bin_hi = np.full((M * nb, 3), -np.inf)
        bin_lo[gkey] = np.minimum.reduceat(lo[ts], gstart, axis=0)
        bin_hi[gkey] = np.maximum.reduceat(hi[ts], gstart, axis=0)
        bin_n = np.bincount(key, minlength=M * nb).reshape(M, nb)
        bin_lo = bin_lo.reshape(M, nb, 3)
        bin_hi = bin_hi.reshape(M, nb, 3)

        # --- sweep: boxes/counts of bins [0..k] and [k+1..nb-1] for every boundary k
        l_lo = np.minimum.accumulate(bin_lo, axis=1)[:, :-1]
        l_hi = np.maximum.accumulate(bin_hi, axis=1)[:, :-1]
        r_lo = np.minimum.accumulate(bin_lo[:, ::-1], axis=1)[:, ::-1][:, 1:]
        r_hi = np.maximum.accumulate(bin_hi[:, ::-1], axis=1)[:, ::-1][:, 1:]
        l_n = np.cumsum(bin_n, axis=1)[:, :-1]
        r_n = count[:, None] - l_n
        with np.errstate(invalid="ignore"):
            cost = _half_area(l_lo, l_hi) * l_n + _half_area(r_lo, r_hi) * r_n
        cost[(l_n == 0) | (r_n == 0)] = np.inf
        k_best = np.argmin(cost, axis=1)
        sah_ok = np.isfinite(cost[rows, k_best])

        if depth <= _SAH_LEVELS:
            # All centroids equal (ext = 0): any split is as good as any other; halve.
            rank = np.arange(total) - off[seg]
            right = np.where(sah_ok[seg], b > k_best[seg], rank >= count[seg] // 2)
        else:
            # Pathological inputs (say, triangles bunched exponentially towards a point)
            # can make the SAH peel off a few triangles per level. Past _SAH_LEVELS levels
            # every split is at the median along the widest axis, which halves each node
            # and bounds the depth by _SAH_LEVELS + log2(T).
            along = c[np.arange(total), axis[seg]]
            by_coord = np.lexsort((along, seg))
            rank = np.empty(total, dtype=np.int64)
            rank[by_coord] = np.arange(total) - off[seg[by_coord]]
            right = rank >= count[seg] // 2

        # --- partition: stable sort by (node, side) keeps every node's range contiguous
        order2 = np.argsort(seg * 2 + right, kind="stable")
        perm[pos] = tri[order2]
        n_left = np.bincount(seg, weights=~right, minlength=M).astype(np.int64)

        sid = ids[split]
        ns = len(sid)
        first = n_nodes + 2 * np.arange(ns)
        node_left[sid] = first
        n_nodes += 2 * ns
        s_start, s_count, s_left = start[split], count[split], n_left[split]
        ids = np.stack([first, first + 1], axis=1).reshape(-1)
        start = np.stack([s_start, s_start + s_left], axis=1).reshape(-1)
        count = np.stack([s_left, s_count - s_left], axis=1).reshape(-1)

    K = n_nodes
    return (node_lo[:K].copy(), node_hi[:K].copy(), node_left[:K].copy(), node_leaf[:K].copy(),
            np.concatenate(leaf_start).astype(np.int64), np.concatenate(leaf_count).astype(np.int64),
            perm, depth)


def _half_area(lo, hi):
    """Half the surface area of boxes ``(..., 3)``; empty boxes (lo > hi) give 0."""
    e = np.maximum(hi - lo, 0.0)
    return e[..., 0] * e[..., 1] + e[..., 1] * e[..., 2] + e[..., 2] * e[..., 0]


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
