"""Closest-hit kernels: TriangleSet against a plain Möller–Trumbore reference, BVH against
TriangleSet, and the awkward cases (edges, degenerate triangles, zero direction components,
t_max, rays starting inside the mesh's bounds)."""

import numpy as np
import pytest

from photonlab.geometry.bench_accel import (
    bench_batch_sizes,
    bench_bvh_scaling,
    bench_crossover,
    bvh_cost_growth,
    bench_triangle_set,
    cornell_box_triangles,
    heightfield_mesh,
    rays_at_mesh,
    sphere_mesh,
)
from photonlab.geometry.bvh import BVH, SMALL_MESH_TRIANGLES, make_accelerator
from photonlab.geometry.triangles import TriangleSet


@pytest.fixture(autouse=True)
def always_walk_the_tree(monkeypatch):
    """Tiny batches normally skip the tree (brute force is cheaper there); these tests are
    about the walk, so it is made to run for every batch. Tests of the shortcut itself
    undo this."""
    from photonlab.geometry import bvh as bvh_module

    monkeypatch.setattr(bvh_module, "_FEW_RAYS_TRIANGLES", 0)


# ---------------------------------------------------------------- reference


def moller_trumbore(v0, v1, v2, origin, direction, t_max=None, t_min=0.0):
    """Closest hit by the textbook Möller–Trumbore test, one triangle at a time.

    Returns (t, index, t_all) with t_all (N, T) the hit distance of every ray and
    triangle (inf for no hit), used to judge ties.
    """
    n, T = len(origin), len(v0)
    t_all = np.full((n, T), np.inf)
    for i in range(T):
        e1, e2 = v1[i] - v0[i], v2[i] - v0[i]
        p = np.cross(direction, e2)
        det = p @ e1
        with np.errstate(divide="ignore", invalid="ignore"):
            inv = 1.0 / det
            s = origin - v0[i]
            u = np.einsum("ij,ij->i", s, p) * inv
            q = np.cross(s, e1)
            v = np.einsum("ij,ij->i", direction, q) * inv
            t = (q @ e2) * inv
        area2 = np.linalg.norm(np.cross(e1, e2))
        ok = (area2 > 1e-12 * max(e1 @ e1, e2 @ e2)) & (det != 0)
        ok = ok & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > t_min)
        if t_max is not None:
            ok &= t < t_max
        t_all[ok, i] = t[ok]
    idx = np.argmin(t_all, axis=1)
    t = t_all[np.arange(n), idx]
    idx = np.where(np.isfinite(t), idx, -1)
    return t, idx, t_all


def assert_same_hits(t, idx, t_ref, idx_ref, t_all=None, rtol=1e-9):
    """Hit/miss must agree and distances match; the triangle may differ only on a tie."""
    t, idx = np.asarray(t), np.asarray(idx)
    assert t.dtype == np.float64 and idx.dtype == np.int64
    hit, hit_ref = idx >= 0, idx_ref >= 0
    np.testing.assert_array_equal(hit, hit_ref)
    np.testing.assert_array_equal(np.isinf(t), ~hit)
    np.testing.assert_allclose(t[hit], t_ref[hit], rtol=rtol, atol=1e-12)
    diff = np.flatnonzero(idx != idx_ref)
    if len(diff):
        assert t_all is not None, f"{len(diff)} rays hit another triangle"
        # A tie: the triangle we report must be hit, at (almost) the same distance.
        np.testing.assert_allclose(t_all[diff, idx[diff]], t_ref[diff], rtol=rtol)


def random_triangles(rng, T, size=0.3):
    centre = rng.uniform(0, 1, (T, 3))
    return tuple(centre + rng.normal(0, size, (T, 3)) for _ in range(3))


def random_rays(rng, n, lo=-0.5, hi=1.5, aim=None):
    """Random rays; with ``aim=(v0, v1, v2)`` half of them aim at points near triangles
    (barycentrics in [-0.1, 1.1], so some just miss an edge)."""
    o = rng.uniform(lo, hi, (n, 3))
    d = rng.normal(size=(n, 3))
    if aim is not None:
        v0, v1, v2 = aim
        k = n // 2
        i = rng.integers(0, len(v0), k)
        u, v = rng.uniform(-0.1, 1.1, (2, k, 1))
        d[:k] = v0[i] + u * (v1[i] - v0[i]) + v * (v2[i] - v0[i]) - o[:k]
    d *= rng.uniform(0.2, 5.0, (n, 1))  # not normalised on purpose
    return o, d


# ---------------------------------------------------------------- TriangleSet


@pytest.mark.parametrize("T,n", [(1, 500), (32, 3000), (300, 700)])
def test_triangle_set_matches_moller_trumbore(T, n):
    rng = np.random.default_rng(T)
    v0, v1, v2 = random_triangles(rng, T)
    o, d = random_rays(rng, n, aim=(v0, v1, v2))
    t, idx = TriangleSet(v0, v1, v2).intersect(o, d)
    t_ref, idx_ref, t_all = moller_trumbore(v0, v1, v2, o, d)
    assert (idx_ref >= 0).mean() > 0.15  # the test means something
    assert_same_hits(t, idx, t_ref, idx_ref, t_all)


def test_triangle_set_t_max_is_a_strict_upper_limit():
    rng = np.random.default_rng(1)
    v0, v1, v2 = random_triangles(rng, 40)
    o, d = random_rays(rng, 2000, aim=(v0, v1, v2))
    ts = TriangleSet(v0, v1, v2)
    t_full, _ = ts.intersect(o, d)
    t_max = rng.uniform(0, 2, len(o))
    t, idx = ts.intersect(o, d, t_max)
    t_ref, idx_ref, t_all = moller_trumbore(v0, v1, v2, o, d, t_max=t_max)
    assert_same_hits(t, idx, t_ref, idx_ref, t_all)
    # exactly at t_max is not a hit (shadow rays stop *before* the light)
    hit = np.isfinite(t_full)
    t2, idx2 = ts.intersect(o[hit], d[hit], t_full[hit])
    assert np.all(idx2 == -1) and np.all(np.isinf(t2))


def test_two_sided_and_direction_length():
    ts = TriangleSet([[0, 0, 0]], [[1, 0, 0]], [[0, 1, 0]])
    o = np.array([[0.2, 0.3, 1.0], [0.2, 0.3, -2.0], [0.2, 0.3, 1.0]])
    d = np.array([[0, 0, -1.0], [0, 0, 1.0], [0, 0, -4.0]])
    t, idx = ts.intersect(o, d)
    np.testing.assert_allclose(t, [1.0, 2.0, 0.25])
    np.testing.assert_array_equal(idx, [0, 0, 0])
    # and the ray going away from the triangle misses it
    t, idx = ts.intersect(o, -d)
    assert np.all(idx == -1) and np.all(np.isinf(t))


def test_no_self_hit_at_t_zero_but_tiny_offsets_hit():
    ts = TriangleSet([[0, 0, 0]], [[1, 0, 0]], [[0, 1, 0]])
    o = np.array([[0.2, 0.2, 0.0], [0.2, 0.2, 0.0], [0.2, 0.2, 1e-6]])
    d = np.array([[0, 0, 1.0], [0, 0, -1.0], [0, 0, -1.0]])
    t, idx = ts.intersect(o, d)
    np.testing.assert_array_equal(idx, [-1, -1, 0])
    np.testing.assert_allclose(t[2], 1e-6)


def test_degenerate_triangles_never_hit():
    a = np.zeros(3)
    v0 = np.array([a, a, [0, 0, 0], [0, 0, 0], [-1, -1, 0]])
    v1 = np.array([a, [1, 1, 0], [1, 1, 0], [1, 0, 0], [2, -1, 0]])
    v2 = np.array([a, [1, 1, 0], [0.3, 0.3, 0], [0, 1, 0], [-1, 2, 0]])
    # point, line (repeated vertex), line (collinear), a real triangle, a big real one
    o = np.array([[0.0, 0.0, 1.0], [0.5, 0.5, 1.0], [0.3, 0.3, 1.0], [0.1, 0.1, 1.0], [0.5, -0.5, 1.0]])
    d = np.tile([0, 0, -1.0], (5, 1))
    for acc in (TriangleSet(v0, v1, v2), BVH(v0, v1, v2, small=0)):
        t, idx = acc.intersect(o, d)
        # rays at the degenerate ones find the big triangle underneath instead (or the small)
        assert np.all(idx != 0) and np.all(idx != 1) and np.all(idx != 2)
        np.testing.assert_array_equal(idx, [3, 3, 3, 3, 4])
    only = TriangleSet(v0[:3], v1[:3], v2[:3])
    t, idx = only.intersect(o, d)
    assert np.all(idx == -1) and only.degenerate.all()


def test_empty_inputs():
    ts = TriangleSet(np.zeros((0, 3)), np.zeros((0, 3)), np.zeros((0, 3)))
    t, idx = ts.intersect(np.zeros((4, 3)), np.ones((4, 3)))
    assert np.all(np.isinf(t)) and np.all(idx == -1)
    v0, v1, v2 = cornell_box_triangles()
    for acc in (TriangleSet(v0, v1, v2), BVH(v0, v1, v2, small=0)):
        t, idx = acc.intersect(np.zeros((0, 3)), np.zeros((0, 3)))
        assert t.shape == (0,) and idx.shape == (0,)


def test_bad_shapes_raise():
    with pytest.raises(ValueError):
        TriangleSet(np.zeros((3, 2)), np.zeros((3, 2)), np.zeros((3, 2)))
    with pytest.raises(ValueError):
        TriangleSet(np.zeros((3, 3)), np.zeros((2, 3)), np.zeros((3, 3)))
    ts = TriangleSet(*cornell_box_triangles())
    with pytest.raises(ValueError):
        ts.intersect(np.zeros((3, 3)), np.zeros((4, 3)))
    with pytest.raises(ValueError):
        ts.intersect(np.zeros((3, 3)), np.ones((3, 3)), t_max=np.ones(4))


def test_cornell_box_photons_hit_where_reference_says():
    v0, v1, v2 = cornell_box_triangles()
    rng = np.random.default_rng(5)
    o = rng.uniform([10, 10, 10], [540, 540, 550], (3000, 3))
    d = rng.normal(size=(3000, 3))
    t, idx = TriangleSet(v0, v1, v2).intersect(o, d)
    t_ref, idx_ref, t_all = moller_trumbore(v0, v1, v2, o, d)
    assert_same_hits(t, idx, t_ref, idx_ref, t_all)


# ---------------------------------------------------------------- edges: no cracks


def grid_mesh(m, z=0.0):
    """An m x m grid of unit-square quads over [0, m]², split along alternating diagonals."""
    x = np.arange(m + 1, dtype=np.float64)
    X, Y = np.meshgrid(x, x, indexing="ij")
    P = np.stack([X, Y, np.full_like(X, z)], -1)
    a, b, c, d = P[:-1, :-1], P[1:, :-1], P[1:, 1:], P[:-1, 1:]
    flip = ((np.arange(m)[:, None] + np.arange(m)[None, :]) % 2 == 1)[..., None]
    # alternate the diagonal so that edges run in both diagonal directions
    t1 = (a, b, np.where(flip, d, c))
    t2 = (np.where(flip, b, a), c, d)
    return tuple(np.concatenate([u.reshape(-1, 3), w.reshape(-1, 3)]) for u, w in zip(t1, t2))


@pytest.mark.parametrize("make", [TriangleSet, lambda *v: BVH(*v, small=0)])
def test_rays_through_edges_and_vertices_hit(make):
    m = 8
    v0, v1, v2 = grid_mesh(m)
    acc = make(v0, v1, v2)
    # every grid point, every edge midpoint and points along the diagonals
    s = np.arange(0, m + 0.01, 0.5)
    X, Y = np.meshgrid(s, s, indexing="ij")
    pts = np.stack([X.ravel(), Y.ravel()], -1)
    diag = np.arange(0.0625, m, 0.125)
    pts = np.concatenate([pts, np.stack([diag, diag], -1), np.stack([diag, m - diag], -1)])
    target = np.c_[pts, np.zeros(len(pts))]
    rng = np.random.default_rng(3)
    for origin in (target + [0, 0, 3.0],                                   # straight down
                   target + np.c_[rng.normal(0, 1, (len(pts), 2)), np.full(len(pts), 2.0)],
                   target - [0, 0, 5.0]):                                  # from below
        t, idx = acc.intersect(origin, target - origin)
        assert np.all(idx >= 0), f"{np.sum(idx < 0)} rays slipped through the mesh"
        np.testing.assert_allclose(t, 1.0, rtol=1e-9)


@pytest.mark.parametrize("make", [TriangleSet, lambda *v: BVH(*v, small=0)])
def test_bumpy_mesh_is_watertight_at_vertices_and_edges(make):
    v0, v1, v2 = heightfield_mesh(800, seed=6)
    acc = make(v0, v1, v2)
    inner = lambda p: np.all((p[:, :2] > 1e-9) & (p[:, :2] < 1 - 1e-9), axis=1)
    targets = np.concatenate([v0, (v0 + v1) / 2, (v1 + v2) / 2, (v2 + v0) / 2])
    targets = targets[inner(targets)]  # border points may lie outside the mesh for oblique rays
    rng = np.random.default_rng(4)
    origin = targets + np.c_[rng.normal(0, 0.3, (len(targets), 2)), rng.uniform(0.5, 1, len(targets))]
    t, idx = acc.intersect(origin, targets - origin)
    assert np.all(idx >= 0)
    assert np.all(t <= 1 + 1e-9)  # nothing behind the target point is reported first


def test_shared_edge_of_two_triangles_in_space():
    # Two triangles sharing an oblique edge, rays aimed at points of that edge.
    p, q = np.array([0.1, 0.2, 0.3]), np.array([0.9, 0.7, 0.4])
    a, b = np.array([0.0, 1.0, 0.2]), np.array([1.0, -0.2, 0.5])
    ts = TriangleSet([p, p], [q, b], [a, q])
    w = np.linspace(0, 1, 101)[:, None]
    target = p + w * (q - p)
    rng = np.random.default_rng(9)
    origin = target + rng.normal(0, 1, target.shape) * 2
    t, idx = ts.intersect(origin, target - origin)
    assert np.all(idx >= 0)


# ---------------------------------------------------------------- BVH against brute force


def check_bvh(v0, v1, v2, o, d, t_max=None, every=1, **kw):
    """The BVH's hits of every ray, checked against brute force on every ``every``-th ray
    (brute force costs rays x triangles)."""
    bvh = BVH(v0, v1, v2, small=0, **kw)
    t_every, idx_every = bvh.intersect(o, d, t_max)
    o, d, t, idx = o[::every], d[::every], t_every[::every], idx_every[::every]
    t_max = None if t_max is None else t_max[::every]
    t_ref, idx_ref = TriangleSet(v0, v1, v2).intersect(o, d, t_max)
    # Ties between triangles: accept any triangle hit at the same distance.
    diff = np.flatnonzero(idx != idx_ref)
    t_all = None
    if len(diff):
        sub = moller_trumbore(v0, v1, v2, o[diff], d[diff], t_max=None if t_max is None else t_max[diff])[2]
        t_all = np.full((len(o), len(v0)), np.inf)
        t_all[diff] = sub
    assert_same_hits(t, idx, t_ref, idx_ref, t_all)
    return bvh, t_every, idx_every


@pytest.mark.parametrize("T", [65, 300, 3000])
def test_bvh_matches_brute_force_on_triangle_soup(T):
    rng = np.random.default_rng(T)
    v0, v1, v2 = random_triangles(rng, T, size=0.05)
    o, d = random_rays(rng, 4000, aim=(v0, v1, v2))  # many start inside the bounds
    bvh, t, idx = check_bvh(v0, v1, v2, o, d)
    assert (idx >= 0).mean() > 0.2
    assert bvh.depth > 2


@pytest.mark.parametrize("T,leaf", [(2000, 4), (20000, 8), (5000, 1)])
def test_bvh_matches_brute_force_on_heightfield(T, leaf):
    v0, v1, v2 = heightfield_mesh(T, seed=T)
    o, d = rays_at_mesh(v0, v1, v2, 3000, seed=2)
    _, t, idx = check_bvh(v0, v1, v2, o, d, leaf_size=leaf, every=1 if T < 10000 else 8)
    assert (idx >= 0).mean() > 0.9


def test_bvh_misses_t_max_and_rays_inside():
    rng = np.random.default_rng(7)
    v0, v1, v2 = sphere_mesh(2000, centre=(0.5, 0.5, 0.5), radius=0.4)
    n = 3000
    o = rng.uniform(0.2, 0.8, (n, 3))  # inside the sphere: every ray hits
    d = rng.normal(size=(n, 3))
    o[:500] = [3.0, 3.0, 3.0]  # far outside, pointing away: misses everything
    d[:500] = rng.uniform(0.1, 1.0, (500, 3))
    t_max = np.where(rng.random(n) < 0.5, rng.uniform(0, 0.5, n), np.inf)
    check_bvh(v0, v1, v2, o, d)
    _, t, idx = check_bvh(v0, v1, v2, o, d, t_max)
    assert np.all(idx[:500] == -1)
    assert np.all(t[idx >= 0] < t_max[idx >= 0])


def test_bvh_axis_parallel_rays_with_zero_components():
    m = 16
    v0, v1, v2 = grid_mesh(m)  # in the plane z = 0: every node box is flat in z
    rng = np.random.default_rng(11)
    n = 2000
    xy = np.round(rng.uniform(-1, m + 1, (n, 2)) * 4) / 4  # often exactly on edges/vertices
    o = np.c_[xy, rng.choice([-2.0, 2.0], n)]
    d = np.zeros((n, 3))
    d[:, 2] = -np.sign(o[:, 2])
    d[::3, 2] *= 0.5
    d[1::7, 0] = -0.0  # negative zero must behave like zero
    # rays lying in the mesh plane and along its grid lines (they must not crash or hit)
    o[:100, 2] = 0.0
    d[:100] = [1.0, 0.0, 0.0]
    _, t, idx = check_bvh(v0, v1, v2, o, d)
    inside = (xy[100:] >= 0).all(1) & (xy[100:] <= m).all(1)
    np.testing.assert_array_equal(idx[100:] >= 0, inside)
    # and in a box made of axis-aligned walls, axis-parallel rays from inside always hit
    v0, v1, v2 = cornell_box_triangles()
    axes = np.repeat(np.eye(3), 2, axis=0) * np.array([1, -1] * 3)[:, None]
    o = np.repeat(rng.uniform(20, 530, (200, 3)), 6, axis=0)
    d = np.tile(axes, (200, 1))
    keep = d[:, 2] >= 0  # the box is open towards -z
    _, t, idx = check_bvh(v0, v1, v2, o[keep], d[keep])
    assert np.all(idx >= 0)


def test_bvh_zero_direction_never_hits():
    v0, v1, v2 = heightfield_mesh(500)
    o = np.array([[0.5, 0.5, 0.0], [0.5, 0.5, 1.0]])
    t, idx = BVH(v0, v1, v2, small=0).intersect(o, np.zeros((2, 3)))
    assert np.all(idx == -1)


def test_bvh_structure_holds_every_triangle_once_in_boxes_that_contain_it():
    v0, v1, v2 = heightfield_mesh(20000, seed=4)
    bvh = BVH(v0, v1, v2, small=0, leaf_size=4)
    tris = bvh.leaf_tris[bvh.leaf_tris >= 0]
    np.testing.assert_array_equal(np.sort(tris), np.arange(len(v0)))
    assert bvh.leaf_tris.shape[1] == 4
    # every triangle lies in its leaf's box, every child box in its parent's box
    leaf_node = np.full(len(bvh.leaf_tris), -1)
    leaf_node[bvh.node_leaf[bvh.node_leaf >= 0]] = np.flatnonzero(bvh.node_leaf >= 0)
    owner = np.repeat(leaf_node, (bvh.leaf_tris >= 0).sum(1))
    order = bvh.leaf_tris[bvh.leaf_tris >= 0]
    for v in (v0, v1, v2):
        assert np.all(v[order] >= bvh.node_lo[owner]) and np.all(v[order] <= bvh.node_hi[owner])
    inner = np.flatnonzero(bvh.node_left >= 0)
    for kids in (bvh.node_left[inner], bvh.node_right[inner]):
        assert np.all(bvh.node_lo[kids] >= bvh.node_lo[inner])
        assert np.all(bvh.node_hi[kids] <= bvh.node_hi[inner])
    np.testing.assert_array_equal(bvh.node_left[inner], inner + 1)  # depth-first layout
    assert bvh.depth <= 2 * np.log2(len(v0))


@pytest.mark.parametrize("seed, T, leaf, bins, copies", [(4, 20000, 4, 16, 0), (5, 3000, 2, 4, 0), (6, 777, 1, 2, 0),
                                                         (7, 5000, 8, 32, 0), (8, 2000, 4, 16, 300)])
def test_bvh_boxes_are_exactly_the_bounds_of_their_triangles(seed, T, leaf, bins, copies):
    # The build takes a child's box from the SAH sweep's bins instead of its triangles:
    # it must be the same box, to the last bit, for every node (no looser, no tighter).
    # Copies of one triangle make nodes whose centroids all coincide, which are halved
    # instead, and whose level's boxes come from the triangles.
    from photonlab.geometry.bvh.build import _build_sah

    v0, v1, v2 = (np.concatenate([v, np.repeat(v[:1], copies, axis=0)]) for v in heightfield_mesh(T, seed=seed))
    lo = np.minimum(np.minimum(v0, v1), v2)
    hi = np.maximum(np.maximum(v0, v1), v2)
    node_lo, node_hi, node_left, node_leaf, leaf_start, leaf_count, perm, _ = _build_sah(
        lo, hi, (lo + hi) * 0.5, leaf, bins)
    want_lo = np.full_like(node_lo, np.inf)
    want_hi = np.full_like(node_hi, -np.inf)
    for k in range(len(node_lo) - 1, -1, -1):  # a node's children are numbered after it
        if node_leaf[k] >= 0:
            tris = perm[leaf_start[node_leaf[k]]:leaf_start[node_leaf[k]] + leaf_count[node_leaf[k]]]
            want_lo[k], want_hi[k] = lo[tris].min(0), hi[tris].max(0)
        else:
            kids = [node_left[k], node_left[k] + 1]
            want_lo[k], want_hi[k] = want_lo[kids].min(0), want_hi[kids].max(0)
    np.testing.assert_array_equal(node_lo, want_lo)
    np.testing.assert_array_equal(node_hi, want_hi)


def test_sweep_is_the_running_minimum_and_maximum_from_either_end():
    from photonlab.geometry.bvh.build import _sweep

    rng = np.random.default_rng(3)
    for nb in (2, 3, 16, 33):
        bins = rng.standard_normal((nb, 7, 3))
        bins[rng.random(bins.shape) < 0.2] = np.inf
        for op, acc in ((np.minimum, np.minimum.accumulate), (np.maximum, np.maximum.accumulate)):
            left, right = _sweep(op, bins)
            np.testing.assert_array_equal(left, acc(bins, axis=0)[:-1])
            np.testing.assert_array_equal(right, acc(bins[::-1], axis=0)[::-1][1:])


def test_bvh_identical_triangles_and_clustered_centroids():
    # All centroids equal (the SAH cannot bin them) plus a far outlier.
    rng = np.random.default_rng(2)
    n = 200
    base = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float)
    v = [np.repeat(base[i][None], n, 0) + rng.normal(0, 1e-3, (n, 3)) * [1, 1, 0] for i in range(3)]
    v = [np.concatenate([vi, vi[:5] + 100.0]) for vi in v]
    o = rng.uniform(-0.5, 1.5, (1000, 3))
    o[:, 2] = 1.0
    d = np.tile([0, 0, -1.0], (1000, 1))
    check_bvh(*v, o, d)


def test_bvh_depth_stays_bounded_on_pathological_input():
    # Triangles shrinking geometrically towards the origin: the SAH would peel off a few
    # per level (depth ~80); median splits past _SAH_LEVELS keep the tree shallower.
    from photonlab.geometry import bvh as bvh_module

    k = np.arange(600)
    x = 100 * 1.5 ** -k.astype(float)
    z = np.zeros_like(x)
    v0 = np.c_[x, z, z]
    v1, v2 = v0 + np.c_[0.1 * x, z, z], v0 + np.c_[z, 0.1 * x, z]
    bvh = BVH(v0, v1, v2, small=0)
    assert bvh.depth <= bvh_module._SAH_LEVELS + np.log2(len(v0)) + 1
    rng = np.random.default_rng(0)
    o = np.c_[100 * rng.random(2000) ** 8, 10 * rng.random(2000) ** 8, np.ones(2000)]
    d = np.tile([0, 0, -1.0], (2000, 1))
    _, _, idx = check_bvh(v0, v1, v2, o, d)
    assert (idx >= 0).sum() > 100


def test_scalar_and_nan_t_max():
    v0, v1, v2 = heightfield_mesh(1000)
    o, d = rays_at_mesh(v0, v1, v2, 500)
    for acc in (TriangleSet(v0, v1, v2), BVH(v0, v1, v2, small=0)):
        t, idx = acc.intersect(o, d)
        t2, idx2 = acc.intersect(o, d, float(np.median(t)))
        np.testing.assert_array_equal(idx2 >= 0, t < np.median(t))
        _, idx3 = acc.intersect(o, d, np.full(len(o), np.nan))
        assert np.all(idx3 == -1)


def test_bvh_is_deterministic_and_small_meshes_delegate():
    v0, v1, v2 = heightfield_mesh(3000)
    o, d = rays_at_mesh(v0, v1, v2, 2000)
    a = BVH(v0, v1, v2).intersect(o, d)
    b = BVH(v0, v1, v2).intersect(o, d)
    np.testing.assert_array_equal(a[0], b[0])
    np.testing.assert_array_equal(a[1], b[1])
    box = cornell_box_triangles()
    small = BVH(*box)
    assert small._brute is not None and "brute" in repr(small)
    o = np.random.default_rng(0).uniform(50, 500, (1000, 3))
    d = np.random.default_rng(1).normal(size=(1000, 3))
    np.testing.assert_array_equal(small.intersect(o, d)[1], TriangleSet(*box).intersect(o, d)[1])


def test_make_accelerator_chooses_by_size():
    box = cornell_box_triangles()
    assert isinstance(make_accelerator(*box), TriangleSet)
    big = heightfield_mesh(4 * SMALL_MESH_TRIANGLES)
    acc = make_accelerator(*big)
    assert isinstance(acc, BVH) and acc._brute is None
    o, d = rays_at_mesh(*big, 1000)
    np.testing.assert_array_equal(acc.intersect(o, d)[1], TriangleSet(*big).intersect(o, d)[1])


def test_large_scale_and_offset_scene():
    # Millimetre-sized scene far from the origin: epsilons must scale with the scene.
    v0, v1, v2 = heightfield_mesh(2000, seed=8)
    shift, scale = np.array([1e4, -3e3, 5e2]), 550.0
    v0, v1, v2 = (v * scale + shift for v in (v0, v1, v2))
    o, d = rays_at_mesh(v0, v1, v2, 2000)
    check_bvh(v0, v1, v2, o, d)




@pytest.mark.parametrize("shift,size,far", [(0.0, 1.0, 1.0), (1e6, 1.0, 1e3), (-3e4, 5e3, 1e5)])
def test_float32_slabs_never_lose_a_hit(shift, size, far):
    # The tree's slab tests run in float32: aim every ray at a point inside a triangle (a
    # sure hit) from near and from far away (up to `far` scene sizes), in a scene of size
    # `size` shifted `shift` away from the origin, with direction lengths from 1e-6 to 1e3
    # times the distance.
    # The closest hit must be exactly brute force's, i.e. no box holding it was skipped.
    rng = np.random.default_rng(17)
    v0, v1, v2 = closed_bumpy_box(600, seed=2)
    v0, v1, v2 = (v * size + shift for v in (v0, v1, v2))
    n = 3000
    tri = rng.integers(0, len(v0), n)
    # inside, away from the edges: the float64 triangle test itself loses about
    # 1e-16 * distance / triangle size of barycentric precision, 1e-8 from 1e5 sizes away
    a, b = rng.uniform(0.05, 0.9, n), rng.uniform(0.05, 0.9, n)
    flip = a + b > 0.95
    a[flip], b[flip] = 0.95 - a[flip], 0.95 - b[flip]
    # and a third exactly at corners, which lie on the faces of their leaves' boxes
    corner = rng.random(n) < 1 / 3
    a[corner], b[corner] = rng.integers(0, 2, (2, int(corner.sum())))
    target = v0[tri] + a[:, None] * (v1[tri] - v0[tri]) + b[:, None] * (v2[tri] - v0[tri])
    away = rng.standard_normal((n, 3))
    away /= np.linalg.norm(away, axis=1, keepdims=True)
    dist = size * np.exp(rng.uniform(np.log(1e-3), np.log(far), n))
    o = target + away * dist[:, None]
    # (t of the hit is 1 / length, which must stay above eps = 1e-9 * scale: t counts in
    # units of the direction's length)
    d = (target - o) * np.exp(rng.uniform(np.log(1e-6), np.log(1e3), n))[:, None]
    t, idx = BVH(v0, v1, v2, small=0).intersect(o, d)
    t_ref, idx_ref = TriangleSet(v0, v1, v2).intersect(o, d)
    assert np.all(idx[~corner] >= 0)  # every ray was aimed at a triangle
    assert np.mean(idx[corner] >= 0) > 0.9  # (a corner may be in a crack between walls)
    # At a corner several triangles tie: the same distance is all that can be asked.
    np.testing.assert_array_equal(idx >= 0, idx_ref >= 0)
    np.testing.assert_allclose(t, t_ref, rtol=1e-9)


def test_rays_grazing_axis_aligned_walls_and_box_faces():
    # Flat walls make boxes of zero thickness (padded); rays skimming along them, or
    # starting exactly on them, are the slab test's worst case.
    m = 40
    x = np.linspace(0.0, 1.0, m + 1)
    X, Y = np.meshgrid(x, x, indexing="ij")
    P = np.stack([X, Y, np.zeros_like(X)], axis=-1)
    a, b = P[:-1, :-1].reshape(-1, 3), P[1:, :-1].reshape(-1, 3)
    c, d_ = P[1:, 1:].reshape(-1, 3), P[:-1, 1:].reshape(-1, 3)
    floor = (np.concatenate([a, a]), np.concatenate([b, c]), np.concatenate([c, d_]))
    wall = tuple(np.roll(v, 1, axis=1) for v in floor)  # the same grid in the plane x = 0
    v0, v1, v2 = (np.concatenate([f, w]) for f, w in zip(floor, wall))
    rng = np.random.default_rng(3)
    n = 4000
    o = rng.random((n, 3))
    o[: n // 2, 2] = 0.0  # starting on the floor
    o[n // 2:, 0] = rng.choice([0.0, 1e-12, -1e-12], n - n // 2)  # on or a hair off the wall
    d = rng.standard_normal((n, 3))
    d[: n // 4, 2] = rng.choice([0.0, 1e-9, -1e-9], n // 4)  # skimming the floor
    d[n // 2: 3 * n // 4, 0] = 0.0  # parallel to the wall
    check_bvh(v0, v1, v2, o, d)


def closed_bumpy_box(n_per_wall=2000, seed=0):
    """Six heightfields on the faces of the unit cube, bumps inwards: a small fractal Box
    (with cracks along its edges, where the heightfields do not meet)."""
    v = heightfield_mesh(n_per_wall, seed=seed, amplitude=0.03)
    walls = []
    for axis in range(3):
        for side in (0.0, 1.0):
            w = []
            for c in v:
                c = c.copy()
                h = np.abs(c[:, 2]) if side == 0.0 else 1.0 - np.abs(c[:, 2])
                c = np.roll(np.c_[c[:, :2], h], axis + 1, axis=1)
                w.append(c)
            walls.append(w)
    return tuple(np.concatenate([w[i] for w in walls]) for i in range(3))


def bounce_rays(v0, v1, v2, n, seed):
    """Photon-like rays: from just off random points of random triangles, into the box."""
    rng = np.random.default_rng(seed)
    i = rng.integers(0, len(v0), n)
    u, w = rng.uniform(0, 0.5, (2, n, 1))
    p = v0[i] + u * (v1[i] - v0[i]) + w * (v2[i] - v0[i])
    nrm = np.cross(v1[i] - v0[i], v2[i] - v0[i])
    nrm /= np.linalg.norm(nrm, axis=1, keepdims=True)
    d = rng.normal(size=(n, 3))
    d *= np.where(np.einsum("ij,ij->i", d, 0.5 - p) < 0, -1.0, 1.0)[:, None]
    s = np.where(np.einsum("ij,ij->i", d, nrm) > 0, 1.0, -1.0)[:, None]
    return p + 1e-7 * s * nrm, d


@pytest.mark.parametrize("n", [1, 2, 7, 40, 300])
def test_bvh_small_batches_of_rays_from_surfaces(n):
    # The long tail of Russian roulette: few rays per call, each starting on a surface.
    v0, v1, v2 = closed_bumpy_box(1500, seed=n)
    o, d = bounce_rays(v0, v1, v2, n, seed=n)
    _, t, idx = check_bvh(v0, v1, v2, o, d)
    assert n < 40 or (idx >= 0).mean() > 0.8  # most rays hit a wall (some escape by the edges)
    # one call with all rays and one call per ray agree
    bvh = BVH(v0, v1, v2, small=0)
    one = [bvh.intersect(o[j:j + 1], d[j:j + 1]) for j in range(min(n, 10))]
    np.testing.assert_array_equal(np.concatenate([x[0] for x in one]), t[:len(one)])


def test_bvh_splitting_of_work_items_and_slab_paths(monkeypatch):
    # Tiny work items force many halvings; both slab code paths must agree with brute force.
    from photonlab.geometry import bvh as bvh_module
    from photonlab.geometry.bvh import traverse as traverse_module

    v0, v1, v2 = closed_bumpy_box(1000, seed=3)
    o, d = bounce_rays(v0, v1, v2, 2000, seed=5)
    t_max = np.where(np.arange(2000) % 3 == 0, 0.3, np.inf)
    ref = BVH(v0, v1, v2, small=0).intersect(o, d, t_max)
    for pairs, small in ((5, 0), (5, 10 ** 9), (300, 0), (1 << 40, 10 ** 9)):
        monkeypatch.setattr(traverse_module, "_WORK_PAIRS", pairs)
        monkeypatch.setattr(traverse_module, "_SLAB_SMALL", small)
        _, t, idx = check_bvh(v0, v1, v2, o, d, t_max)
        np.testing.assert_array_equal(t, ref[0])
    monkeypatch.setattr(bvh_module, "_RAY_BATCH", 333)  # several ray batches
    _, t, _ = check_bvh(v0, v1, v2, o, d, t_max)
    np.testing.assert_array_equal(t, ref[0])


@pytest.mark.parametrize("leaf", [1, 4])
def test_bvh_wide_tree_reaches_every_leaf_once_with_its_box(leaf):
    v0, v1, v2 = heightfield_mesh(3000, seed=1)
    bvh = BVH(v0, v1, v2, small=0, leaf_size=leaf)
    child, box = bvh._wide_child, bvh._wide_box
    W = box.shape[2]
    assert W == 4 and box.shape[3] * W == len(child)
    leaf_node = np.full(len(bvh.leaf_tris), -1)
    leaf_node[bvh.node_leaf[bvh.node_leaf >= 0]] = np.flatnonzero(bvh.node_leaf >= 0)
    seen, nodes = [], np.array([bvh._root])
    visits = np.zeros(box.shape[3], dtype=int)
    while len(nodes):
        visits[nodes] += 1
        slots = (nodes[:, None] * W + np.arange(W)).reshape(-1)
        used = ~np.isnan(box[0, 0].T.reshape(-1)[slots])
        codes = child[slots[used]]
        lo = box[0].transpose(2, 1, 0).reshape(-1, 3)[slots[used]]
        hi = box[1].transpose(2, 1, 0).reshape(-1, 3)[slots[used]]
        lf = codes < 0
        np.testing.assert_array_equal(lo[lf], bvh.node_lo[leaf_node[~codes[lf]]])
        np.testing.assert_array_equal(hi[lf], bvh.node_hi[leaf_node[~codes[lf]]])
        seen.append(~codes[lf])
        nodes = codes[~lf]
    np.testing.assert_array_equal(np.sort(np.concatenate(seen)), np.arange(len(bvh.leaf_tris)))
    np.testing.assert_array_equal(visits, 1)  # every wide node is some node's child (or the root)
    # about half the binary levels are left out
    assert box.shape[3] < 0.6 * np.sum(bvh.node_left >= 0)


def test_bvh_root_that_is_a_leaf():
    rng = np.random.default_rng(12)
    v0, v1, v2 = random_triangles(rng, 3)
    o, d = random_rays(rng, 500, aim=(v0, v1, v2))
    bvh, t, idx = check_bvh(v0, v1, v2, o, d, leaf_size=4)
    assert bvh.depth == 1 and bvh._root < 0 and (idx >= 0).any()


# ---------------------------------------------------------------- benchmarks run


def test_benchmarks_return_tables():
    r = bench_triangle_set(n_rays=20_000)
    assert r["triangles"] == 32 and r["rays_per_s"] > 0 and 0.5 < r["hit_fraction"] <= 1
    rows = bench_bvh_scaling(sizes=(1000, 4000), n_rays=5000)
    assert [set(x) >= {"triangles", "build_s", "rays_per_s", "seconds_per_ray"} for x in rows] == [True, True]
    assert all(x["hit_fraction"] > 0.9 for x in rows)
    rows = bench_crossover(sizes=(32, 100), n_rays=2000, repeat=1)
    assert len(rows) == 2 and rows[0]["triangles"] == 32


def test_bvh_cost_growth_is_the_median_of_rounds_timed_in_turns():
    m = bvh_cost_growth(small=200, large=3000, n_rays=3000, rounds=3)
    assert len(m["rounds"]) == 3 and m["growth"] == float(np.median(m["rounds"]))
    a, b = m["triangles"]
    assert a < b and m["log_ratio"] == pytest.approx(np.log(b) / np.log(a))
    assert all(x > 0 for x in m["seconds_per_ray"])


def test_batch_size_benchmark_returns_a_row_per_size():
    rows = bench_batch_sizes(batch_sizes=(1, 30, 2000), n_triangles=2000, repeat=1)
    assert [r["rays"] for r in rows] == [1, 30, 2000]
    assert rows[0]["calls"] == 1000 and rows[2]["calls"] == 1
    assert all(r["seconds_per_ray"] > 0 for r in rows)


def test_tiny_batches_go_to_brute_force_and_agree_with_the_walk(monkeypatch):
    from photonlab.geometry import bvh as bvh_module

    v0, v1, v2 = closed_bumpy_box(200, seed=4)
    o, d = bounce_rays(v0, v1, v2, 3, seed=9)
    bvh = BVH(v0, v1, v2, small=0)
    walked = bvh.intersect(o, d)
    assert bvh._few is None
    monkeypatch.setattr(bvh_module, "_FEW_RAYS_TRIANGLES", 3 * len(v0))
    shortcut = bvh.intersect(o, d)
    assert bvh._few is not None  # the brute-force set was used
    np.testing.assert_allclose(shortcut[0], walked[0], rtol=1e-12)
    np.testing.assert_array_equal(shortcut[1], walked[1])
    # and with a t_max that cuts some hits off
    t_max = np.array([0.5 * walked[0][0], np.inf, walked[0][2] * 1.01])
    a = bvh.intersect(o, d, t_max)
    monkeypatch.setattr(bvh_module, "_FEW_RAYS_TRIANGLES", 0)
    b = bvh.intersect(o, d, t_max)
    np.testing.assert_array_equal(a[1], b[1])


@pytest.mark.parametrize("limited", [False, True])
def test_scene_geometry_takes_the_closer_of_mesh_and_spheres(limited):
    # SceneGeometry casts against the BVH and the spheres; the answer must be the closer of
    # the two separate answers, within t_max (the fractal Box's case: a big mesh and two
    # balls).
    from photonlab.geometry import SceneGeometry
    from photonlab.geometry.spheres import intersect_spheres
    from photonlab.scenes import load_scene

    scene = load_scene("fractal_box", resolution=12)
    geom = SceneGeometry(scene)
    assert isinstance(geom.accelerator, BVH)
    rng = np.random.default_rng(5)
    lo, hi = scene.bounds
    n = 4000
    o = lo + (hi - lo) * rng.random((n, 3))
    d = rng.standard_normal((n, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    t_max = rng.uniform(0.1, 1.0, n) * scene.scale if limited else None
    hit = geom.intersect(o, d, t_max)
    tt, it = geom.accelerator.intersect(o, d, t_max)
    ts, si = intersect_spheres(o, d, geom.sphere_center, geom.sphere_radius, geom.epsilon)
    if limited:
        ts = np.where(ts < t_max, ts, np.inf)
    sphere = ts <= tt
    assert sphere.any() and (~sphere & (it >= 0)).any()
    np.testing.assert_allclose(hit.t, np.where(sphere, ts, tt))
    np.testing.assert_array_equal(hit.primitive, np.where(sphere, np.where(np.isfinite(ts), si + geom.n_triangles, -1), it))


@pytest.mark.parametrize("T", [3000, 20000])
def test_occluded_agrees_with_closest_hit(T):
    # Shadow rays end at their first hit; whether there is one must not change.
    v0, v1, v2 = closed_bumpy_box(T // 6, seed=6)
    o, d = bounce_rays(v0, v1, v2, 5000, seed=2)
    rng = np.random.default_rng(4)
    t_max = rng.uniform(0.0, 1.2, len(o)) * np.linalg.norm(d, axis=1)
    t_max[::7] = np.inf
    bvh = BVH(v0, v1, v2, small=0)
    blocked = bvh.occluded(o, d, t_max)
    t, idx = bvh.intersect(o, d, t_max)
    np.testing.assert_array_equal(blocked, idx >= 0)
    assert 0.1 < blocked.mean() < 0.9  # both answers occur
    # Brute force on every 10th ray of the big mesh: its cost is rays x triangles.
    every = 1 if T < 10000 else 10
    np.testing.assert_array_equal(TriangleSet(v0, v1, v2).occluded(o[::every], d[::every], t_max[::every]),
                                  blocked[::every])


def test_scene_geometry_occluded_covers_spheres_and_mesh():
    from photonlab.geometry import SceneGeometry
    from photonlab.scenes import load_scene

    scene = load_scene("fractal_box", resolution=12)
    geom = SceneGeometry(scene)
    rng = np.random.default_rng(8)
    lo, hi = scene.bounds
    n = 5000
    o = lo + (hi - lo) * rng.random((n, 3))
    d = rng.standard_normal((n, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    t_max = rng.uniform(0.0, 0.6, n) * scene.scale
    blocked = geom.occluded(o, d, t_max)
    hit = geom.intersect(o, d, t_max)
    np.testing.assert_array_equal(blocked, hit.hit)
    by_sphere = hit.hit & (hit.primitive >= geom.n_triangles)
    assert by_sphere.any() and (hit.hit & ~by_sphere).any() and (~hit.hit).any()
