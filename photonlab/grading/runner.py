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

import contextlib
import importlib
import importlib.util
import json
import os
import re
import secrets
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
import zlib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import channel, guard, structure
from . import sandbox as jail
from .framework import Context, Fail

#: Memory limit of a child, in MB (address space).
MEMORY_MB = 4096
#: Largest result the grader reads from one child, in bytes.
MAX_RESULT_BYTES = 256 << 20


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
    warnings : list of str
        The distinct warnings the student's code raised (NumPy's divide by zero, say).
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
    warnings: list = field(default_factory=list)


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


#: Seconds the student's file may take to import (measured once, apart from the tests).
IMPORT_TIMEOUT = 30.0
#: Hard limits of every child (see :mod:`.sandbox`).
LIMITS = {"file_mb": 64, "tmp_mb": 128, "processes": 32, "open_files": 128}
#: What a submission may bring into the jail: file kinds, sizes, counts.
STAGE_SUFFIXES = (".py", ".npy", ".npz", ".json", ".txt", ".csv")
STAGE_MAX_FILE, STAGE_MAX_TOTAL, STAGE_MAX_FILES = 8 << 20, 64 << 20, 2000
#: Where the student's files are inside the jail.
JAIL_SUBMISSION = "/submission"

#: Launchers running now, stopped all at once on Ctrl-C.
_active = set()
_active_lock = threading.Lock()
#: Calls of :func:`_run_child` under way (from before their child starts until it is reaped
#: and its pipes are read): an interrupted grader waits for these, never for a judge.
_children = 0
_children_done = threading.Condition(_active_lock)
#: Set by :func:`stop_all`. A thread that was still starting its child while stop_all looked
#: for children to stop registers it afterwards; it must then stop it at once, or the
#: interrupted grader would wait for that test's whole time limit.
_stopping = threading.Event()


@dataclass
class Staged:
    """A submission copied for the jail: its folder, and the graded file's path inside the jail."""

    folder: str
    jail_file: str
    root: Path
    python_files: list


def _stage_dir():
    """A private folder for a staged submission; enterable (not listable) by the sandbox uid."""
    tmp = tempfile.mkdtemp(prefix="photonlab_stage_")
    os.chmod(tmp, 0o711)
    return tmp


def submission_root(path):
    """The folder of a submission that the graded file belongs to (its lessons' parent)."""
    path = Path(path).resolve()
    if re.fullmatch(r"\d\d_[a-z_]+", path.parent.name):
        return path.parent.parent
    return path.parent


def stage_submission(path, into):
    """Copy the submission's own files into ``into`` for the jail (no links, capped sizes).

    Only regular files with the suffixes of :data:`STAGE_SUFFIXES` are copied, so a link to
    ``/etc/shadow`` or to the grader's results stays behind, and a huge or endless folder
    costs at most :data:`STAGE_MAX_TOTAL` bytes.
    """
    path = Path(path).resolve()
    root = submission_root(path)
    into = Path(into)
    into.mkdir(mode=0o755, exist_ok=True)
    os.chmod(into, 0o755)
    total, count, python = 0, 0, []
    stack = [root]
    while stack:
        folder = stack.pop()
        try:
            entries = sorted(os.scandir(folder), key=lambda e: e.name)
        except OSError:
            continue
        for entry in entries:
            if entry.name.startswith(".") or entry.name in ("__pycache__", "node_modules", "figures"):
                continue
            rel = Path(entry.path).relative_to(root)
            if len(rel.parts) > 6:
                continue
            if entry.is_dir(follow_symlinks=False):
                stack.append(Path(entry.path))
                continue
            if not entry.is_file(follow_symlinks=False) or Path(entry.name).suffix not in STAGE_SUFFIXES:
                continue
            size = entry.stat(follow_symlinks=False).st_size
            if size > STAGE_MAX_FILE or total + size > STAGE_MAX_TOTAL or count >= STAGE_MAX_FILES:
                continue
            target = into / rel
            for parent in reversed(target.relative_to(into).parents):
                d = into / parent
                if not d.exists():
                    d.mkdir(mode=0o755)
            with open(entry.path, "rb") as src, open(target, "xb") as dst:
                shutil.copyfileobj(src, dst, 1 << 20)
            os.chmod(target, 0o644)
            total += size
            count += 1
            if target.suffix == ".py":
                python.append(target)
    if path.is_relative_to(root):
        jail = f"{JAIL_SUBMISSION}/{path.relative_to(root).as_posix()}"
    else:
        jail = f"{JAIL_SUBMISSION}/{path.name}"
    return Staged(str(into), jail, root, python)


def _chunks(fd, size):
    """The bytes of the pipe ``fd`` to its end, ``size`` at a time; closes it."""
    with os.fdopen(fd, "rb", buffering=0) as f:
        while chunk := f.read(size):
            yield chunk


def _tail_reader(fd, keep, out):
    """Read ``fd`` to its end, keeping only the last ``keep`` bytes in ``out[0]``."""
    buf = bytearray()
    for chunk in _chunks(fd, 1 << 16):
        buf += chunk
        if len(buf) > 2 * keep:
            del buf[:-keep]
    out[0] = bytes(buf[-keep:]) if len(buf) > keep else bytes(buf)
    out[1] = len(buf) > keep


def _result_reader(fd, cap, out, imported):
    """Read the result pipe, up to ``cap`` bytes (more is an error); flag the IMPT frame."""
    buf = bytearray()
    for chunk in _chunks(fd, 1 << 20):
        if len(buf) + len(chunk) > cap:
            out[1] = True          # too much: stop keeping it, but drain so the child is not stuck
            continue
        buf += chunk
        if not imported.is_set() and len(buf) >= 16:
            try:
                first = channel.split_frames(bytes(buf[:16 + int.from_bytes(buf[8:16], "big")]))
            except channel.ChannelError:
                first = []
            if first and first[0][0] == b"IMPT":
                imported.set()
    out[0] = bytes(buf)


def _stop(proc):
    """Stop a launcher: it kills the jail and returns once every process of it is reaped."""
    if proc.poll() is None:
        try:
            proc.send_signal(signal.SIGTERM)
            proc.wait(timeout=5)
        except (subprocess.TimeoutExpired, OSError):
            proc.kill()
    proc.wait()


def stop_all():
    """Stop every running child at once (Ctrl-C)."""
    with _active_lock:
        _stopping.set()
        procs = list(_active)
    for proc in procs:
        try:
            proc.send_signal(signal.SIGTERM)
        except OSError:
            pass
    for proc in procs:
        _stop(proc)


def _run_child(request, staged, test_limit, masks=()):
    """Run the worker on ``request`` in the sandbox.

    Returns
    -------
    status : dict
        ``ok``, ``message``, and ``timeout`` / ``import_timeout`` when a limit was hit.
    arrays : dict of str to ndarray
    printed : str
        The tail of what the child printed.
    info : dict
        The ``IMPT`` frame (``defined``, ``seconds``), if it came.
    """
    nonce = secrets.token_hex(16)
    # In the jail the submission is at /submission; without one (basic), where it was copied.
    top = JAIL_SUBMISSION if jail.mode() != "basic" else staged.folder
    request = dict(request, nonce=nonce, memory_mb=MEMORY_MB, student_root=top + "/",
                   file=top + staged.jail_file[len(JAIL_SUBMISSION):])
    cpu = int(IMPORT_TIMEOUT + test_limit + 10)
    limits = dict(LIMITS, memory_mb=MEMORY_MB, cpu_seconds=cpu)
    argv = [sys.executable, "-I", "-B", "-c", _WORKER_BOOT, jail._package_root()]
    out, res = [b"", False], [b"", False]
    imported = threading.Event()
    with _counted_child(), jail.claim_uid() as uid, tempfile.TemporaryDirectory(prefix="photonlab_grade_") as box:
        jail_root = Path(box) / "root"
        jail_root.mkdir()
        r_res, w_res = os.pipe()
        r_out, w_out = os.pipe()
        try:
            proc = jail.start(argv, json.dumps(request).encode(), uid=uid, limits=limits,
                              jail_root=str(jail_root), submission=staged.folder,
                              masks=[*masks, str(Path(__file__).resolve().parent / "data")],
                              result_fd=w_res, output_fd=w_out)
        finally:
            os.close(w_res)
            os.close(w_out)
        with _active_lock:
            _active.add(proc)
            stopped = _stopping.is_set()
        readers = [threading.Thread(target=_result_reader, args=(r_res, MAX_RESULT_BYTES, res, imported),
                                    daemon=True),
                   threading.Thread(target=_tail_reader, args=(r_out, 1500, out), daemon=True)]
        for t in readers:
            t.start()
        status = None
        try:
            t0 = time.monotonic()
            if stopped:
                status = {"ok": False, "message": "grading was interrupted"}
            else:
                while not imported.is_set() and proc.poll() is None and time.monotonic() - t0 < IMPORT_TIMEOUT:
                    imported.wait(0.02)
                if not imported.is_set() and proc.poll() is None:
                    status = {"ok": False, "import_timeout": True}
                else:
                    try:
                        proc.wait(timeout=test_limit)
                    except subprocess.TimeoutExpired:
                        status = {"ok": False, "timeout": True}
        finally:
            _stop(proc)
            with _active_lock:
                _active.discard(proc)
        for t in readers:
            t.join(timeout=2)
    printed = out[0].decode("utf-8", "replace").strip()
    printed = ("..." if out[1] else "") + printed
    if status is not None:
        return status, {}, printed, {}
    status, arrays, info = _parse_result(res, proc.returncode, nonce, request)
    return status, arrays, printed, info


@contextlib.contextmanager
def _counted_child():
    """Count a :func:`_run_child` in :data:`_children` from before its child starts until
    the child is reaped and its pipes are read."""
    global _children
    with _active_lock:
        _children += 1
    try:
        yield
    finally:
        with _active_lock:
            _children -= 1
            _children_done.notify_all()


def _import_report(frames):
    """The ``IMPT`` frame's JSON (callables defined, import seconds), or {}."""
    for kind, payload in frames:
        if kind == b"IMPT":
            try:
                return channel.decode_json(payload, "import report")
            except channel.ChannelError:
                return {}
    return {}


def _parse_result(res, returncode, nonce, request):
    """(status, arrays, import report) from the child's frames: never trusted, never a crash."""
    data, overflow = res
    if overflow:
        return {"ok": False, "message": f"your code's results are larger than {MAX_RESULT_BYTES >> 20} MB; "
                                        "the grader does not read them"}, {}, {}
    info = {}
    try:
        frames = channel.split_frames(data)
        info = _import_report(frames)
        results = [p for k, p in frames if k == b"RSLT"]
        kinds = [k for k, _ in frames]
        if not results:
            raise LookupError
        if len(results) > 1 or any(k not in (b"IMPT", b"RSLT") for k in kinds) or kinds[-1] != b"RSLT":
            raise channel.ChannelError("the child sent frames the grader did not ask for")
        status, arrays = channel.decode_result(results[0], MAX_RESULT_BYTES)
    except LookupError:
        how = (f"was killed by signal {-returncode}" if returncode and returncode < 0
               else f"exited with status {returncode}")
        if returncode == -signal.SIGKILL or returncode == 137:
            how += " (a hard limit: memory, CPU time, file size or processes)"
        return {"ok": False, "message": f"the grading process {how} before your code returned "
                                        "(did it call sys.exit or os._exit, or crash the interpreter?)"}, {}, info
    except channel.ChannelError as exc:
        return {"ok": False, "message": f"the grader could not read your code's results back ({exc}); "
                                        "this test scores zero"}, {}, info
    echo = status.get("echo", {})
    if echo.get("nonce") != nonce or (request["mode"] == "collect" and (
            echo.get("test") != request.get("test") or echo.get("seed") != request.get("seed"))):
        return {"ok": False, "message": "the results that came back are not the ones this test asked for "
                                        "(forged or replayed); this test scores zero"}, {}, info
    return status, {k: np.array(v) for k, v in arrays.items()}, info


def probe(path, names, staged=None):
    """Import the file in a child; return (problem message or None, defined names, import seconds)."""
    own = staged is None
    tmp = _stage_dir() if own else None
    try:
        if own:
            staged = stage_submission(path, Path(tmp) / "s")
        status, _, printed, info = _run_child({"mode": "probe", "uses": list(names)}, staged, 5.0)
    finally:
        if own:
            shutil.rmtree(tmp, ignore_errors=True)
    if status.get("import_timeout"):
        return (f"importing {Path(path).name} did not finish within {IMPORT_TIMEOUT:.0f} s "
                "(is there an infinite loop or a long computation at module level?)"), [], None
    if not status.get("ok"):
        message = status.get("message", "import failed")
        if printed and "photonlab sandbox:" in printed:
            message += f" [{printed[-300:]}]"
        return message, [], None
    defined = info.get("defined", [])
    if not isinstance(defined, list):
        defined = []
    return None, [d for d in defined if isinstance(d, str)], info.get("seconds")


_WORKER_BOOT = ("import sys; sys.path.insert(0, sys.argv[1]); "
                "from photonlab.grading.worker import main; main()")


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


def _without_judges(text):
    """An instructor's suite without its judges: what the child needs to collect, no more.

    The judges hold the expected values and the feedback; the student's code shares the
    child with the collect step, so they stay in the grader.
    """
    import ast

    tree = ast.parse(text)

    def is_judge(node):
        return isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and any(
            isinstance(d, ast.Attribute) and d.attr == "judge" for d in node.decorator_list)

    tree.body = [n for n in tree.body if not is_judge(n)]
    return ast.unparse(tree)


def _suite_spec(suite):
    """How the worker finds a suite: its module, or (hidden tests) its text without judges."""
    source = str(suite.source)
    if source.endswith(".py"):
        return {"source": _without_judges(Path(source).read_text(encoding="utf-8")),
                "name": f"photonlab_hidden_{Path(source).stem}_{zlib.crc32(source.encode())}"}
    return {"module": source}


def run_one(test, path, seed, *, sandbox=True, student=None, time_scale=1.0, staged=None, masks=(),
            reference=False):
    """Run one graded test; return its :class:`Outcome`.

    Parameters
    ----------
    test : GradedTest
    path : str or Path
        The student's file.
    seed : int
    sandbox : bool
        Collect in a sandboxed child process (isolated, time-limited) or in this one.
    student : Student, optional
        For ``sandbox=False``: the already-loaded student.
    time_scale : float
        Multiplies the test's time limit.
    staged : Staged, optional
        The submission copied for the jail (:func:`stage_submission`); made here if None.
    masks : sequence of str
        Host folders hidden from the child (results, hidden tests).
    reference : bool
        The file is the reference solution: calls into the reference are expected.
    """
    t0 = time.perf_counter()
    level = test.suite.level
    printed = ""
    if sandbox:
        limit = test.timeout * time_scale
        tmp = None
        if staged is None:
            tmp = _stage_dir()
            staged = stage_submission(path, Path(tmp) / "s")
        try:
            status, outputs, printed, _ = _run_child(
                {"mode": "collect", "suite": _suite_spec(test.suite), "test": test.name, "seed": int(seed),
                 "uses": [] if reference else list(test.uses)}, staged, limit, masks)
        finally:
            if tmp:
                shutil.rmtree(tmp, ignore_errors=True)
        if _stopping.is_set():
            # Ctrl-C: whatever came back, nobody reads this test's grade; do not judge it.
            return _outcome(test, False, "grading was interrupted", time.perf_counter() - t0, printed=printed)
        if status.get("timeout"):
            return _outcome(test, False, _timeout_message(test, limit), time.perf_counter() - t0, printed=printed)
        if status.get("import_timeout"):
            return _outcome(test, False, f"importing {Path(path).name} did not finish within "
                                         f"{IMPORT_TIMEOUT:.0f} s", time.perf_counter() - t0, printed=printed)
        raised = status.get("echo", {}).get("warnings", [])
        raised = [str(w)[:300] for w in raised[:5]] if isinstance(raised, list) else []
        if not status["ok"]:
            outcome = _outcome(test, False, status["message"], time.perf_counter() - t0, printed=printed)
            outcome.warnings = raised
            return outcome
    else:
        raised = []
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
    if passed and sandbox and not reference:
        # Points only for results of the form that was asked for: made-up or replayed
        # statistics of another size fail here. (A failing judge already says why.)
        problem = structure.mismatch(test, outputs)
        if problem:
            passed, feedback = False, problem
    outcome = _outcome(test, passed, feedback, time.perf_counter() - t0, pvalues, printed)
    outcome.warnings = raised
    return outcome


def is_reference(path):
    """True if ``path`` is one of the installed reference solutions."""
    solutions = Path(__file__).resolve().parent / "solutions"
    return Path(path).resolve().parent == solutions


#: Seconds an interrupted grader waits for its children to be stopped and reaped.
STOP_WAIT = 10.0


def _run_pool(tests, jobs, run):
    """``run(test)`` for every test on ``jobs`` threads, the tests taken in their order.

    On Ctrl-C it stops every child (:func:`stop_all`), waits until they are reaped, and
    re-raises at once. A thread still judging a result that came back before the interrupt
    is left to it: the threads are daemons, so neither this call nor the interpreter's exit
    waits for a judge (a chi-square over many photons, say), and none takes another test.

    Parameters
    ----------
    tests : list of GradedTest
    jobs : int
        Threads, each running one sandboxed child at a time.
    run : callable
        ``run(test)`` gives the test's :class:`Outcome`.

    Returns
    -------
    dict of str to Outcome
        By test name.

    Raises
    ------
    BaseException
        The first error a thread's ``run`` raised (the other threads finish the test they
        hold and take no other), or the KeyboardInterrupt.
    """
    queue = list(reversed(tests))
    outcomes, errors = {}, []
    cancelled = threading.Event()
    take = threading.Lock()

    def worker():
        while not cancelled.is_set():
            with take:
                if not queue:
                    return
                test = queue.pop()
            try:
                outcomes[test.name] = run(test)
            except BaseException as exc:  # noqa: BLE001 - re-raised in the calling thread
                errors.append(exc)
                cancelled.set()

    threads = [threading.Thread(target=worker, daemon=True, name=f"photonlab-grade-{i}")
               for i in range(max(1, min(jobs, len(tests))))]
    try:
        for t in threads:
            t.start()
        # Short timed waits. The kernel may hand a Ctrl-C (a signal to the process) to any of
        # its threads; Python then only flags it for the main thread, whose untimed wait
        # would not wake until a test ended, at its time limit perhaps. Python checks the
        # flag each time a timed wait returns.
        for t in threads:
            while t.is_alive():
                t.join(0.05)
    except BaseException:
        cancelled.set()
        stop_all()
        deadline = time.monotonic() + STOP_WAIT
        with _children_done:
            while _children and time.monotonic() < deadline:
                _children_done.wait(deadline - time.monotonic())
        raise
    if errors:
        raise errors[0]
    return outcomes


def run_tests(tests, path, *, seed=0, jobs=None, sandbox=True, time_scale=1.0, masks=()):
    """Run graded tests on one student file; return their outcomes in the tests' order.

    A file that does not import, or lacks a function, fails the tests concerned at once
    with that message (found by one probe instead of once per test). In the sandbox, a
    submission that imports the reference of a graded function (:mod:`.guard`) scores zero
    on that function's tests.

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
    masks : sequence of str
        Host folders hidden from the children.
    """
    path = Path(path).resolve()
    if not tests:
        return []
    # A new run: an earlier run's stop_all (its Ctrl-C was caught by the caller) is over.
    _stopping.clear()
    needed = sorted({name for t in tests for name in t.uses})
    reference = is_reference(path)
    findings = {}
    tmp = _stage_dir() if sandbox else None
    try:
        if sandbox:
            jail.preflight()
            if not path.is_file():
                return [_outcome(t, False, f"no such file: {path.name}", 0.0) for t in tests]
            staged = stage_submission(path, Path(tmp) / "s")
            problem, defined, _ = probe(path, needed, staged)
            if not reference:
                refs = guard.references(set(needed))
                own = guard.local_imports(Path(staged.folder) / Path(staged.jail_file).relative_to(JAIL_SUBMISSION),
                                          roots=[staged.folder])
                others = guard.other_references(set(needed))
                findings = guard.static_findings(
                    own, needed, {n: (guard.reference_module(o), *(guard.reference_module(x) for x in others.get(n, ())))
                                  for n, o in refs.items()})
        else:
            from .student import StudentError, callables, load_module

            try:
                module = load_module(path)
                problem, defined = None, callables(module)
            except StudentError as exc:
                problem, defined, module = str(exc), [], None
        if problem:
            return [_outcome(t, False, problem, 0.0) for t in tests]
        missing = [n for n in needed if n not in defined]
        results = {}
        runnable = []
        for t in tests:
            lacking = [n for n in t.uses if n in missing]
            flagged = [n for n in t.uses if n in findings]
            if lacking:
                results[t.name] = _outcome(t, False, f"{path.name} has no function {lacking[0]!r}; keep the "
                                                     "exercise's function names", 0.0)
            elif flagged:
                results[t.name] = _outcome(t, False, findings[flagged[0]], 0.0)
            else:
                runnable.append(t)
        if sandbox:
            # Longest tests first, so the workers finish together.
            order = sorted(runnable, key=lambda t: -t.timeout)
            results.update(_run_pool(order, jobs or os.cpu_count() or 1,
                                     lambda t: run_one(t, path, test_seed(t, seed), time_scale=time_scale,
                                                       staged=staged, masks=masks, reference=reference)))
        else:
            from .student import Student

            for t in runnable:
                student = Student(path, t.uses, module=module)
                results[t.name] = run_one(t, path, test_seed(t, seed), sandbox=False, student=student)
        return [results[t.name] for t in tests]
    finally:
        if tmp:
            shutil.rmtree(tmp, ignore_errors=True)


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


def run_lesson(lesson, path, *, hidden=False, extra_suites=(), seed=0, jobs=None, sandbox=True, time_scale=1.0,
               masks=()):
    """Run a lesson's tests on ``path``.

    Parameters
    ----------
    lesson : photonlab.grading.catalog.Lesson
    path : str or Path
    hidden : bool
        Run the hidden tests too (``grade``); ``check`` runs the visible ones only.
    extra_suites : list of Suite
        An instructor's extra tests for this lesson (``grade --hidden-tests``).
    seed, jobs, sandbox, time_scale, masks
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
    outcomes = run_tests(tests, path, seed=seed, jobs=jobs, sandbox=sandbox, time_scale=time_scale, masks=masks)
    return LessonResult(lesson.folder, str(path), outcomes, time.perf_counter() - t0, skipped)
