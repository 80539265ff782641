"""Tracing, rendering and class grading in seeded tasks, here and on Dask (issue 16).

The split into tasks never depends on the workers, so one worker and two give the same
maps and the same image, bit for bit: every task draws from its own ``SeedSequence``
child, computes with the same NumPy code in whichever process it lands, and the results
are put together in the tasks' order, never in the order they finish.
"""

import csv
import shutil
import sys
from pathlib import Path

import numpy as np
import pytest

from photonlab.cli import main
from photonlab.errors import OptionError
from photonlab.trace_chunks import chunk_targets, merge_chunks, trace_photons_chunked
from photonlab.tracer import StoredPhotons, trace_photons

ROOT = Path(__file__).resolve().parent.parent
distributed = pytest.importorskip("dask.distributed")
# An in-process cluster still opens a worker's web page; another cluster on the machine may
# hold Dask's default port, and Dask then takes another one, with this warning.
pytestmark = pytest.mark.filterwarnings("ignore:Port 8787 is already in use:UserWarning")


@pytest.fixture(scope="module")
def two_workers():
    """A cluster of two worker processes, one thread each (what ``--scheduler local`` starts)."""
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1, dashboard_address=None) \
            as cluster, distributed.Client(cluster) as client:
        yield client


@pytest.fixture(scope="module")
def one_worker():
    """One worker (threads in this process: quick to start, and nothing is pickled)."""
    with distributed.LocalCluster(n_workers=1, processes=False, threads_per_worker=1, dashboard_address=None) \
            as cluster, distributed.Client(cluster) as client:
        yield client


def _same_maps(a, b, keys=("position", "direction", "power", "normal", "bounces", "surface")):
    for name in ("global_map", "caustic_map"):
        x, y = getattr(a, name), getattr(b, name)
        assert x.emitted == y.emitted
        for k in keys:
            assert np.array_equal(getattr(x, k), getattr(y, k)), (name, k)


def test_chunk_targets_split_the_map_exactly():
    assert chunk_targets(10, 4) == [3, 3, 2, 2]
    assert chunk_targets(3, 16) == [1, 1, 1]
    assert chunk_targets(0, 16) == []


def test_merged_power_is_for_the_total_emitted_count():
    one = StoredPhotons(np.zeros((2, 3)), np.ones((2, 3)), np.full((2, 3), 6.0), 10)
    two = StoredPhotons(np.zeros((1, 3)), np.ones((1, 3)), np.full((1, 3), 2.0), 30)
    m = merge_chunks([one, two])
    # Φ/10 and Φ/30 per photon become Φ/40: 6·10/40 and 2·30/40.
    assert m.emitted == 40 and len(m) == 3
    assert np.allclose(m.power[:, 0], [1.5, 1.5, 1.5])


def test_chunked_maps_estimate_what_trace_photons_does():
    a = trace_photons("box", 10_000, 3000, rng=11)
    b = trace_photons_chunked("box", 10_000, 3000, seed=11, chunks=4)
    assert (len(b.global_map), len(b.caustic_map)) == (10_000, 3000)
    for name in ("global_map", "caustic_map"):
        x, y = getattr(a, name), getattr(b, name)
        # About 1 % apart at these sizes (seed 11); 5 % is several standard deviations.
        assert np.allclose(x.power.sum(0), y.power.sum(0), rtol=0.05), name
        assert abs(x.emitted - y.emitted) < 0.05 * x.emitted


@pytest.mark.parametrize("scene, chunks", [("box", 4), ("cornell", 7)])
def test_chunks_trace_no_more_rays_than_one_big_map_does(scene, chunks):
    # A chunk's first batch used to emit its own count of photons; each global photon of
    # the Box is stored 1.67 times, so it traced 40 % more than it kept (+44 % rays in all,
    # +81 % on the Cornell box). Against a 200 000-photon map, whose last batch is its only
    # cut (a few per cent), the chunks' rays per stored photon must stay within 10 %: the
    # ratio's own noise at 40 000 photons is about 0.5 %.
    big = trace_photons(scene, 200_000, 0, rng=1)
    chunked = trace_photons_chunked(scene, 40_000, 0, seed=2, chunks=chunks)
    assert len(chunked.global_map) == 40_000
    assert (chunked.rays / 40_000) / (big.rays / 200_000) < 1.10


def test_same_maps_here_on_one_worker_and_on_two(one_worker, two_workers):
    here = trace_photons_chunked("box", 2000, 300, seed=5, chunks=3)
    assert len(here.caustic_map) == 300
    _same_maps(here, trace_photons_chunked("box", 2000, 300, seed=5, chunks=3, scheduler=one_worker))
    _same_maps(here, trace_photons_chunked("box", 2000, 300, seed=5, chunks=3, scheduler=two_workers))


def _render_kw():
    from photonlab.tracer import trace_photons

    # The maps are traced once (their chunks are tested above): this checks the bands.
    maps = trace_photons("box", 1000, 300, rng=3)
    return dict(width=16, height=12, spp=1, edge_spp=1, gather_rays=8, light_samples=1, seed=3, bands=6, maps=maps)


def test_same_image_here_forked_and_on_a_dask_worker(one_worker):
    from photonlab.render.renderer import render

    kw = _render_kw()
    here = render("box", workers=1, **kw).image
    assert here.any()
    assert np.array_equal(here, render("box", workers=2, **kw).image)
    assert np.array_equal(here, render("box", scheduler=one_worker, **kw).image)


@pytest.mark.slow
def test_same_image_on_one_worker_and_on_two(one_worker, two_workers):
    from photonlab.render.renderer import render

    kw = _render_kw()
    # Slow only because two fresh worker processes import the renderer (about 3 s).
    assert np.array_equal(render("box", scheduler=one_worker, **kw).image,
                          render("box", scheduler=two_workers, **kw).image)


def _pick(shared, key):
    return shared[key]


def test_shared_data_goes_as_one_object_again_and_again(one_worker):
    from photonlab.cluster import map_on_cluster

    for _ in range(2):
        assert map_on_cluster(one_worker, _pick, {"seed": 1, "jobs": 2}, ["jobs", "seed"]) == [2, 1]


def test_trace_cli_on_a_running_scheduler(tmp_path, two_workers, capsys):
    out = tmp_path / "maps.npz"
    address = two_workers.scheduler_info()["address"]
    assert main(["trace", "cornell", "--global", "3000", "--caustic", "0", "--seed", "2", "--chunks", "4",
                 "--scheduler", address, "--out", str(out), "--quiet"]) == 0
    from photonlab.io import load_photon_maps, save_photon_maps

    maps, _ = load_photon_maps(out)
    # The .npz keeps every photon as a 24-byte record: the same records as these maps'.
    here = save_photon_maps(tmp_path / "here.npz", trace_photons_chunked("cornell", 3000, 0, seed=2, chunks=4))
    _same_maps(maps, load_photon_maps(here)[0])


def test_without_dask_the_scheduler_says_how_to_install_it(monkeypatch, tmp_path, capsys):
    from photonlab.cluster import check_scheduler

    monkeypatch.setitem(sys.modules, "dask", None)
    with pytest.raises(OptionError, match=r'pip install "photonlab\[dask\]"'):
        check_scheduler("local")
    assert main(["trace", "cornell", "--scheduler", "local", "--out", str(tmp_path / "m.npz")]) == 2
    assert "photonlab[dask]" in capsys.readouterr().err
    assert not (tmp_path / "m.npz").exists()


def test_a_bad_scheduler_address_is_refused():
    from photonlab.cluster import check_scheduler

    with pytest.raises(OptionError, match="tcp://"):
        check_scheduler("my-laptop")


# ------------------------------------------------------------------ grade-class

def _class(tmp_path):
    """Two students: correct variants (tests/wrong/ok_*) and typical mistakes, lessons 00 and 03."""
    wrong = ROOT / "tests" / "wrong"
    files = {"alice": {"00_setup": wrong / "00_setup" / "ok_uniform.py",
                       "03_roulette": wrong / "03_roulette" / "ok_other_order.py"},
             "bob": {"00_setup": wrong / "00_setup" / "normalize_squared.py",
                     "03_roulette": wrong / "03_roulette" / "not_divided.py"}}
    for student, lessons in files.items():
        for lesson, src in lessons.items():
            folder = tmp_path / "class" / student / lesson
            folder.mkdir(parents=True)
            shutil.copy(src, folder / "exercise.py")
            if (src.parent / "_common.py").exists():
                shutil.copy(src.parent / "_common.py", folder / "_common.py")
    return tmp_path / "class"


def _rows(path):
    with open(path, newline="") as f:
        return {r["student"]: r for r in csv.DictReader(f)}


def test_a_failing_task_costs_only_its_own_cells(tmp_path, monkeypatch):
    from photonlab.grading import runner
    from photonlab.grading.classroom import grade_class, write_gradebook

    root = _class(tmp_path)
    (root / "notes").mkdir()  # a folder with no lesson: a row that says so

    def fake_run_lesson(lesson, path, **kw):
        if "bob" in str(path):
            raise RuntimeError("the sandbox broke")
        o = runner.Outcome(lesson.folder, "t", "t", 2.0, 2.0, True, "ok", "visible")
        return runner.LessonResult(lesson.folder, str(path), [o])

    monkeypatch.setattr(runner, "run_lesson", fake_run_lesson)
    grades = grade_class(root, None, seed=1)
    book = tmp_path / "grades.csv"
    write_gradebook(book, grades, ["00_setup", "03_roulette"])
    rows = _rows(book)
    assert list(rows) == ["alice", "bob", "notes"]
    assert (rows["alice"]["total"], rows["alice"]["max"], rows["alice"]["03_roulette"]) == ("4", "4", "2")
    assert rows["bob"]["total"] == "0" and "the grader failed (RuntimeError: the sandbox broke)" in rows["bob"]["note"]
    assert float(rows["bob"]["max"]) > 0
    assert "no lesson found" in rows["notes"]["note"]


def test_a_task_carries_its_students_files_as_the_jail_gets_them(tmp_path):
    from photonlab.grading.classroom import pack_submission, unpacked

    root = _class(tmp_path)
    bob = root / "bob"
    (bob / "03_roulette" / "secret").symlink_to("/etc/hostname")
    packed = pack_submission(bob / "03_roulette" / "exercise.py")
    assert packed[0] == "03_roulette/exercise.py"
    assert sorted(packed[1]) == ["00_setup/exercise.py", "03_roulette/_common.py", "03_roulette/exercise.py"]
    with unpacked(packed) as path:
        assert path.read_bytes() == (bob / "03_roulette" / "exercise.py").read_bytes()
        assert (path.parent / "_common.py").is_file()
    assert not path.exists()


def test_grade_class_refuses_outputs_it_was_not_given(tmp_path, capsys):
    root = _class(tmp_path)
    (tmp_path / "res").mkdir()
    (tmp_path / "res" / "keep.txt").write_text("mine")
    assert main(["grade-class", str(root), "--gradebook", str(tmp_path / "g.txt")]) == 2
    assert main(["grade-class", str(root), "--gradebook", str(tmp_path / "g.csv"),
                 "--results-dir", str(tmp_path / "res")]) == 2
    assert "not an empty folder" in capsys.readouterr().err
    assert not (tmp_path / "g.csv").exists()


@pytest.mark.slow
@pytest.mark.parametrize("scheduler", [None, "cluster"])
def test_grade_class_totals_equal_grade_alone(tmp_path, scheduler, request):
    import json

    root = _class(tmp_path)
    args = ["grade-class", str(root), "--lessons", "00,03", "--seed", "7", "--gradebook", str(tmp_path / "g.csv"),
            "--results-dir", str(tmp_path / "res")]
    if scheduler:
        args += ["--scheduler", request.getfixturevalue("two_workers").scheduler_info()["address"]]
    assert main(args) == 0
    rows = _rows(tmp_path / "g.csv")
    for student in ("alice", "bob"):
        out = tmp_path / f"{student}.json"
        main(["grade", str(root / student), "--lessons", "00,03", "--seed", "7", "--results", str(out)])
        alone = json.loads(out.read_text())
        kept = json.loads((tmp_path / "res" / student / "results.json").read_text())
        assert float(rows[student]["total"]) == pytest.approx(alone["score"])
        assert [t["score"] for t in kept["tests"]] == [t["score"] for t in alone["tests"]]
    assert float(rows["alice"]["total"]) == float(rows["alice"]["max"])
    assert float(rows["bob"]["total"]) < float(rows["bob"]["max"])
