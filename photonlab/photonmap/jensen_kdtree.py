"""Jensen's balanced kd-tree and his ``locate_photons``: the photon map to read.

Slides "Photon storage: the kd-tree"; Jensen, *Realistic Image Synthesis Using Photon
Mapping* (2001), ch. 6 and appendix B. Two steps, each a short function:

:func:`balance`
    Every node holds one photon and splits its photons at the median along the axis of
    their largest extent. The nodes live in one array in *heap order*, with no pointers:
    node ``i`` (0-based) has children ``2i + 1`` and ``2i + 2`` (Jensen's 1-based ``2i``
    and ``2i + 1``); a child ``>= n`` does not exist. The array has no holes because the
    split photon is the *left-balanced* median (:func:`left_subtree_size`), not the plain
    one.
:func:`locate_photons`
    The k nearest photons within ``max_radius``, kept in a max-heap whose root is the
    worst photon kept so far; the search radius shrinks to it once k photons are found.

This file is written for reading; it runs all query points together but recurses once
per visited node. :class:`~photonlab.photonmap.kdtree.BalancedKDTree` builds the same
heap level by level and searches it in batches of (query, node) pairs: the fast path,
tested against this one (``tests/test_jensen_kdtree.py``).
"""

from dataclasses import dataclass

import numpy as np

from .validate import _as_points, _check_k, _check_radius, _squared_distance

__all__ = ["HeapKDTree", "balance", "left_subtree_size", "locate_photons"]


def left_subtree_size(m):
    """Number of nodes in the left subtree of a complete binary tree.

    A complete binary tree with ``m`` nodes has full levels ``0 .. h-1`` and
    a partially filled last level ``h`` (``h = floor(log2 m)``), filled from
    the left.  The left subtree gets the full levels of its half plus as much
    of the last level as fits in the left half.  Putting the photon of this
    rank (along the split axis) at the node is Jensen's "left-balanced
    median": it is what keeps the heap array free of holes.

    Parameters
    ----------
    m : int or array_like of int, shape (s,)
        Subtree sizes, each >= 1.

    Returns
    -------
    int or ndarray of int64, shape (s,)
        Size of the left subtree; the right subtree has ``m - 1 - left``.

    Examples
    --------
    >>> left_subtree_size([1, 2, 3, 4, 5, 6, 7, 8])
    array([0, 1, 1, 2, 3, 3, 3, 4])
    """
    scalar = np.ndim(m) == 0
    m = np.atleast_1d(np.asarray(m, dtype=np.int64))
    if np.any(m < 1):
        raise ValueError("subtree sizes must be >= 1")
    # Float log2 can be off by one near powers of two; fix it with exact
    # integer comparisons so that 2**h <= m < 2**(h+1) always holds.
    h = np.floor(np.log2(m)).astype(np.int64)
    h -= (np.int64(1) << h) > m
    h += (np.int64(1) << (h + 1)) <= m
    half = np.where(h > 0, np.int64(1) << np.maximum(h - 1, 0), 0)
    last_level = m - ((np.int64(1) << h) - 1)       # nodes on level h
    left = np.where(h > 0, half - 1 + np.minimum(last_level, half), 0)
    return int(left[0]) if scalar else left


@dataclass(frozen=True)
class HeapKDTree:
    """A balanced kd-tree in heap layout: node ``i`` holds photon ``node_photon[i]``.

    Attributes
    ----------
    position : ndarray of shape (n, 3)
        The photons' positions; the tree's indices point into it.
    node_photon : ndarray of shape (n,) int
        Photon stored at heap node ``i``.
    node_axis : ndarray of shape (n,) int8
        Split axis of node ``i`` (0 = x, 1 = y, 2 = z).
    node_split : ndarray of shape (n,)
        Split value, ``position[node_photon[i], node_axis[i]]``. Photons of the left
        subtree lie ``<=`` it on that axis, photons of the right subtree ``>=`` it.
    """

    position: np.ndarray
    node_photon: np.ndarray
    node_axis: np.ndarray
    node_split: np.ndarray


def balance(position):
    """Jensen's ``balance``: the left-balanced kd-tree of the photons, in heap order.

    Parameters
    ----------
    position : array_like of shape (n, 3)
        Photon positions; duplicates are fine.

    Returns
    -------
    HeapKDTree
        The same heap as :class:`~photonlab.photonmap.kdtree.BalancedKDTree` builds.
    """
    position = _as_points("position", position)
    n = len(position)
    node_photon = np.empty(n, dtype=np.intp)
    node_axis = np.empty(n, dtype=np.int8)

    def balance_segment(node, photons):
        if photons.size == 0:
            return
        # Split where the photons spread the most: cells stay compact, searches prune well.
        axis = np.argmax(np.ptp(position[photons], axis=0))
        # Sort along that axis; equal coordinates by photon index, so duplicates split
        # the same way every time.
        photons = photons[np.lexsort((photons, position[photons, axis]))]
        median = left_subtree_size(photons.size)
        node_photon[node], node_axis[node] = photons[median], axis
        balance_segment(2 * node + 1, photons[:median])
        balance_segment(2 * node + 2, photons[median + 1:])

    balance_segment(0, np.arange(n))
    node_split = position[node_photon, node_axis]
    return HeapKDTree(position, node_photon, node_axis, node_split)


def locate_photons(tree, points, k, max_radius=np.inf):
    """Jensen's ``locate_photons``: the k nearest photons of each point, with a max-heap.

    The search of lesson 05, as Jensen writes it; its parameters, results and the tree's
    attributes are those of the exercise, :func:`photonlab.photonmap.locate.locate_photons`.
    For one point ``x``, visiting node ``i`` is (Jensen's appendix B)::

        δ = x[axis_i] − split_i
        visit the child on x's side first;
        visit the other child only if δ² ≤ d²_max     (no photon beyond the plane is closer)
        if photon_i is closer than the heap's root: it replaces the root, and sinks;
        d²_max = the root's distance²

    Each point's heap starts full of k placeholder photons at distance² ``max_radius²``,
    so ``d²_max`` is ``max_radius²`` until k photons are found, then the k-th best
    (Jensen keeps a count instead; the search is the same). Photons at equal distance
    are ranked by index, so the answer is unique. ``tree.query`` is the same search,
    vectorised for speed; the grader treats both as the reference.
    """
    points, k, r = _as_points("points", points), _check_k(k), _check_radius(max_radius)
    n = len(tree.node_photon)
    # Row q is point q's max-heap: entry 0 is the root, entry j has children 2j+1, 2j+2.
    # A placeholder has index n, after every real photon at the same distance.
    heap_d2 = np.full((len(points), k), r * r)
    heap_idx = np.full((len(points), k), n, dtype=np.intp)

    def locate(node, q):
        """Visit ``node`` for the points ``q`` (indices into ``points``) that reach it."""
        if node >= n or q.size == 0:
            return
        delta = points[q, tree.node_axis[node]] - tree.node_split[node]
        below = delta < 0
        left, right = 2 * node + 1, 2 * node + 2
        locate(left, q[below])                       # near side first ...
        locate(right, q[~below])
        far = delta * delta <= heap_d2[q, 0]         # ... far side if the plane is in reach
        locate(right, q[below & far])
        locate(left, q[~below & far])
        photon = tree.node_photon[node]
        d2 = _squared_distance(points[q], tree.position[photon])
        closer = _before(d2, photon, heap_d2[q, 0], heap_idx[q, 0])
        _replace_root(heap_d2, heap_idx, q[closer], d2[closer], photon)

    locate(0, np.arange(len(points)))
    # Read each heap out in order; placeholders become the padding (inf, -1).
    order = np.lexsort((heap_idx, heap_d2), axis=1)
    dist2 = np.take_along_axis(heap_d2, order, axis=1)
    index = np.take_along_axis(heap_idx, order, axis=1)
    placeholder = index == n
    dist2[placeholder], index[placeholder] = np.inf, -1
    return dist2, index


def _before(d2_a, index_a, d2_b, index_b):
    """Photon a ranks before photon b: nearer, or as near with a smaller index."""
    return (d2_a < d2_b) | ((d2_a == d2_b) & (index_a < index_b))


def _replace_root(heap_d2, heap_idx, rows, d2, index):
    """Put a new photon at the root of each of ``rows``' max-heaps and let it sink.

    Jensen's heap insert: while a child ranks after the new photon, the larger child
    moves up one level. ``rows`` are distinct; ``d2`` and ``index`` are their new photons.
    """
    k = heap_d2.shape[1]
    at = np.zeros(rows.size, dtype=np.intp)          # the new photon's slot, per row
    sinking = np.ones(rows.size, dtype=bool)
    while True:
        # The larger of the two children (indices past the heap's end are clamped to a real
        # entry, and has_child keeps those rows from sinking).
        child = np.minimum(2 * at + 1, k - 1)
        right = np.minimum(child + 1, k - 1)
        take_right = _before(heap_d2[rows, child], heap_idx[rows, child],
                             heap_d2[rows, right], heap_idx[rows, right])
        child = np.where(take_right, right, child)
        has_child = 2 * at + 1 < k
        sinking &= has_child & _before(d2, index, heap_d2[rows, child], heap_idx[rows, child])
        if not sinking.any():
            break
        s, up = sinking, rows[sinking]
        heap_d2[up, at[s]] = heap_d2[up, child[s]]          # the larger child moves up
        heap_idx[up, at[s]] = heap_idx[up, child[s]]
        at[s] = child[s]
    heap_d2[rows, at], heap_idx[rows, at] = d2, index
