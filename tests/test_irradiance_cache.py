"""The irradiance cache's bookkeeping changes its cost, never its result.

- a point is interpolated again only when one of its candidate records changed: after the
  fill, every point holds what interpolating it afresh with the final records gives;
- the reference stage is handed only the candidates within reach (``|x − x_i| < a R_i``),
  a replaced stage all of them: both give the same irradiance and coverage.

The scene is the grading suite's: a floor under a point light, records' R about the
light's height, with gradients.
"""

import numpy as np

from photonlab.render.irradiance_cache import IrradianceCache, cached_irradiance
from photonlab.stages.irradiance_cache import interpolate_irradiance

H = 0.5


def field(point):
    """Irradiance (m, 3) of a point light at height H over the z = 0 floor, and its gradient."""
    d = point[:, :2] - 1.0
    r2 = (d**2).sum(axis=1)
    e = H / (H**2 + r2) ** 1.5
    grad = np.zeros((len(point), 3, 3))
    grad[:, :2, :] = (-3 * H * d / (H**2 + r2)[:, None] ** 2.5)[:, :, None] * np.array([1.0, 0.5, 0.25])
    return np.column_stack([e, 0.5 * e, 0.25 * e]), grad


def filled(m=2000, seed=1):
    rng = np.random.default_rng(seed)
    point = np.column_stack([rng.uniform(0, 2, (m, 2)), np.zeros(m)])
    normal = np.tile([0.0, 0.0, 1.0], (m, 1))
    surface = rng.integers(0, 2, m)  # two objects: records serve only their own

    def gather(p, n):
        e, grad_t = field(p)
        return e, rng.uniform(0.3, 1.5, len(p)), np.zeros_like(grad_t), grad_t

    cache = IrradianceCache(0.2, 0.05, 1.0, gradients=True)
    e = cached_irradiance(cache, point, normal, gather, rng, min_round=16, surface=surface)
    return cache, point, normal, surface, e


def test_every_point_holds_its_interpolation_with_the_final_records():
    cache, point, normal, surface, e = filled()
    fresh, covered = cache.interpolate(point, normal, surface=surface)
    assert covered.all()
    assert np.allclose(e, fresh, rtol=1e-12, atol=0)
    # ... and the cache did some work: records were clamped and points interpolated again.
    assert cache.version > 3 and len(cache) > 100


def test_a_replaced_stage_sees_every_candidate_and_agrees():
    cache, point, normal, surface, _ = filled()
    widths = []

    def replaced(p, n, x_i, n_i, e_i, r_i, a):
        widths.append(x_i.shape[1])
        return interpolate_irradiance(p, n, x_i, n_i, e_i, r_i, a)

    e_ref, c_ref = cache.interpolate(point, normal, surface=surface)
    e_rep, c_rep = cache.interpolate(point, normal, surface=surface, interpolate_irradiance=replaced)
    assert set(widths) == {24}
    assert np.array_equal(c_ref, c_rep)
    assert np.allclose(e_ref, e_rep, rtol=1e-12, atol=0)


def test_coverage_only_rounds_make_the_records_and_irradiance_of_full_interpolation():
    """With the reference stage the rounds ask only which points are covered, and the
    irradiance is interpolated once from the final records; a replaced stage (here the
    reference behind a wrapper) is asked for both every time. Both must make the same
    records, in the same rounds, and the same irradiance."""
    calls = []

    def replaced(*args):
        calls.append(len(args[0]))
        return interpolate_irradiance(*args)

    for m, seed in ((2000, 1), (500, 7), (64, 3)):
        fast, point, normal, surface, e_fast = filled(m, seed)
        rng = np.random.default_rng(seed)
        slow = IrradianceCache(0.2, 0.05, 1.0, gradients=True)

        def gather(p, n):
            e, grad_t = field(p)
            return e, rng.uniform(0.3, 1.5, len(p)), np.zeros_like(grad_t), grad_t

        rng.uniform(0, 2, (m, 2)), rng.integers(0, 2, m)  # the draws filled() made first
        e_slow = cached_irradiance(slow, point, normal, gather, rng, min_round=16, surface=surface,
                                   interpolate_irradiance=replaced)
        assert calls, "the replaced stage was not called"
        assert slow.version == fast.version and np.array_equal(slow.position, fast.position)
        assert np.array_equal(slow.radius, fast.radius)
        assert np.allclose(e_fast, e_slow, rtol=1e-12, atol=0)
        assert (e_fast > 0).all()


def test_neighbour_lists_kept_as_records_arrive_are_a_fresh_querys():
    """The clamp's neighbour lists, merged round by round, against a fresh k-d tree query
    after every round: the same distances, and the same radii as clamping with them, for
    batches of every size, spread out and crowded, on a plane and in space."""
    from scipy.spatial import cKDTree

    rng = np.random.default_rng(4)
    for flat in (True, False):
        cache = IrradianceCache(0.2, 1e-3, 0.5)
        radius_fresh = np.zeros(0)
        for size in (3, 40, 1, 200, 17, 500, 64, 2):
            centre = rng.random(3)
            p = centre + (0.01 if size > 100 else 0.3) * rng.normal(size=(size, 3))
            if flat:
                p[:, 2] = 0.0
            harmonic = rng.uniform(0.01, 0.5, size)
            cache.add(p, np.tile([0.0, 0.0, 1.0], (size, 1)), rng.random((size, 3)), harmonic)
            # The same clamp with a fresh query of every record's neighbours.
            radius_fresh = np.concatenate([radius_fresh, np.clip(harmonic, cache.r_min, cache.r_max)])
            k = min(16, len(cache))
            d, i = cKDTree(cache.position).query(cache.position, k=k)
            assert np.array_equal(cache._nn_dist, d)
            if k >= 2:
                for _ in range(2):
                    radius_fresh = np.minimum(radius_fresh, (radius_fresh[i] + d).min(axis=1))
            assert np.array_equal(cache.radius, radius_fresh)
