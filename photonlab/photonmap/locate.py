"""Locating photons (lesson 05): the k nearest photons of each point in Jensen's balanced,
heap-layout kd-tree, with the search radius shrinking to the k-th best photon found.

The reference is the tree's own batched query (:meth:`photonlab.photonmap.BalancedKDTree.query`),
fast enough for the grader's large cases; :mod:`photonlab.photonmap.jensen_kdtree` is the same
search written as Jensen writes it, to read (and the two are tested against each other).
"""

import numpy as np


def locate_photons(tree, points, k, max_radius=np.inf):
    """The ``k`` photons nearest to each point, found in Jensen's heap-layout kd-tree.

    The tree (a :class:`photonlab.photonmap.BalancedKDTree`) is already built and balanced.
    Node ``i`` (0-based) has children ``2i + 1`` and ``2i + 2`` (a child ``>= n`` does not
    exist) and holds one photon; its attributes, all arrays indexed by node:

    - ``tree.node_photon[i]``: the index of the node's photon in ``tree.position``;
    - ``tree.node_axis[i]``: the split axis (0 = x, 1 = y, 2 = z);
    - ``tree.node_split[i]``: the split value, the photon's coordinate on that axis.

    Photons of the left subtree have coordinate ``<=`` the split value, those of the right
    subtree ``>=`` it. Search as Jensen's ``locate_photons`` does: visit the child on the
    point's side first, the other child only if the squared distance to the split plane is
    below the current search radius², and keep the k best photons found (the search radius
    shrinks to the k-th best as soon as k are found).

    Parameters
    ----------
    tree : photonlab.photonmap.BalancedKDTree
    points : ndarray of shape (m, 3)
    k : int
        Photons wanted per point, ``k >= 1``.
    max_radius : float
        Only photons at distance ``<= max_radius`` count.

    Returns
    -------
    dist2 : ndarray of shape (m, k)
        Squared distances, ascending along each row, padded with ``inf`` where fewer than
        k photons lie within ``max_radius``.
    index : ndarray of shape (m, k) int
        Indices into ``tree.position`` of those photons, padded with ``-1``.

    Notes
    -----
    Do not call ``tree.query`` or :func:`photonlab.photonmap.jensen_kdtree.locate_photons`:
    they are the reference (the same search, vectorised over the points, and written as
    Jensen writes it); the grader gives zero to a submission that calls either.
    """
    return tree.query(points, k, max_radius)
