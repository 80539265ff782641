"""Step 2 of the BVH: the binary tree collapsed into the 4-wide tree the queries walk.

The tree walked (:mod:`.traverse`) is not the binary tree the SAH builds (:mod:`.build`)
but a *4-wide* one (:func:`collapse_to_wide`): every second level is left out, so that each
node has the four grandchildren as its children (a leaf met one level early takes a slot
itself; unused slots have NaN boxes, never hit). That halves the number of traversal steps
and of work items, while the slab tests per ray stay about the same. (An 8-wide tree is
faster for a handful of rays only. A depth-first walk of the 4-wide tree with per-ray
stacks and near-first ordering of the children was slower than the binary one: sorting
four children per ray costs more than it saves.)

A child slot holds a *code*: ``c >= 0`` an interior wide node, ``c < 0`` the leaf ``~c``,
so the walk tells leaves from interior nodes by sign, without a lookup. The slots' boxes
are stored as (lo/hi, axis, slot, node), so one ``np.take`` fetches all a step needs and
the slab arithmetic runs along long rows; :func:`float32_boxes` makes the single-precision
copy the slab tests read, padded so that no rounding can lose a hit.
"""

from __future__ import annotations

import numpy as np

# Binary levels per level of the tree the queries walk: 2 collapses the binary tree into a
# 4-wide one. 3 (8-wide) is faster only for a handful of rays, slower for large batches.
_WIDE_LEVELS = 2

# Padding of the float32 boxes, relative to the scene's size (see float32_boxes).
_BOX_PAD_REL = 1e-5


def collapse_to_wide(tree, levels=_WIDE_LEVELS):
    """The wide tree the queries walk: the binary tree with every ``levels``-th level kept.

    Each node of the wide tree is an interior node of the binary tree whose depth is a
    multiple of ``levels``; its ``W = 2**levels`` slots hold its descendants ``levels``
    levels down. A leaf met higher up takes one slot itself, and the slots it leaves
    unused get NaN boxes, which are never hit.

    Parameters
    ----------
    tree : BinaryBVH
        The binary tree (:func:`.build.build_tree`).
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
    K = len(tree.node_lo)
    is_leaf = tree.node_leaf >= 0
    inner = ~is_leaf
    code = np.where(is_leaf, ~tree.node_leaf, np.arange(K))
    kids = np.zeros((K, 2), dtype=np.int64)  # binary children, as codes
    kids[inner, 0] = code[tree.node_left[inner]]
    kids[inner, 1] = code[tree.node_right[inner]]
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

    leaf_node = np.empty(len(tree.leaf_tris), dtype=np.int64)
    leaf_node[tree.node_leaf[is_leaf]] = np.flatnonzero(is_leaf)
    node = np.where(codes >= 0, keep[np.maximum(codes, 0)], leaf_node[np.where(codes < 0, ~codes, 0)])
    box = np.empty((2, 3, W, len(keep)))
    for j, corner in enumerate((tree.node_lo, tree.node_hi)):
        c = corner[node]  # (M, W, 3)
        c[~valid] = np.nan
        box[j] = c.transpose(2, 1, 0)
    root = 0 if inner[0] else int(code[0])
    return codes.reshape(-1), box, root


def float32_boxes(wide_box, root_lo, root_hi, scale):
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

    Parameters
    ----------
    wide_box : ndarray, shape (2, 3, W, M), float64
        The wide tree's slot boxes (:func:`collapse_to_wide`).
    root_lo, root_hi : ndarray, shape (3,)
        Corners of the root box.
    scale : float
        Size of the scene.

    Returns
    -------
    centre : ndarray, shape (3,)
        Centre of the root box, the origin of the float32 coordinates.
    box32 : ndarray, shape (M, 2, 3, W), float32
        ``wide_box`` relative to ``centre``, padded by ``_BOX_PAD_REL * scale``, node by
        node: a node's 2 · 3 · W numbers lie side by side, so the walk gathers a node as
        one run of memory (``np.take(box32, nodes, axis=0)``). Gathering them from the
        (2, 3, W, M) layout reads 2 · 3 · W scattered values per node instead, and made
        the walk's slab steps three times slower.
    root_lo32, root_hi32 : ndarray, shape (3,), float64
        The root box relative to ``centre``, padded the same way.
    """
    pad = _BOX_PAD_REL * scale
    centre = 0.5 * (root_lo + root_hi)
    box = wide_box - centre[None, :, None, None]
    box[0] -= pad
    box[1] += pad
    return (centre, np.ascontiguousarray(box.transpose(3, 0, 1, 2), dtype=np.float32),
            root_lo - centre - pad, root_hi - centre + pad)
