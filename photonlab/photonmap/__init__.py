"""Photon storage and nearest-neighbour search.

``PhotonMap``
    The photons (position, direction, power) and a k-nearest-neighbour
    query, backed either by SciPy's ``cKDTree`` or by ``BalancedKDTree``.
``BalancedKDTree``
    Jensen's left-balanced kd-tree in heap layout, in plain NumPy: the
    version to read when learning how photon lookup works.
``left_subtree_size``
    The "left-balanced median" rule that keeps the heap array complete.
``benchmark_knn``
    Build and query timings of both backends.
"""

from .kdtree import BalancedKDTree, left_subtree_size
from .photon_map import BACKENDS, PhotonMap, benchmark_knn

__all__ = ["BACKENDS", "BalancedKDTree", "PhotonMap", "benchmark_knn",
           "left_subtree_size"]
