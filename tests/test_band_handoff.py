"""Bands that take over what earlier bands learned: the irradiance cache's records.

- ``IrradianceCache.inherit`` takes finished records as they are: the neighbour clamp
  shrinks the cache's own records by inherited ones and never the other way, and the
  neighbour lists kept round by round are a fresh query's;
- ``run_tasks`` starts a task once the tasks it comes after are done, hands it their
  handoffs in order, and gives the same results in-process and on forked workers;
- the photon integrator's second-wave bands start from the first wave's records: fewer
  records than bands of their own caches, the same image on one worker and on two.
"""

import numpy as np
import pytest

from photonlab.render.integrators.base import Integrator, Task, TaskResult
from photonlab.render.irradiance_cache import IrradianceCache
from photonlab.render.parallel import run_tasks


def _records(rng, n, centre=0.5, spread=0.3):
    p = centre + spread * rng.normal(size=(n, 3))
    p[:, 2] = 0.0
    cache = IrradianceCache(0.2, 1e-3, 0.5, gradients=True)
    grad = 0.1 * rng.normal(size=(n, 3, 3))
    cache.add(p, np.tile([0.0, 0.0, 1.0], (n, 1)), rng.random((n, 3)) + 0.5, rng.uniform(0.01, 0.5, n),
              rng.integers(0, 2, n), grad, grad)
    return cache


def test_inherited_records_stay_as_they_are_and_clamp_the_new_ones():
    from scipy.spatial import cKDTree

    rng = np.random.default_rng(11)
    first, second = _records(rng, 300), _records(rng, 50, centre=0.2, spread=0.05)
    cache = IrradianceCache(0.2, 1e-3, 0.5, gradients=True)
    cache.inherit(first.records(), None, second.records())
    assert cache.inherited == len(cache) == 350
    inherited = cache.records()
    assert np.array_equal(inherited["radius"], np.concatenate([first.radius, second.radius]))
    own_fresh, by_inherited = np.zeros(0), False
    for size in (3, 40, 1, 200, 17, 500, 64, 2):
        p = rng.random(3) + (0.01 if size > 100 else 0.3) * rng.normal(size=(size, 3))
        p[:, 2] = 0.0
        harmonic = rng.uniform(0.01, 0.5, size)
        cache.add(p, np.tile([0.0, 0.0, 1.0], (size, 1)), rng.random((size, 3)), harmonic)
        # Inherited records never change ...
        assert np.array_equal(cache.radius[:350], inherited["radius"])
        # ... and the own ones are clamped by every record, as a fresh query gives them.
        own_fresh = np.concatenate([own_fresh, np.clip(harmonic, cache.r_min, cache.r_max)])
        d, i = cKDTree(cache.position).query(cache.position[350:], k=16)
        assert np.array_equal(cache._nn_dist, d)
        everyone = np.concatenate([inherited["radius"], own_fresh])
        for _ in range(2):
            everyone[350:] = np.minimum(everyone[350:], (everyone[i] + d).min(axis=1))
        by_inherited |= bool((everyone[350:] < own_fresh).any() and (i[:, 1:] < 350).any())
        own_fresh = everyone[350:]
        assert np.array_equal(cache.radius[350:], own_fresh)
    # Own records had inherited neighbours, and the clamp shrank some: it was exercised.
    assert by_inherited


def test_a_cache_of_inherited_records_interpolates_as_the_one_they_came_from():
    rng = np.random.default_rng(5)
    source = _records(rng, 400)
    cache = IrradianceCache(0.2, 1e-3, 0.5, gradients=True)
    cache.inherit(source.records())
    point = np.column_stack([rng.uniform(-0.2, 1.2, (3000, 2)), np.zeros(3000)])
    normal = np.tile([0.0, 0.0, 1.0], (3000, 1))
    surface = rng.integers(0, 2, 3000)
    e0, c0 = source.interpolate(point, normal, surface=surface)
    e1, c1 = cache.interpolate(point, normal, surface=surface)
    assert c0.any() and not c0.all()
    assert np.array_equal(c0, c1) and np.array_equal(e0, e1)


def test_inherit_refuses_what_it_cannot_take():
    rng = np.random.default_rng(2)
    source = _records(rng, 20)
    cache = IrradianceCache(0.2, 1e-3, 0.5)
    cache.inherit()                       # nothing to take
    cache.inherit(source.records(100))    # no records left from 100 on
    assert len(cache) == 0
    partial = source.records()
    del partial["grad_t"]
    with pytest.raises(ValueError, match="grad_t"):
        cache.inherit(partial)
    cache.add(np.zeros((1, 3)), np.array([[0.0, 0.0, 1.0]]), np.ones((1, 3)), np.array([0.1]))
    with pytest.raises(ValueError, match="before adding"):
        cache.inherit(source.records())


class _Chain(Integrator):
    """A toy integrator: each task hands on its start row and what it inherited."""

    def render_task(self, task):
        result = TaskResult(task.start, task.stop)
        result.handoff = (task.start, tuple(task.inherited))
        return result


def _chain_tasks():
    seeds = np.random.SeedSequence(0).spawn(7)
    after = [(), (0, 2), (), (0, 2, 4), (), (6, 4), ()]
    return [Task(i, i + 1, seeds[i], after=a) for i, a in enumerate(after)]


@pytest.mark.parametrize("workers", [1, 2])
def test_a_task_starts_after_its_tasks_with_their_handoffs_in_order(workers):
    order = []
    results = run_tasks(_Chain(None, None, None), _chain_tasks(), workers, done=lambda r: order.append(r.start))
    by_start = {r.start: r.handoff for r in results}
    assert sorted(by_start) == list(range(7))
    assert by_start[1] == (1, ((0, ()), (2, ())))
    assert by_start[5] == (5, ((6, ()), (4, ())))
    assert by_start[3][1][2] == (4, ())
    for i, task in enumerate(_chain_tasks()):
        assert all(order.index(j) < order.index(i) for j in task.after)


@pytest.mark.parametrize("after, message", [([(1,), (0,)], "circle"), ([(), (5,)], "not other tasks"),
                                            ([(0,), ()], "not other tasks")])
def test_tasks_that_cannot_be_ordered_are_refused(after, message):
    seeds = np.random.SeedSequence(0).spawn(2)
    tasks = [Task(i, i + 1, seeds[i], after=a) for i, a in enumerate(after)]
    for workers in (1, 2):
        with pytest.raises(ValueError, match=message):
            run_tasks(_Chain(None, None, None), tasks, workers)


def _small(**options):
    from photonlab.tracer import trace_photons

    maps = trace_photons("box", 20_000, 4_000, rng=1)
    return dict(width=48, height=48, spp=1, edge_spp=1, gather_rays=32, light_samples=1, seed=2, maps=maps,
                **options)


def test_second_wave_bands_start_from_the_first_waves_records():
    from photonlab.render.integrators.photon import PhotonMapping
    from photonlab.render.renderer import RenderSettings

    settings = RenderSettings(width=48, height=48, bands=8).validated()
    tasks = PhotonMapping.tasks(type("I", (), {"settings": settings, "passes_on": True})(),
                                np.random.SeedSequence(0))
    assert [t.after for t in tasks] == [(), (0, 2), (), (0, 2, 4), (), (0, 2, 4, 6), (), (0, 2, 4, 6)]
    assert not PhotonMapping.passes_on_for(RenderSettings(irradiance_cache=False))
    assert not PhotonMapping.passes_on_for(RenderSettings(terms=("direct", "caustics")))
    assert PhotonMapping.passes_on_for(RenderSettings(terms=("specular",)))


def test_bands_that_take_over_records_make_fewer_and_the_same_image_anywhere(monkeypatch):
    from photonlab.render.integrators.photon import PhotonMapping
    from photonlab.render.renderer import render

    kw = _small(bands=6)
    one = render("box", workers=1, **kw)
    two = render("box", workers=2, **kw)
    assert np.array_equal(one.image, two.image)
    assert np.array_equal(one.cache_points, two.cache_points) or \
        np.array_equal(np.sort(one.cache_points, axis=0), np.sort(two.cache_points, axis=0))
    # Every record is counted once: the inherited ones are not the band's own.
    assert len(np.unique(one.cache_points, axis=0)) == len(one.cache_points)
    monkeypatch.setattr(PhotonMapping, "passes_on_for", classmethod(lambda cls, s: False))
    alone = render("box", workers=1, **kw)
    # 1 246 records against 1 348 here. It was 1 343 against 1 528 before the points seen in
    # mirrors and glass were shared per 2 x 2 pixels, which took away many of the records
    # that bands of their own each made for the room those points show.
    assert len(one.cache_points) < 0.95 * len(alone.cache_points), (len(one.cache_points), len(alone.cache_points))
