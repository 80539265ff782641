"""The caustic pass in a forked process beside the global one (``trace_photons(workers=2)``),
and the forked call under it: the same maps bit for bit, the child's warnings and errors
raised in the parent, a dead child reported."""

import os
import warnings

import numpy as np
import pytest

from photonlab.errors import OptionError, StageError
from photonlab.forked import ForkedCall, can_fork
from photonlab.pipeline import Pipeline
from photonlab.stages.storage import store_photon
from photonlab.tracer import trace_photons

pytestmark = pytest.mark.skipif(not can_fork(), reason="no fork on this platform")

FIELDS = ("position", "direction", "power", "normal", "bounces", "surface")


def _same(a, b):
    assert a.bounces == b.bounces and a.rays == b.rays
    for m, n in ((a.global_map, b.global_map), (a.caustic_map, b.caustic_map)):
        assert m.emitted == n.emitted
        for f in FIELDS:
            assert np.array_equal(getattr(m, f), getattr(n, f)), f
    assert a.paths.keys() == b.paths.keys()
    for k in a.paths:
        for f in a.paths[k]:
            assert np.array_equal(a.paths[k][f], b.paths[k][f])


@pytest.mark.parametrize("scene,n_global,n_caustic,seed", [("box", 20_000, 5_000, 0), ("box", 3_000, 40_000, 7),
                                                           ("box", 1, 1, 3), ("cornell", 5_000, 5_000, 1)])
def test_two_workers_trace_the_same_maps_bit_for_bit(scene, n_global, n_caustic, seed):
    one = trace_photons(scene, n_global, n_caustic, rng=seed, record_paths=20)
    two = trace_photons(scene, n_global, n_caustic, rng=seed, record_paths=20, workers=2)
    _same(one, two)


def test_the_caustic_pass_warns_in_the_parent_as_in_one_process():
    def never_caustic(diffuse, specular_bounces, diffuse_bounces):
        to_global, _ = store_photon(diffuse, specular_bounces, diffuse_bounces)
        return to_global, np.zeros_like(to_global)

    pipeline = Pipeline(storage=never_caustic)
    caught = {}
    for workers in (1, 2):
        with warnings.catch_warnings(record=True) as w:
            warnings.simplefilter("always")
            trace_photons("box", 2_000, 1_000, rng=0, pipeline=pipeline, workers=workers)
        caught[workers] = [(str(x.message), x.category, os.path.basename(x.filename)) for x in w]
    assert caught[1] == caught[2] and any("caustic map is empty" in m for m, _, _ in caught[2])
    # Both point at the caller of trace_photons, this file.
    assert {f for _, _, f in caught[2]} == {"test_forked.py"}


def test_a_stage_failing_in_the_forked_pass_fails_the_trace_by_name():
    parent = os.getpid()

    def fails_in_the_child(diffuse, specular_bounces, diffuse_bounces):
        if os.getpid() != parent:
            raise ValueError("boom in the caustic pass")
        return store_photon(diffuse, specular_bounces, diffuse_bounces)

    with pytest.raises(StageError, match="stage 'storage' raised ValueError: boom in the caustic pass"):
        trace_photons("box", 5_000, 2_000, rng=0, pipeline=Pipeline(storage=fails_in_the_child), workers=2)


def test_a_failing_global_pass_stops_the_forked_one():
    parent = os.getpid()
    children = []

    def fails_in_the_parent(diffuse, specular_bounces, diffuse_bounces):
        if os.getpid() == parent:
            raise ValueError("boom in the global pass")
        return store_photon(diffuse, specular_bounces, diffuse_bounces)

    import multiprocessing

    with pytest.raises(StageError, match="boom in the global pass"):
        trace_photons("box", 5_000, 200_000, rng=0, pipeline=Pipeline(storage=fails_in_the_parent), workers=2)
    children = multiprocessing.active_children()
    assert not children


@pytest.mark.parametrize("workers", [0, -1, 1.5, True, "2", None])
def test_bad_workers_are_refused_by_name(workers):
    with pytest.raises(OptionError, match="workers must be a positive whole number"):
        trace_photons("cornell", 100, 0, rng=0, workers=workers)


def test_forked_call_returns_warns_and_raises():
    assert ForkedCall(lambda: np.arange(5) * 2).result().tolist() == [0, 2, 4, 6, 8]
    big = ForkedCall(lambda: np.ones(4_000_000)).result()  # 32 MB: more than a pipe holds
    assert big.shape == (4_000_000,) and big.sum() == 4_000_000

    def warns():
        warnings.warn("from the child", RuntimeWarning)
        return 1

    with pytest.warns(RuntimeWarning, match="from the child"):
        assert ForkedCall(warns).result() == 1

    def stage_error():
        raise StageError("stage 'brdf' returned NaN")

    with pytest.raises(StageError, match="returned NaN"):
        ForkedCall(stage_error).result()

    def bug():
        return 1 / 0

    with pytest.raises(RuntimeError, match="ZeroDivisionError"):
        ForkedCall(bug).result()
    with pytest.raises(RuntimeError, match="died before it was done"):
        ForkedCall(lambda: os._exit(3)).result()
    with pytest.raises(RuntimeError, match="could not be sent back"):
        ForkedCall(lambda: (lambda: None)).result()
