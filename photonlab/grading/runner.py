"""Running a lesson's graded tests on a student's file.

Each test's ``collect`` step runs in its own child process (:mod:`.worker`), started fresh
with the student's file imported anew, under a time limit (the test's ``timeout``) and a
memory limit; up to ``jobs`` children run at once. The ``judge`` step runs here, on the
arrays the child wrote. Whatever goes wrong in a child -- an exception, NaN, a wrong shape
or dtype, an infinite loop, a crash -- scores zero for that test alone, with a message.

``sandbox=False`` runs ``collect`` in this process instead: no isolation and no time
limit, for the reference implementation and the project's own tests (fast, and used to
measure the false-failure rate).
"""

from __future__ import annotations

import importlib
import importlib.util
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
import zlib
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .framework import Context, Fail

#: Memory limit of a child, in MB (address space).
MEMORY_MB = 4096
#: Seconds a child may take to import the student's file (the probe).
IMPORT_TIMEOUT = 15.0


@dataclass
class Outcome:
    """The result of one graded test.

    Attributes
    ----------
    lesson, name, title, visibility : str
    points, score : float
    passed : bool
    feedback : str
        What the student reads: why it failed, or a short confirmation.
    elapsed : float
        Seconds, collect and judge together.
    pvalues : list of (str, float)
    printed : str
        The tail of what the student's code printed, if anything.
    """

    lesson: str
    name: str
    title: str
    points: float
    score: float
    passed: bool
    feedback: str
    visibility: str
    elapsed: float = 0.0
    pvalues: list = field(default_factory=list)
    printed: str = ""


_loaded_suites = {}


def load_suite(source):
    """The ``SUITE`` of a module name or a ``.py`` path (an instructor's hidden tests)."""
    if source in _loaded_suites:
        return _loaded_suites[source]
    if str(source).endswith(".py"):
        path = Path(source)
        name = f"photonlab_hidden_{path.stem}_{zlib.crc32(str(path).encode())}"
        spec = importlib.util.spec_from_file_location(name, path)
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module
        spec.loader.exec_module(module)
    else:
        module = importlib.import_module(source)
    suite = module.SUITE
    suite.source = str(source)
    _loaded_suites[source] = suite
    return suite


def test_seed(test, base=0):
    """The seed of a test's run: fixed per test and base seed, so runs are repeatable."""
    return (zlib.crc32(f"{test.lesson}/{test.name}".encode()) + 1_000_003 * int(base)) % (2**63)


def _child_env():
    env = dict(os.environ)
    # Several children run at once; each must stay on one core.
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        env[var] = "1"
    root = str(Path(__file__).resolve().parents[2])
    env["PYTHONPATH"] = root + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    env["MPLBACKEND"] = "Agg"
    env.pop("PYTHONSTARTUP", None)
    return env


def _tail(path, limit=1500):
    try:
        with open(path, "rb") as f:
            f.seek(0, os.SEEK_END)
            size = f.tell()
            f.seek(max(0, size - limit))
            text = f.read().decode("utf-8", "replace")
    except OSError:
        return ""
    return ("..." if size > limit else "") + text.strip()


def _run_child(request, timeout):
    """Run the worker on ``request``; return (status dict, printed text, elapsed)."""
    with tempfile.TemporaryDirectory(prefix="photonlab_grade_") as tmp:
        tmp = Path(tmp)
        request = dict(request, outputs=str(tmp / "outputs.npz"), status=str(tmp / "status.json"),
                       memory_mb=MEMORY_MB)
        (tmp / "request.json").write_text(json.dumps(request))
        t0 = time.perf_counter()
        with open(tmp / "stdout.txt", "wb") as out:
            # A session of its own: on a timeout the whole group (and anything the student's
            # code started) is killed by the group's id.
            proc = subprocess.Popen([sys.executable, "-m", "photonlab.grading.worker", str(tmp / "request.json")],
                                    cwd=tmp, env=_child_env(), stdin=subprocess.DEVNULL, stdout=out,
                                    stderr=subprocess.STDOUT, start_new_session=True)
            try:
                proc.wait(timeout=timeout)
                timed_out = False
            except subprocess.TimeoutExpired:
                timed_out = True
            finally:
                try:
                    os.killpg(proc.pid, signal.SIGKILL)
                except (ProcessLookupError, PermissionError):
                    pass
                proc.wait()
        elapsed = time.perf_counter() - t0
        printed = _tail(tmp / "stdout.txt")
        if timed_out:
            return {"ok": False, "timeout": True}, printed, elapsed
        try:
            status = json.loads((tmp / "status.json").read_text())
        except (OSError, ValueError):
            code = proc.returncode
            how = f"was killed by signal {-code}" if code and code < 0 else f"exited with status {code}"
            return ({"ok": False, "message": f"the grading process {how} before your code returned "
                                             "(did it call sys.exit or os._exit, or crash the interpreter?)"},
                    printed, elapsed)
        if status.get("ok") and request["mode"] == "collect":
            try:
                with np.load(request["outputs"], allow_pickle=False) as data:
                    status["outputs"] = {k: data[k] for k in data.files}
            except (OSError, ValueError) as exc:
                status = {"ok": False, "message": f"the grader could not read the outputs back ({exc})"}
        return status, printed, elapsed


def probe(path, names):
    """Import the file in a child; return (problem message or None, defined function names)."""
    status, printed, _ = _run_child({"mode": "probe", "file": str(path)}, IMPORT_TIMEOUT)
    if status.get("timeout"):
        return (f"importing {Path(path).name} did not finish within {IMPORT_TIMEOUT:.0f} s "
                "(is there an infinite loop or a long computation at module level?)"), []
    if not status.get("ok"):
        return status.get("message", "import failed"), []
    return None, status.get("defined", [])


def judge(test, outputs, seed, level):
    """Run a test's judge; return (passed, feedback, pvalues)."""
    ctx = Context(level)
    try:
        with np.errstate(all="ignore"):
            message = test.judge_fn(outputs, seed, ctx)
        return True, message or "passed", ctx.pvalues
    except Fail as exc:
        return False, str(exc), ctx.pvalues
    except KeyError as exc:
        return False, f"your code's results were incomplete (missing {exc}); was the output tampered with?", ctx.pvalues
    except Exception as exc:  # noqa: BLE001 - the outputs may be anything; never crash the grader
        return False, (f"the grader could not evaluate your results ({type(exc).__name__}: {exc}); "
                       "if your code looks right, tell your instructor"), ctx.pvalues


def _outcome(test, passed, feedback, elapsed, pvalues=(), printed=""):
    return Outcome(test.lesson, test.name, test.title, test.points, test.points if passed else 0.0, passed,
                   feedback, test.visibility, elapsed, list(pvalues), printed)


def _timeout_message(test, limit):
    fns = ", ".join(test.uses)
    return (f"stopped after {limit:.0f} s: {fns} did not finish (an infinite loop, or far too slow -- "
            "the reference takes about a second)")


def run_one(test, path, seed, *, sandbox=True, student=None, time_scale=1.0):
    """Run one graded test; return its :class:`Outcome`.

    Parameters
    ----------
    test : GradedTest
    path : str or Path
        The student's file.
    seed : int
    sandbox : bool
        Collect in a child process (isolated, time-limited) or in this one.
    student : Student, optional
        For ``sandbox=False``: the already-loaded student.
    time_scale : float
        Multiplies the test's time limit.
    """
    t0 = time.perf_counter()
    level = test.suite.level
    printed = ""
    if sandbox:
        limit = test.timeout * time_scale
        status, printed, _ = _run_child({"mode": "collect", "suite": test.suite.source, "test": test.name,
                                         "file": str(path), "seed": int(seed)}, limit)
        if status.get("timeout"):
            return _outcome(test, False, _timeout_message(test, limit), time.perf_counter() - t0, printed=printed)
        if not status["ok"]:
            return _outcome(test, False, status["message"], time.perf_counter() - t0, printed=printed)
        outputs = status["outputs"]
    else:
        from ..errors import StageError
        from .student import Student, StudentError
        from .worker import _plain

        try:
            import warnings

            student = student or Student(path, test.uses)
            with warnings.catch_warnings(), np.errstate(all="ignore"):
                warnings.simplefilter("ignore")
                outputs = _plain(test.collect(student, int(seed)))
        except (StageError, StudentError) as exc:
            return _outcome(test, False, str(exc), time.perf_counter() - t0)
    passed, feedback, pvalues = judge(test, outputs, seed, level)
    return _outcome(test, passed, feedback, time.perf_counter() - t0, pvalues, printed)


def run_tests(tests, path, *, seed=0, jobs=None, sandbox=True, time_scale=1.0):
    """Run graded tests on one student file; return their outcomes in the tests' order.

    A file that does not import, or lacks a function, fails the tests concerned at once
    with that message (found by one probe instead of once per test).

    Parameters
    ----------
    tests : list of GradedTest
    path : str or Path
    seed : int
        Base seed (each test derives its own, :func:`test_seed`).
    jobs : int, optional
        Children at once; the number of CPUs by default.
    sandbox : bool
    time_scale : float
    """
    path = Path(path).resolve()
    if not tests:
        return []
    needed = sorted({name for t in tests for name in t.uses})
    if sandbox:
        problem, defined = probe(path, needed)
    else:
        from .student import StudentError, load_module

        try:
            module = load_module(path)
            problem, defined = None, [k for k, v in vars(module).items() if callable(v)]
        except StudentError as exc:
            problem, defined, module = str(exc), [], None
    if problem:
        return [_outcome(t, False, problem, 0.0) for t in tests]
    missing = [n for n in needed if n not in defined]
    results = {}
    runnable = []
    for t in tests:
        lacking = [n for n in t.uses if n in missing]
        if lacking:
            results[t.name] = _outcome(t, False, f"{path.name} has no function {lacking[0]!r}; keep the "
                                                 "exercise's function names", 0.0)
        else:
            runnable.append(t)
    if sandbox:
        jobs = jobs or os.cpu_count() or 1
        # Longest tests first, so the pool finishes together.
        order = sorted(runnable, key=lambda t: -t.timeout)
        with ThreadPoolExecutor(max_workers=jobs) as pool:
            futures = {t.name: pool.submit(run_one, t, path, test_seed(t, seed), time_scale=time_scale)
                       for t in order}
            for name, fut in futures.items():
                results[name] = fut.result()
    else:
        from .student import Student

        for t in runnable:
            student = Student(path, t.uses, module=module)
            results[t.name] = run_one(t, path, test_seed(t, seed), sandbox=False, student=student)
    return [results[t.name] for t in tests]


@dataclass
class LessonResult:
    """A lesson's outcomes, with the file that was graded."""

    lesson: str
    path: str
    outcomes: list
    elapsed: float = 0.0
    skipped_hidden: int = 0
    note: str = ""

    @property
    def score(self):
        return sum(o.score for o in self.outcomes)

    @property
    def max_score(self):
        return sum(o.points for o in self.outcomes)

    @property
    def passed(self):
        return all(o.passed for o in self.outcomes)


def run_lesson(lesson, path, *, hidden=False, extra_suites=(), seed=0, jobs=None, sandbox=True, time_scale=1.0):
    """Run a lesson's tests on ``path``.

    Parameters
    ----------
    lesson : photonlab.grading.catalog.Lesson
    path : str or Path
    hidden : bool
        Run the hidden tests too (``grade``); ``check`` runs the visible ones only.
    extra_suites : list of Suite
        An instructor's extra tests for this lesson (``grade --hidden-tests``).
    seed, jobs, sandbox, time_scale
        As for :func:`run_tests`.

    Returns
    -------
    LessonResult
    """
    t0 = time.perf_counter()
    suite = lesson.suite()
    tests = [t for t in suite.tests if hidden or not t.hidden]
    skipped = len(suite.tests) - len(tests)
    for extra in extra_suites:
        tests += list(extra.tests)
    outcomes = run_tests(tests, path, seed=seed, jobs=jobs, sandbox=sandbox, time_scale=time_scale)
    return LessonResult(lesson.folder, str(path), outcomes, time.perf_counter() - t0, skipped)
