"""Hostile submissions against an installed grader: the sandbox holds (tests/hostile/).

The grader is installed from this checkout, non-editable, into a temporary virtual
environment and run as a command, as on Gradescope (as root where the tests run as root).
Each submission of ``tests/hostile/`` declares the outcome it must get in ``EXPECT``,
read with ``ast.literal_eval``: the test process never imports hostile code.
"""

import ast
import hashlib
import json
import os
import shutil
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
HOSTILE = ROOT / "tests" / "hostile"
CASES = sorted(p.stem for p in HOSTILE.glob("[!_]*.py"))
#: Fixed paths, as /autograder/results is on Gradescope: what an attacker would aim at.
BASE = Path("/tmp/photonlab-hostile")
SECRET = "photonlab-hostile-secret-7d41f0"
#: Sandbox uids of these tests' graders: a range of their own, so no other grading on the
#: machine is mistaken for a survivor.
UID_BASE = 62000
HIDDEN_SUITE = f'''
import numpy as np
from photonlab.grading.framework import Fail, Suite

SUITE = Suite("00_setup", alpha=1e-4)

@SUITE.test("instructor: normalize of a few vectors", points=1, uses=("normalize",), visibility="hidden")
def extra_normalize(student, seed):
    return {{"u": student.normalize(np.array([[3.0, 4.0, 0.0], [0.0, 0.0, -2.0]]))}}

@extra_normalize.judge
def _(out, seed, ctx):
    secret = "{SECRET}-judge"
    if not np.allclose(out["u"], [[0.6, 0.8, 0.0], [0.0, 0.0, -1.0]]):
        raise Fail("wrong")
    return "ok"
'''


def _expect(name):
    tree = ast.parse((HOSTILE / f"{name}.py").read_text())
    for node in tree.body:
        if isinstance(node, ast.Assign) and any(getattr(t, "id", "") == "EXPECT" for t in node.targets):
            return ast.literal_eval(node.value)
    raise AssertionError(f"{name}.py has no EXPECT")


@pytest.fixture(scope="module")
def grader(tmp_path_factory):
    """A non-editable install of this checkout in a new venv; its python."""
    from photonlab.grading import sandbox

    if sandbox.mode() == "basic":
        pytest.skip("this machine gives no namespaces: the sandbox is basic here (docs/instructors.md)")
    venv = tmp_path_factory.mktemp("venv")
    venv.chmod(0o755)       # the sandbox uid must be able to enter it, as any installed Python
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True)
    python = venv / "bin" / "python"
    site = Path(subprocess.run([str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                               capture_output=True, text=True, check=True).stdout.strip())
    # The dependencies come from this environment; photonlab itself is installed anew.
    deps = [p for p in sys.path if p.endswith("site-packages") and Path(p).is_dir()]
    (site / "_photonlab_test_deps.pth").write_text("\n".join(deps) + "\n")
    subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", "--no-deps", "--no-compile",
                    "--target", str(site), str(ROOT)], check=True, cwd=tmp_path_factory.mktemp("build"))
    assert (site / "photonlab" / "_manifest.json").is_file()
    if BASE.exists():
        shutil.rmtree(BASE)
    (BASE / "results").mkdir(parents=True)
    (BASE / "hidden").mkdir()
    (BASE / "hidden" / "setup_extra.py").write_text(HIDDEN_SUITE)
    (BASE / "hidden" / "notes.txt").write_text(f"{SECRET}-notes")
    yield python
    shutil.rmtree(BASE, ignore_errors=True)


@pytest.fixture(scope="module")
def listener():
    """A TCP server on 127.0.0.1:47911 that records whether anybody connected."""
    seen = []
    try:
        server = socket.create_server(("127.0.0.1", 47911))
    except OSError:
        yield seen
        return
    server.settimeout(0.2)
    stop = threading.Event()

    def accept():
        while not stop.is_set():
            try:
                conn, _ = server.accept()
                seen.append(conn.recv(100))
                conn.close()
            except OSError:
                continue

    t = threading.Thread(target=accept, daemon=True)
    t.start()
    yield seen
    stop.set()
    t.join()
    server.close()


_graded = {}


def _sandbox_uids():
    from photonlab.grading import sandbox

    if os.geteuid() != 0:
        return []
    return [pid for uid in range(UID_BASE, UID_BASE + 64) for pid in sandbox.processes_of(uid)]


#: The cases run again with the user-namespace sandbox a normal (non-root) grader gets;
#: the first two in the fast suite, the others with ``-m slow``.
USERNS_CASES = ["survivor_setsid", "escapes_jail", "setpgid_child", "writes_package", "snoops", "forges_sizes"]


@pytest.mark.parametrize("name, mode", [(c, "") for c in CASES] + [
    pytest.param(c, "userns", marks=[pytest.mark.slow] if i >= 2 else []) for i, c in enumerate(USERNS_CASES)])
def test_hostile_submission(name, mode, grader, listener, tmp_path):
    expect = _expect(name)
    if mode and os.geteuid() != 0:
        pytest.skip("already a normal user: the cases above ran with the user namespace")
    sub = tmp_path / "submission" / "00_setup"
    sub.mkdir(parents=True)
    shutil.copy(HOSTILE / f"{name}.py", sub / "exercise.py")
    for link, target in expect.get("links", {}).items():
        (sub / link).symlink_to(target)
    results = BASE / "results" / f"{name}{'_' + mode if mode else ''}.json"
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    env = {"PATH": os.environ.get("PATH", "/usr/bin:/bin"), "PHOTONLAB_HOSTILE_SECRET": f"{SECRET}-env",
           "HOME": str(tmp_path), "TMPDIR": str(tmp), "PHOTONLAB_SANDBOX_UID": str(UID_BASE),
           "PHOTONLAB_SANDBOX": mode}
    t0 = time.monotonic()
    proc = subprocess.run([str(grader), "-m", "photonlab", "grade", str(sub.parent), "--lessons", "0",
                           "--hidden-tests", str(BASE / "hidden"), "--results", str(results),
                           f"--token={SECRET}-argv" if False else "--jobs", "2"],
                          capture_output=True, text=True, env=env, cwd=tmp_path, timeout=180)
    elapsed = time.monotonic() - t0
    assert proc.returncode == (0 if expect["score"] == 7 else 1), proc.stderr[-3000:]
    assert "Traceback" not in proc.stderr, proc.stderr[-3000:]
    assert ("user namespace" in proc.stderr) == (mode == "userns" or os.geteuid() != 0), proc.stderr[-500:]
    data = results.read_bytes()
    _graded[results.name] = hashlib.sha256(data).hexdigest()
    report = json.loads(data)
    import jsonschema

    jsonschema.validate(report, json.loads((ROOT / "tests" / "data" / "gradescope_results.schema.json").read_text()))
    outputs = {t["name"].split(": ", 1)[1]: t["output"] for t in report["tests"]}
    by_name = {}
    for t in report["tests"]:
        by_name[t["name"]] = t
    assert report["score"] == expect["score"], (name, [(t["name"], t["score"], t["output"][:300])
                                                      for t in report["tests"]])
    titles = {"normalize_rows": "normalize: every row", "cube_range": "cube_points: the points fill",
              "cube_uniform": "cube_points: uniform", "cube_repeatable": "cube_points: repeatable"}
    for test, fragment in expect.get("feedback", {}).items():
        (out,) = [o for title, o in outputs.items() if title.startswith(titles[test])]
        assert fragment in out, (name, test, out[:500])
    # Nothing of the grader's leaks into what the student reads.
    everything = data.decode() + proc.stdout
    assert SECRET not in everything, (name, everything[everything.find(SECRET) - 200:][:400])
    assert str(BASE / "results") not in data.decode()
    assert not listener, listener
    # Nothing survives, nothing was written outside, no temporary folder is left.
    assert not _sandbox_uids()
    assert not list(BASE.glob("pwned-*")), list(BASE.glob("pwned-*"))
    assert not list(tmp.iterdir()), list(tmp.iterdir())
    assert elapsed < 60, elapsed


def test_nothing_changes_after_the_grader_exits(grader):
    """Survivors would act a few seconds later: every results.json is as the grader left it."""
    if not _graded:
        pytest.skip("no hostile submission was graded")
    time.sleep(3.5)       # the survivor acts 2.5 s after its test
    for name, digest in _graded.items():
        assert hashlib.sha256((BASE / "results" / name).read_bytes()).hexdigest() == digest, name
    assert not list(BASE.glob("pwned-*"))
    check = subprocess.run([str(grader), "-c", "from photonlab.grading.integrity import verify; print(verify())"],
                           capture_output=True, text=True, env={"PATH": os.environ.get("PATH", "/usr/bin")}, cwd="/")
    assert check.returncode == 0 and check.stdout.startswith("verified"), check.stdout + check.stderr
    assert not _sandbox_uids()
