"""Step 3 of the BVH: the batched walk of the 4-wide tree, as (ray, node) pairs on a stack.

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

The slab tests run in single precision on padded boxes (see :func:`.collapse.float32_boxes`
for why no hit can be lost); only the triangle tests (:func:`leaf_test`), which decide hits
and distances, run in double precision. (A batch of fewer than ``_FEW_RAYS_TRIANGLES / T``
rays skips the walk altogether, in :class:`~photonlab.geometry.bvh.BVH`: brute force is
cheaper than the walk's fixed steps.)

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

import numpy as np

from ..triangles import BARY_TOL

# The largest work item (ray, node pairs) processed in one step; bigger items are halved.
# Each step costs a fixed number of NumPy calls, so items should be large, but an item's
# temporaries (a few dozen values per pair) should stay in the cache. Measured on the
# fractal Box, the Matterhorn and the Mies house photon rays: 8 K to 32 K pairs are within
# noise of each other; one item for all 32 K rays of a batch (no halving) is 10-20 % slower.
_WORK_PAIRS = 16384

# Up to this many ray/box tests per call, _slab works on all three axes at once.
_SLAB_SMALL = 1024

# The float32 copy of a ray's best hit is raised by this factor, so that rounding it can
# never make the walk skip a box that holds a closer hit.
_BEST_SLACK = 1.0 + 1e-6


def walk(bvh, o, d, tm, any_hit=False):
    """Walk the 4-wide tree with a work stack of (ray, node) pairs (module docstring).

    A work item is three arrays of equal length: ray ids ``pr``, node codes ``pn`` and
    the distances ``pt`` at which the rays enter those nodes' boxes. A ray may appear
    in many pairs of an item and in many items. With ``any_hit`` a ray's first hit ends
    its walk (its pairs left on the stack fail their next test).

    Parameters
    ----------
    bvh : photonlab.geometry.bvh.BVH
        The tree: its wide tree (``_wide_child``, ``_box32``, ``_root``, ``_centre``,
        ``_root_lo``, ``_root_hi``, see :mod:`.collapse`) and leaves (``_leaf_m``,
        ``leaf_tris``, ``leaf_size``, ``eps``, see :mod:`.build`).
    o, d : ndarray, shape (n, 3)
        Ray origins and directions (checked, finite).
    tm : ndarray, shape (n,)
        Only hits with ``t < tm`` count.
    any_hit : bool, optional
        Stop each ray at its first hit before ``tm`` (shadow rays).

    Returns
    -------
    t : ndarray, shape (n,)
        Ray parameter of the closest hit (of some hit with ``any_hit``), ``inf`` for none.
    index : ndarray, shape (n,), int64
        The triangle hit, ``-1`` for none.
    """
    n = len(o)
    # The slab tests run in float32 on unit directions (see collapse.float32_boxes), with
    # distances ``s = t * |d|`` measured from where the ray enters the root box:
    # ``s_best`` is the best hit ``t`` in those units, ``s = (t |d| - s_in) * slack``.
    length = np.sqrt(np.einsum("ij,ij->i", d, d))
    unit = d / length[:, None]  # zero or NaN directions give NaN: never a hit
    # A direction component of exactly zero would give inf * 0 = NaN in the slab test
    # for a ray starting on a box face. Nudging it to +-1e-30 keeps 1/d finite (and
    # within float32): the slab of that axis then spans nothing or practically all s.
    inv = 1.0 / np.where(np.abs(unit) < 1e-30, np.copysign(1e-30, unit), unit)
    rel = o - bvh._centre
    t0 = (bvh._root_lo - rel) * inv
    t1 = (bvh._root_hi - rel) * inv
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
    work = [(rid, np.full(len(rid), bvh._root, dtype=np.int64), np.zeros(len(rid), np.float32))]
    child, box = bvh._wide_child, bvh._box32
    W = box.shape[3]
    L = bvh.leaf_size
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
            tk, k = leaf_test(bvh._leaf_m, bvh.eps, od, r, lf)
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
        # Nodes are gathered whole (box is node by node, see collapse.float32_boxes);
        # the transposed view then hands _slab rows of P pairs without a copy.
        bx = np.take(box, pn, axis=0).transpose(1, 2, 3, 0)  # (2, 3, W, P)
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
    idx[found] = bvh.leaf_tris.reshape(-1)[hit[found]]
    best[~found] = np.inf
    return best, idx


def leaf_test(leaf_m, eps, od, r, lf):
    """Closest hit of rays ``r`` among the ``leaf_size`` triangles of leaves ``lf``.

    Parameters
    ----------
    leaf_m : ndarray, shape (n_leaves, 3 * leaf_size, 4)
        Each leaf's plane/barycentric rows (:func:`.build.build_tree`).
    eps : float
        Hits need ``t > eps``.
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
    L = leaf_m.shape[1] // 3
    res = np.matmul(np.take(leaf_m, lf, axis=0), np.take(od, r, axis=0))  # (P, 3L, 2)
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
    ok = t > eps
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

