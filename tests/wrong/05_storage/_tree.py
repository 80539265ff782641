"""A student-style locate_photons (Jensen's recursive search, one query at a time) with
switches for the typical mistakes (not a submission)."""
import heapq

import numpy as np


def make(size_offset=0, far_side=True, return_nodes=False, radius_squared=True, sort=True, squared=True,
         prune_with_radius=False, pad_with_last=False):
    def locate_photons(tree, points, k, max_radius=np.inf):
        photon = tree.node_photon
        pos = tree.position[photon]
        axis, split = tree.node_axis, tree.node_split
        n = len(photon)
        m = len(points)
        keep = k + size_offset
        dist2 = np.full((m, k), np.inf)
        index = np.full((m, k), -1, dtype=np.intp)
        for q in range(m):
            x = points[q]
            heap = []                     # (-d2, node): the largest distance on top
            bound = [max_radius * max_radius if radius_squared else max_radius]

            def visit(i):
                if i >= n:
                    return
                delta = x[axis[i]] - split[i]
                left, right = 2 * i + 1, 2 * i + 2
                near, far = (left, right) if delta < 0 else (right, left)
                visit(near)
                limit = np.sqrt(bound[0]) if prune_with_radius else bound[0]
                if far_side and delta * delta <= limit:
                    visit(far)
                d = pos[i] - x
                d2 = float(d @ d)
                if d2 <= bound[0]:
                    heapq.heappush(heap, (-d2, -i))
                    if len(heap) > keep:
                        heapq.heappop(heap)
                    if len(heap) == keep:
                        bound[0] = -heap[0][0]

            if n:
                visit(0)
            found = sorted((-a, -b) for a, b in heap)[:k]
            if not sort:
                found = found[::-1]
            for j, (d2, node) in enumerate(found):
                dist2[q, j] = d2 if squared else np.sqrt(d2)
                index[q, j] = node if return_nodes else photon[node]
            if pad_with_last and 0 < len(found) < k:
                dist2[q, len(found):] = dist2[q, len(found) - 1]
                index[q, len(found):] = index[q, len(found) - 1]
        return dist2, index

    return locate_photons
