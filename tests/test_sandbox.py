"""The sandbox's parts on their own: the result channel, the staging of a submission, the
static guard, Ctrl-C, slow imports and callable objects (fast, in-process API)."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from photonlab.grading import channel, guard, sandbox
from photonlab.grading.catalog import find_lesson
from photonlab.grading.runner import run_lesson, stage_submission

ROOT = Path(__file__).resolve().parents[1]
SETUP = find_lesson("setup")
needs_jail = pytest.mark.skipif(sandbox.mode() == "basic", reason="no namespaces on this machine")

GOOD = """
import numpy as np

def normalize(v):
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v, axis=1, keepdims=True)

def cube_points(n, rng):
    return rng.uniform(-1.0, 1.0, size=(n, 3))
"""


# ------------------------------------------------------------------------------ the channel

def test_results_round_trip_through_the_channel():
    arrays = {"a": np.arange(12.0).reshape(3, 4), "b": np.array(True), "c": np.zeros((0, 3), np.int32),
              "d": np.arange(6, dtype=">i4")[::2]}
    payload = channel.encode_result(True, "fine", arrays, echo={"nonce": "x"})
    (kind, got), = channel.split_frames(channel.frame(b"RSLT", payload))
    status, back = channel.decode_result(got)
    assert kind == b"RSLT" and status == {"ok": True, "message": "fine", "echo": {"nonce": "x"}}
    for k, v in arrays.items():
        assert back[k].shape == v.shape and np.array_equal(back[k], v)


def test_any_bytes_give_a_channel_error_or_a_result_never_a_crash():
    # Random bytes, random mutations of a valid result, truncations: only ChannelError.
    rng = np.random.default_rng(5)
    valid = channel.frame(b"RSLT", channel.encode_result(True, "", {"p": rng.random((50, 3))}))
    cases = [bytes(rng.integers(0, 256, size=int(n), dtype=np.uint8)) for n in rng.integers(0, 400, 300)]
    for _ in range(500):
        b = bytearray(valid)
        for i in rng.integers(0, len(b), size=int(rng.integers(1, 6))):
            b[i] = int(rng.integers(0, 256))
        cases.append(bytes(b[: int(rng.integers(0, len(b) + 1))]))
    for data in cases:
        try:
            for kind, payload in channel.split_frames(data):
                if kind == b"RSLT":
                    channel.decode_result(payload)
        except channel.ChannelError:
            pass


@pytest.mark.parametrize("header", [
    b'{"ok": true, "message": "", "echo": {}, "arrays": [{"name": "p", "dtype": "float64", "shape": [100000, 100000]}]}',
    b'{"ok": true, "message": "", "echo": {}, "arrays": [{"name": "p", "dtype": "object", "shape": [1]}]}',
    b'{"ok": true, "message": "", "echo": {}, "arrays": [{"name": "p", "dtype": "float64", "shape": [-1]}]}',
    b'{"ok": true, "message": "", "echo": {}, "arrays": [{"name": "p", "dtype": "float64", "shape": [1.5]}]}',
    b'{"ok": "yes", "message": "", "echo": {}, "arrays": []}',
    b'[1, 2]', b'{"ok": true', b"\xff\xfe",
])
def test_forged_headers_are_refused_before_anything_is_allocated(header):
    with pytest.raises(channel.ChannelError):
        channel.decode_result(header + b"\n")


# ---------------------------------------------------------------------------------- staging

def test_staging_copies_regular_files_only(tmp_path):
    sub = tmp_path / "sub" / "00_setup"
    sub.mkdir(parents=True)
    (sub / "exercise.py").write_text(GOOD)
    (sub / "helper.py").write_text("X = 1\n")
    (sub / "shadow.py").symlink_to("/etc/shadow")
    (sub / "big.npy").write_bytes(b"\0" * (9 << 20))
    (sub / "notes.exe").write_bytes(b"MZ")
    os.mkfifo(sub / "pipe.txt")
    staged = stage_submission(sub / "exercise.py", tmp_path / "staged")
    names = sorted(p.name for p in Path(staged.folder).rglob("*") if p.is_file())
    assert names == ["exercise.py", "helper.py"]
    assert staged.jail_file == "/submission/00_setup/exercise.py"


# ---------------------------------------------------------------------------- static guard

@pytest.mark.parametrize("source, flagged", [
    ("from photonlab.stages.emission import point_emission", {"point_emission", "square_emission"}),
    ("import photonlab", {"point_emission", "square_emission"}),
    ("import importlib\nm = importlib.import_module('photonlab.stages.emission')", {"point_emission", "square_emission"}),
    ("from photonlab.stages.sampling import to_world", set()),
    ("import numpy as np\n'''photonlab check emission, as the lesson says'''", set()),
    ("x = __import__('photonlab.grading.solutions')", {"point_emission", "square_emission"}),
])
def test_static_guard_names_imports_of_the_reference(tmp_path, source, flagged):
    f = tmp_path / "exercise.py"
    f.write_text(source + "\n")
    names = ("point_emission", "square_emission")
    refs = guard.references(set(names))
    found = guard.static_findings([f], names, {n: guard.reference_module(o) for n, o in refs.items()})
    assert set(found) == flagged
    assert all("graded code must be your own" in m for m in found.values())


def test_only_the_files_the_graded_file_imports_are_held_against_it(tmp_path):
    (tmp_path / "exercise.py").write_text("import helper\nfrom pkg import tools\n")
    (tmp_path / "helper.py").write_text("import deeper\n")
    (tmp_path / "deeper.py").write_text("from photonlab.stages.emission import point_emission\n")
    (tmp_path / "pkg").mkdir()
    (tmp_path / "pkg" / "__init__.py").write_text("")
    (tmp_path / "pkg" / "tools.py").write_text("X = 1\n")
    (tmp_path / "unrelated.py").write_text("import photonlab.stages.emission\n")
    own = guard.local_imports(tmp_path / "exercise.py", roots=[tmp_path])
    assert sorted(p.name for p in own) == ["__init__.py", "deeper.py", "exercise.py", "helper.py", "tools.py"]
    refs = guard.references({"point_emission"})
    found = guard.static_findings(own, ["point_emission"], {"point_emission": guard.reference_module(refs["point_emission"])})
    assert "deeper.py imports photonlab.stages.emission" in found["point_emission"]


# --------------------------------------------------------------------------- the live sandbox

@needs_jail
def test_an_import_slower_than_a_test_limit_is_not_punished(tmp_path):
    # The import (2 s) takes longer than each test may (10 s x 0.15): measured apart, it passes.
    f = tmp_path / "exercise.py"
    f.write_text("import time\ntime.sleep(2)\n" + GOOD)
    result = run_lesson(SETUP, f, time_scale=0.15)
    assert result.passed, [(o.name, o.feedback) for o in result.outcomes]


@needs_jail
def test_callable_objects_and_partials_are_functions_too(tmp_path):
    f = tmp_path / "exercise.py"
    f.write_text(GOOD.replace("def cube_points(n, rng):", "def _cube(n, rng, s=1.0):")
                 .replace("size=(n, 3))", "size=(n, 3)) * s")
                 + "\nimport functools\ncube_points = functools.partial(_cube, s=1.0)\n"
                 + "class _N:\n    def __call__(self, v):\n        return _n(v)\n"
                 + "_n = normalize\nnormalize = _N()\n")
    result = run_lesson(SETUP, f)
    assert result.passed, [(o.name, o.feedback) for o in result.outcomes]


@needs_jail
def test_a_child_started_while_stop_all_ran_is_stopped_at_once(tmp_path, monkeypatch):
    # The race behind Ctrl-C: a worker thread is still starting its child when stop_all looks
    # for children to stop, so stop_all cannot see it. Here stop_all runs just after each
    # start and before the child is registered; the sleeping test must still end at once,
    # not after its time limit (it sleeps 100 s; its limit is 10 s).
    from photonlab.grading import runner

    f = tmp_path / "exercise.py"
    f.write_text("import time\n" + GOOD.replace("def normalize(v):", "def normalize(v):\n    time.sleep(100)"))
    start = runner.jail.start

    def start_then_interrupt(*args, **kwargs):
        proc = start(*args, **kwargs)
        runner.stop_all()
        return proc

    monkeypatch.setattr(runner.jail, "start", start_then_interrupt)
    t0 = time.monotonic()
    try:
        result = run_lesson(SETUP, f, jobs=1)
    finally:
        runner._stopping.clear()
    assert time.monotonic() - t0 < 6.0
    assert result.outcomes and not any(o.passed for o in result.outcomes)
    assert all("interrupted" in o.feedback for o in result.outcomes if o.name.startswith("normalize")), \
        [(o.name, o.feedback) for o in result.outcomes]
    # SIGKILL is asynchronous: the killed processes may take a moment to disappear.
    deadline = time.monotonic() + 3.0
    while [p for uid in range(62500, 62564) for p in sandbox.processes_of(uid)] and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not [p for uid in range(62500, 62564) for p in sandbox.processes_of(uid)]


def test_an_interrupted_pool_waits_for_no_judge_and_starts_no_test():
    # Ctrl-C while a worker thread judges a result (here a 30 s judge): the interrupt must
    # come through at once, and no test still queued may start afterwards. The kernel may
    # hand a process's Ctrl-C to any of its threads: here once to the main thread, and once
    # to the judging worker itself, where Python only flags it for the main thread.
    import threading

    from photonlab.grading import runner

    class T:
        def __init__(self, name):
            self.name = name

    for to_worker in (False, True):
        started, judging, worker = [], threading.Event(), []

        def run(test):
            started.append(test.name)
            if test.name == "slow":
                worker.append(threading.get_ident())
                judging.set()
                time.sleep(30)
            return test.name

        main = threading.get_ident()
        old = signal.signal(signal.SIGINT, signal.default_int_handler)
        try:
            threading.Thread(target=lambda: judging.wait(10) and signal.pthread_kill(
                worker[0] if to_worker else main, signal.SIGINT), daemon=True).start()
            t0 = time.monotonic()
            with pytest.raises(KeyboardInterrupt):
                runner._run_pool([T("slow")] + [T(f"t{i}") for i in range(50)], 1, run)
            assert time.monotonic() - t0 < 3.0, f"signal to the {'worker' if to_worker else 'main'} thread"
            time.sleep(0.2)
            assert started == ["slow"]
        finally:
            signal.signal(signal.SIGINT, old)
            runner._stopping.clear()


def test_the_pool_returns_every_outcome_and_raises_a_workers_error():
    from photonlab.grading import runner

    class T:
        def __init__(self, name):
            self.name = name

    tests = [T(f"t{i}") for i in range(40)]
    for jobs in (1, 2, 7, 100):
        assert runner._run_pool(tests, jobs, lambda t: t.name.upper()) == {t.name: t.name.upper() for t in tests}

    def broken(test):
        if test.name == "t3":
            raise ValueError("a bug in the grader")
        return 1

    with pytest.raises(ValueError, match="a bug in the grader"):
        runner._run_pool(tests, 2, broken)


@needs_jail
def test_ctrl_c_stops_grading_at_once_and_leaves_nothing(tmp_path):
    sub = tmp_path / "sub" / "00_setup"
    sub.mkdir(parents=True)
    (sub / "exercise.py").write_text("import os, time\n" + GOOD.replace(
        "def normalize(v):", "def normalize(v):\n    os.fork() or time.sleep(100)\n    time.sleep(100)"))
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    env = dict(os.environ, TMPDIR=str(tmp), PHOTONLAB_SANDBOX_UID="62500", PYTHONPATH=str(ROOT))
    proc = subprocess.Popen([sys.executable, "-m", "photonlab", "grade", str(sub.parent), "--jobs", "2"],
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    # Interrupt once the normalize test and its forked child are sleeping in the sandbox: on a
    # loaded machine a fixed wait could land in the grader's start-up instead.
    deadline = time.monotonic() + 60
    if os.geteuid() == 0:
        while (len([p for uid in range(62500, 62564) for p in sandbox.processes_of(uid)]) < 2
               and time.monotonic() < deadline):
            time.sleep(0.2)
        time.sleep(1.0)
    else:
        time.sleep(4)
    t0 = time.monotonic()
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=10)
    # The tests would sleep 100 s and their limit is 10 s; a grader that waited for either, or
    # for judging the results that came back before the interrupt, takes seconds more.
    assert time.monotonic() - t0 < 3.0
    assert proc.returncode == 130 and b"interrupted" in err and b"Traceback" not in err
    if os.geteuid() == 0:
        assert not [p for uid in range(62500, 62564) for p in sandbox.processes_of(uid)]
    assert not list(tmp.iterdir())


@needs_jail
def test_warnings_of_the_students_code_come_in_a_section_of_their_own(tmp_path):
    f = tmp_path / "exercise.py"
    f.write_text(GOOD.replace("return v / np.linalg.norm(v, axis=1, keepdims=True)",
                              "print('debug: normalising')\n    return v / (0 * v)"))
    from photonlab.grading.report import format_check, gradescope

    result = run_lesson(SETUP, f)
    o = {x.name: x for x in result.outcomes}["normalize_rows"]
    assert not o.passed and "NaN" in o.feedback and "Warning" not in o.feedback
    assert any(w.startswith("RuntimeWarning: invalid value encountered in divide (exercise.py, line") for w in o.warnings)
    assert "RuntimeWarning" not in o.printed and "debug: normalising" in o.printed
    text = format_check(result)
    assert "warnings from your code: RuntimeWarning" in text and "your code printed: debug" in text
    (test,) = [t for t in gradescope([result])["tests"] if t["name"].endswith(o.title)]
    assert "\n\nWarnings from your code:\nRuntimeWarning" in test["output"]
