"""Step 1 of the BVH: the binary tree, built top-down with the binned surface area heuristic.

Nodes are split top-down, one *level* of the tree at a time, with NumPy operating on all
nodes of the level at once (:func:`_build_sah`). For each node we project triangle
centroids on the axis where they spread most, drop them into ``n_bins`` equal bins and
evaluate, for every boundary between bins, the SAH cost
``area(left box) * count(left) + area(right box) * count(right)``. The probability that a
random ray through the parent also crosses a child box is proportional to the child's
surface area, so the SAH estimates the expected number of triangle tests below the node;
the cheapest boundary is the split, and the sweep has already found the children's boxes
(the union of the bins on either side), so the next level needs no pass over its triangles
for them. Nodes with at most ``leaf_size`` triangles become leaves. Past ``_SAH_LEVELS``
levels every split is at the median, which bounds the depth.

:func:`build_tree` then renumbers the nodes depth-first (:func:`_preorder`), pads every
leaf to ``leaf_size`` triangles and lays out each leaf's triangle planes as one matrix, so
that the traversal (:mod:`.traverse`) tests a leaf with one matrix product. The binary
tree is not what the queries walk: :mod:`.collapse` makes it 4-wide.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

# Tree levels split by the SAH; deeper levels use median splits (see _build_sah).
_SAH_LEVELS = 48


class BinaryBVH(NamedTuple):
    """The binary tree of boxes, in depth-first order (node 0 is the root).

    Attributes
    ----------
    node_lo, node_hi : ndarray, shape (K, 3), float64
        Box corners, padded by ``1e-9 * scale``.
    node_left, node_right : ndarray, shape (K,), int64
        Children of an interior node (``node_left`` is the node's id plus one); ``-1``
        for leaves.
    node_leaf : ndarray, shape (K,), int64
        Leaf number of a leaf node; ``-1`` for interior nodes.
    leaf_tris : ndarray, shape (n_leaves, leaf_size), int64
        Triangle indices of each leaf, ``-1`` for padding.
    leaf_m : ndarray, shape (n_leaves, 3 * leaf_size, 4)
        Each leaf's plane/barycentric rows, padding rows zero.
    depth : int
        Number of levels (0 for no tree).
    """

    node_lo: np.ndarray
    node_hi: np.ndarray
    node_left: np.ndarray
    node_right: np.ndarray
    node_leaf: np.ndarray
    leaf_tris: np.ndarray
    leaf_m: np.ndarray
    depth: int


def empty_tree(leaf_size):
    """The tree of no triangles: every node array empty, depth 0."""
    none = np.zeros(0, dtype=np.int64)
    return BinaryBVH(np.zeros((0, 3)), np.zeros((0, 3)), none, none.copy(), none.copy(),
                     np.zeros((0, leaf_size), dtype=np.int64), np.zeros((0, 3 * leaf_size, 4)), 0)


def build_tree(v0, v1, v2, planes, degenerate, leaf_size, n_bins, scale):
    """The binned-SAH tree of the mesh's non-degenerate triangles.

    Parameters
    ----------
    v0, v1, v2 : ndarray, shape (T, 3), float64
        Triangle corners.
    planes : ndarray, shape (T, 3, 4)
        Plane and barycentric rows of each triangle
        (:func:`~photonlab.geometry.triangles.triangle_planes`).
    degenerate : ndarray, shape (T,), bool
        Zero-area triangles, left out of the tree.
    leaf_size, n_bins : int
        Largest leaf, and SAH bins per node.
    scale : float
        Size of the scene; boxes are padded by ``1e-9 * scale``.

    Returns
    -------
    BinaryBVH
    """
    ids = np.flatnonzero(~degenerate)
    if len(ids) == 0:
        return empty_tree(leaf_size)
    v0, v1, v2 = v0[ids], v1[ids], v2[ids]
    lo = np.minimum(np.minimum(v0, v1), v2)
    hi = np.maximum(np.maximum(v0, v1), v2)
    (node_lo, node_hi, node_left, node_leaf, leaf_start, leaf_count, perm,
     depth) = _build_sah(lo, hi, (lo + hi) * 0.5, leaf_size, n_bins)

    # Renumber the nodes in depth-first order: a subtree then occupies one contiguous
    # stretch of every node array, so rays working in the same region of the mesh
    # touch the same cache lines.
    order = _preorder(node_left)
    new_id = np.empty_like(order)
    new_id[order] = np.arange(len(order))
    node_lo = node_lo[order]
    node_hi = node_hi[order]
    node_leaf = node_leaf[order]
    left_old = node_left[order]
    inner = left_old >= 0
    node_left_dfs = np.full(len(order), -1, dtype=np.int64)
    node_right = np.full(len(order), -1, dtype=np.int64)
    node_left_dfs[inner] = new_id[left_old[inner]]
    node_right[inner] = new_id[left_old[inner] + 1]

    # Pad every box by a hair: the slab test and the triangle test round differently,
    # and a triangle lying in a box face must not be lost to that.
    pad = 1e-9 * scale
    node_lo -= pad
    node_hi += pad

    L = leaf_size
    slot = np.arange(L)
    filled = slot < leaf_count[:, None]
    local = perm[np.minimum(leaf_start[:, None] + slot, len(perm) - 1)]
    leaf_tris = np.where(filled, ids[local], -1).astype(np.int64)

    # Per leaf, the plane/barycentric rows of its triangles as one (3L, 4) matrix, row
    # r * L + j for row r of slot j, so that one matmul with the 4 x 2 matrix
    # [[o, d], [1, 0]] gives, for the L triangles at once, the origin terms
    # (n·o - n·v0, Uo, Vo) and the direction terms (n·d, Ud, Vd). Padding rows are
    # zero: t = 0/0 = NaN fails every test, so padding never hits.
    p = np.zeros((len(leaf_tris), L, 3, 4))
    p[filled] = planes[leaf_tris[filled]]
    leaf_m = np.ascontiguousarray(p.transpose(0, 2, 1, 3)).reshape(-1, 3 * L, 4)
    return BinaryBVH(node_lo, node_hi, node_left_dfs, node_right, node_leaf, leaf_tris, leaf_m,
                     depth)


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
    # The boxes of the current level's nodes when the sweep of the level above gave them
    # all (the union of the bins on either side of an SAH split is that child's box, to
    # the last bit: min and max round nothing), else None.
    boxes = None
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
        # take() gathers rows two to four times faster than lo[tri] (numpy 2.4).
        tri = perm.take(pos)
        if boxes is None:
            node_lo[ids] = np.minimum.reduceat(lo.take(tri, axis=0), off, axis=0)
            node_hi[ids] = np.maximum.reduceat(hi.take(tri, axis=0), off, axis=0)
        else:  # every node of this level is one side of an SAH split: its box is known
            node_lo[ids], node_hi[ids] = boxes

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
        c = cen.take(tri, axis=0)
        cmin = np.minimum.reduceat(c, off, axis=0)
        cmax = np.maximum.reduceat(c, off, axis=0)
        axis = np.argmax(cmax - cmin, axis=1)
        rows = np.arange(M)
        base = cmin[rows, axis]
        ext = cmax[rows, axis] - base
        scale = np.where(ext > 0, nb / np.where(ext > 0, ext, 1.0), 0.0)
        along = c.reshape(-1).take(3 * np.arange(total) + axis.take(seg))
        b = ((along - base.take(seg)) * scale.take(seg)).astype(np.int64)
        np.clip(b, 0, nb - 1, out=b)

        # --- per (node, bin): triangle count and bounding box
        key = seg * nb + b
        order = np.argsort(key, kind="stable")
        ks = key.take(order)
        gstart = np.flatnonzero(np.r_[True, ks[1:] != ks[:-1]])
        gkey = ks[gstart]
        ts = tri.take(order)
        # Bins are laid out bin-major, (nb, M, 3): the sweeps below then accumulate whole
        # rows of M nodes at a time (along the first axis), not 3 numbers at a time.
        where = (gkey % nb) * M + gkey // nb
        bin_lo = np.full((nb * M, 3), np.inf)
        bin_hi = np.full((nb * M, 3), -np.inf)
        bin_lo[where] = np.minimum.reduceat(lo.take(ts, axis=0), gstart, axis=0)
        bin_hi[where] = np.maximum.reduceat(hi.take(ts, axis=0), gstart, axis=0)
        bin_n = np.bincount(b * M + seg, minlength=nb * M).reshape(nb, M)
        bin_lo = bin_lo.reshape(nb, M, 3)
        bin_hi = bin_hi.reshape(nb, M, 3)

        # --- sweep: boxes/counts of bins [0..k] and [k+1..nb-1] for every boundary k
        l_lo, r_lo = _sweep(np.minimum, bin_lo)
        l_hi, r_hi = _sweep(np.maximum, bin_hi)
        l_n = np.cumsum(bin_n, axis=0)[:-1]
        r_n = count[None, :] - l_n
        with np.errstate(invalid="ignore"):
            cost = _half_area(l_lo, l_hi) * l_n + _half_area(r_lo, r_hi) * r_n
        cost[(l_n == 0) | (r_n == 0)] = np.inf
        cost = cost.T  # (M, nb - 1): node by node
        k_best = np.argmin(cost, axis=1)
        sah_ok = np.isfinite(cost[rows, k_best])

        boxes = None
        if depth <= _SAH_LEVELS:
            # All centroids equal (ext = 0): any split is as good as any other; halve.
            rank = np.arange(total) - off[seg]
            right = np.where(sah_ok[seg], b > k_best[seg], rank >= count[seg] // 2)
            if sah_ok[split].all():
                # The children's boxes, interleaved (left, right) as the next level's ids.
                sk, sn = k_best[split], rows[split]
                boxes = (np.stack([l_lo[sk, sn], r_lo[sk, sn]], axis=1).reshape(-1, 3),
                         np.stack([l_hi[sk, sn], r_hi[sk, sn]], axis=1).reshape(-1, 3))
        else:
            # Pathological inputs (say, triangles bunched exponentially towards a point)
            # can make the SAH peel off a few triangles per level. Past _SAH_LEVELS levels
            # every split is at the median along the widest axis, which halves each node
            # and bounds the depth by _SAH_LEVELS + log2(T).
            by_coord = np.lexsort((along, seg))
            rank = np.empty(total, dtype=np.int64)
            rank[by_coord] = np.arange(total) - off[seg[by_coord]]
            right = rank >= count[seg] // 2

        # --- partition: stable sort by (node, side) keeps every node's range contiguous
        order2 = np.argsort(seg * 2 + right, kind="stable")
        perm[pos] = tri.take(order2)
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


def _sweep(op, bins):
    """Running ``op`` (``np.minimum`` or ``np.maximum``) over the bins from either end.

    Parameters
    ----------
    op : ufunc
    bins : ndarray of shape (nb, ...)

    Returns
    -------
    left, right : ndarray of shape (nb - 1, ...)
        ``left[k]`` combines bins ``0 .. k``, ``right[k]`` bins ``k + 1 .. nb - 1``.

    Notes
    -----
    A Python loop over the ``nb`` bins, each step one ``op`` over whole rows: five times
    faster than ``op.accumulate(bins, axis=0)`` (numpy 2.4), which was a third of the
    fractal Box's build.
    """
    nb = len(bins)
    left = np.empty((nb - 1,) + bins.shape[1:], bins.dtype)
    right = np.empty_like(left)
    left[0] = bins[0]
    for k in range(1, nb - 1):
        op(left[k - 1], bins[k], out=left[k])
    right[nb - 2] = bins[nb - 1]
    for k in range(nb - 3, -1, -1):
        op(right[k + 1], bins[k + 1], out=right[k])
    return left, right


def _half_area(lo, hi):
    """Half the surface area of boxes ``(..., 3)``; empty boxes (lo > hi) give 0."""
    e = np.maximum(hi - lo, 0.0)
    return e[..., 0] * e[..., 1] + e[..., 1] * e[..., 2] + e[..., 2] * e[..., 0]

