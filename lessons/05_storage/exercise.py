"""Lesson 05 -- photon storage and the kd-tree: fill in both functions, then
``photonlab check storage``."""

import numpy as np


def store_photon(diffuse, specular_bounces, diffuse_bounces):
    """Decide which photons are stored, and in which map.

    A photon is stored where it hits a diffuse surface (some channel of ``diffuse`` above
    zero): always in the global map (paths ``L {S|D}* D``), and also in the caustics map
    when its path is ``L S+ D``, one or more specular bounces and no diffuse one before this
    surface. Purely specular surfaces store nothing.

    Parameters
    ----------
    diffuse : ndarray of shape (N, 3)
        Diffuse albedo at each photon's hit; zero for purely specular surfaces.
    specular_bounces : ndarray of shape (N,) int
        Specular reflections and refractions the photon has made since it left the light.
    diffuse_bounces : ndarray of shape (N,) int
        Diffuse reflections it has made.

    Returns
    -------
    global_map : ndarray of shape (N,) bool
        Store this photon in the global map.
    caustic_map : ndarray of shape (N,) bool
        Store it in the caustics map.
    """
    raise NotImplementedError("store_photon: store at diffuse surfaces; caustic photons are L S+ D")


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
    raise NotImplementedError("locate_photons: the k nearest photons, with a max-heap, pruning by the k-th distance")
