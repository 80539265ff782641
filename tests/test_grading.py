"""The autograder: the reference gets full marks, the stubs zero, every typical wrong
implementation fails with its own feedback, and misbehaving student code is contained.

Most tests grade in-process (fast); the end-to-end ones go through the sandbox and the
command line, as a student and an instructor would.
"""

import importlib.util
import inspect
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from photonlab.cli import main as cli
from photonlab.grading.catalog import LESSONS, find_lesson
from photonlab.grading.framework import ALPHA, VISIBILITIES
from photonlab.grading.runner import run_lesson, run_tests

ROOT = Path(__file__).resolve().parents[1]
WRONG = ROOT / "tests" / "wrong"
ROBUST = WRONG / "robust"
SETUP = find_lesson("setup")


def _expectations(path):
    spec = importlib.util.spec_from_file_location(f"expect_{path.parent.name}_{path.stem}", path)
    module = importlib.util.module_from_spec(spec)
    sys.path.insert(0, str(path.parent))
    try:
        spec.loader.exec_module(module)
    finally:
        sys.path.remove(str(path.parent))
    return module.EXPECT


SUBMISSIONS = sorted(p for lesson in LESSONS for p in (WRONG / lesson.folder).glob("[!_]*.py"))
#: Submissions whose pure-Python kd-tree searches take 10-30 s each on the grader's large
#: cases: run with ``-m slow`` (the lesson keeps its other wrong and right implementations).
SLOW_SUBMISSIONS = {"05_storage/prune_delta2_with_r", "05_storage/ok_recursive", "05_storage/pads_with_repeats"}


def _slow(path):
    return f"{path.parent.name}/{path.stem}" in SLOW_SUBMISSIONS


# ----------------------------------------------------------------------------- the reference

@pytest.mark.parametrize("half", [0, 1])
def test_reference_gets_full_marks_through_the_sandbox(half, tmp_path, capsys):
    # Every lesson, hidden tests included, in two halves (every other lesson): a minute of
    # grading in all, which the suite's two workers share. The seed is fixed: at a fresh
    # seed each run a correct reference fails at the grader's designed rate (about 1e-3 per
    # lesson run, so about one suite run in a hundred); that rate is measured apart
    # (python -m photonlab.grading.false_failures, grading/data/false_failures_*.txt).
    lessons = LESSONS[half::2]
    out = tmp_path / "results.json"
    assert cli(["grade", "--reference", "--lessons", ",".join(l.folder for l in lessons),
                "--results", str(out), "--seed", str(20261222 + half)]) == 0
    text = capsys.readouterr().out
    assert "full marks" in text and "FAILED" not in text
    results = json.loads(out.read_text())
    assert results["score"] == results["extra_data"]["max_score"] > 0
    assert {t["status"] for t in results["tests"]} == {"passed"}
    assert {t["name"].split(":")[0] for t in results["tests"]} == {l.folder for l in lessons}
    assert any(t["visibility"] == "hidden" for t in results["tests"])


def _schema_ok(results):
    import jsonschema

    schema = json.loads((ROOT / "tests" / "data" / "gradescope_results.schema.json").read_text())
    jsonschema.validate(results, schema)
    assert set(results) >= {"score", "tests", "extra_data"} and "max_score" not in results
    for t in results["tests"]:
        assert set(t) >= {"name", "score", "max_score", "status", "output", "visibility"}
        assert t["status"] in ("passed", "failed")
        assert t["visibility"] in VISIBILITIES
        assert 0 <= t["score"] <= t["max_score"]
        assert isinstance(t["output"], str) and t["output"]
    assert results["score"] == pytest.approx(sum(t["score"] for t in results["tests"]))
    assert results["extra_data"]["max_score"] == pytest.approx(sum(t["max_score"] for t in results["tests"]))
    assert isinstance(results["extra_data"]["seed"], int)


@pytest.mark.parametrize("lesson", LESSONS, ids=lambda l: l.folder)
def test_reference_records_no_more_comparisons_than_declared(lesson):
    # The Šidák split is only right if each judge makes the comparisons its test declares.
    suite = lesson.suite()
    outcomes = run_tests(suite.tests, lesson.solution, sandbox=False)
    for test, o in zip(suite.tests, outcomes):
        assert o.passed, (o.name, o.feedback)
        assert len(o.pvalues) <= test.stats, (o.name, o.pvalues)
    assert suite.level <= ALPHA * (1 + 1e-12)


# ------------------------------------------------------------------------------- the stubs

@pytest.fixture(scope="module")
def stubs(tmp_path_factory):
    """Untouched lessons made from the references: the working tree's lessons/ may hold a
    student's work (tests/lesson_stubs.py)."""
    sys.path.insert(0, str(ROOT / "tests"))
    try:
        from lesson_stubs import write_stub_lessons
    finally:
        sys.path.remove(str(ROOT / "tests"))
    return write_stub_lessons(tmp_path_factory.mktemp("lessons"))


def test_untouched_lessons_folder_is_a_valid_submission_that_grades_to_zero(tmp_path, capsys, stubs):
    # Two lessons through the sandbox and the command line (every lesson in-process:
    # tests/test_lesson_stubs.py).
    out = tmp_path / "results.json"
    # Exit status 1: tests failed (0 only when every test passes, 2 for bad input).
    assert cli(["grade", str(stubs), "--lessons", "setup,scattering", "--results", str(out)]) == 1
    results = json.loads(out.read_text())
    _schema_ok(results)
    assert results["score"] == 0 and results["extra_data"]["max_score"] > 0
    assert {t["name"].split(":")[0] for t in results["tests"]} == {"00_setup", "02_scattering"}
    assert all("not implemented yet" in t["output"] for t in results["tests"])
    assert "total" in capsys.readouterr().out


@pytest.mark.parametrize("lesson", LESSONS, ids=lambda l: l.folder)
def test_exercise_stubs_have_the_reference_signatures(lesson):
    # The signatures and docstrings hold whether or not a student has filled the stub in.
    spec = importlib.util.spec_from_file_location(f"stub_{lesson.folder}", ROOT / "lessons" / lesson.folder / "exercise.py")
    stub = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(stub)
    spec = importlib.util.spec_from_file_location(f"ref_{lesson.folder}", lesson.solution)
    ref = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(ref)
    for name in lesson.functions:
        fn, reference = getattr(stub, name), getattr(ref, name)
        assert inspect.signature(fn) == inspect.signature(reference), name
        doc = inspect.getdoc(fn)
        assert doc and "Parameters" in doc and "Returns" in doc, name


# --------------------------------------------------------------------- wrong implementations

_outcomes = {}


def _graded(path, names=None):
    """Outcomes of a submission's tests (all, or the named ones), graded once per session."""
    key = (path, tuple(names) if names else None)
    if key not in _outcomes:
        suite = find_lesson(path.parent.name).suite()
        tests = [suite.get(n) for n in names] if names else suite.tests
        _outcomes[key] = {o.name: o for o in run_tests(tests, path, seed=3, sandbox=False)}
    return _outcomes[key]


@pytest.mark.parametrize("path", [pytest.param(p, marks=pytest.mark.slow) if _slow(p) else p for p in SUBMISSIONS],
                         ids=lambda p: f"{p.parent.name}/{p.stem}")
def test_submission_with_known_outcome(path):
    expect = _expectations(path)
    # A correct variant must pass everything; a wrong one is graded on the tests it names.
    for o in _graded(path, list(expect) or None).values():
        if not expect:
            assert o.passed, f"{o.name}: {o.feedback}"
        else:
            assert not o.passed, f"{o.name} passed"
            assert expect[o.name] in o.feedback, f"{o.name}: {o.feedback!r} lacks {expect[o.name]!r}"


@pytest.mark.parametrize("lesson, slow", [(l, False) for l in LESSONS] + [
    pytest.param(l, True, marks=pytest.mark.slow) for l in LESSONS if any(_slow(p) for p in SUBMISSIONS
                                                                           if p.parent.name == l.folder)],
    ids=lambda x: x.folder if hasattr(x, "folder") else ("with the slow ones" if x else ""))
def test_each_lesson_has_three_wrong_implementations_with_their_own_feedback(lesson, slow):
    # The fast run leaves out the slow submissions (pure-Python kd-trees), which -m slow adds.
    wrong = [p for p in SUBMISSIONS if p.parent.name == lesson.folder and _expectations(p) and (slow or not _slow(p))]
    assert len(wrong) >= 3
    first = {}
    for p in wrong:
        expect = _expectations(p)
        name = next(iter(expect))
        first[p.stem] = _graded(p, list(expect))[name].feedback
    assert len(set(first.values())) == len(first), first


def test_wrong_implementations_fail_whatever_the_seed():
    # Wrong code must fail by a wide margin, not by the luck of one seed.
    path = WRONG / "01_emission" / "uniform_hemisphere.py"
    suite = find_lesson("emission").suite()
    for seed in (0, 1, 2):
        (o,) = run_tests([suite.get("square_directions")], path, seed=seed, sandbox=False)
        assert not o.passed and "not cosine-weighted" in o.feedback


# ----------------------------------------------------------------------------- robustness

def _sandboxed(name, lesson=SETUP, time_scale=1.0):
    result = run_lesson(lesson, ROBUST / name, hidden=True, time_scale=time_scale)
    return {o.name: o for o in result.outcomes}


def test_exception_scores_zero_and_the_rest_is_graded():
    o = _sandboxed("raises.py")
    assert not o["normalize_rows"].passed
    assert "raised ValueError: something went wrong" in o["normalize_rows"].feedback
    assert "raises.py, line" in o["normalize_rows"].feedback
    assert all(o[n].passed for n in ("cube_range", "cube_uniform", "cube_repeatable"))


def test_nan_wrong_shape_and_wrong_dtype_get_clear_messages():
    o = _sandboxed("nan.py")
    assert "NaN" in o["cube_uniform"].feedback and o["normalize_rows"].passed
    o = _sandboxed("wrong_shape.py")
    assert "shape (60000, 2)" in o["cube_range"].feedback
    assert "shape (2003,)" not in o["normalize_rows"].feedback or "shape" in o["normalize_rows"].feedback
    o = _sandboxed("wrong_dtype.py")
    assert "dtype" in o["cube_range"].feedback
    assert o["normalize_rows"].passed          # a list of rows converts to an array


def test_infinite_loop_hits_the_time_limit_and_the_rest_is_graded():
    o = _sandboxed("infinite_loop.py", time_scale=0.3)
    assert not o["normalize_rows"].passed and "did not finish" in o["normalize_rows"].feedback
    assert o["cube_uniform"].passed


def test_broken_files_exits_and_memory_hogs_are_contained():
    o = _sandboxed("syntax_error.py")
    assert all("syntax error at line 5" in x.feedback for x in o.values())
    o = _sandboxed("exits.py")
    assert "SystemExit" in o["normalize_rows"].feedback
    assert "exited with status 7" in o["cube_range"].feedback
    o = _sandboxed("memory_hog.py")
    assert "memory" in o["normalize_rows"].feedback.lower() and o["cube_uniform"].passed
    o = _sandboxed("missing_and_signature.py")
    assert "no function 'cube_points'" in o["cube_range"].feedback
    assert "keep the signature" in o["normalize_rows"].feedback


def test_an_infinite_loop_at_import_is_reported_once(monkeypatch):
    import photonlab.grading.runner as runner

    monkeypatch.setattr(runner, "IMPORT_TIMEOUT", 2.0)
    o = _sandboxed("slow_import.py")
    assert all("did not finish within 2 s" in x.feedback for x in o.values())


def test_student_code_cannot_change_the_expected_values():
    o = _sandboxed("tampers.py")
    # The guard sees the replaced functions; each test scores zero and says why.
    assert all(not x.passed for x in o.values())
    assert "replaced" in o["normalize_rows"].feedback and "numpy.allclose" in o["normalize_rows"].feedback
    # ...and the grader's own modules are untouched.
    import photonlab.grading.checks as checks

    assert checks.multinomial_pvalue.__module__ == "photonlab.grading.checks"


def test_what_the_student_printed_is_shown_with_a_failure():
    o = _sandboxed("prints.py")
    assert not o["cube_range"].passed and "debugging line 4999" in o["cube_range"].printed


# ------------------------------------------------------------------------ the command line

def test_check_exit_status_and_report(capsys, stubs):
    assert cli(["check", "setup", str(SETUP.solution)]) == 0
    out = capsys.readouterr().out
    assert "PASS" in out and "4 of 4 tests passed" in out
    assert cli(["check", "emission", str(stubs / "01_emission" / "exercise.py")]) == 1
    out = capsys.readouterr().out
    assert "FAIL" in out and "0/" in out and "hidden test(s) are run only when the lesson is graded" in out


def test_check_finds_the_exercise_from_the_current_folder(monkeypatch, capsys, stubs):
    monkeypatch.chdir(stubs / "03_roulette")
    assert cli(["check", "roulette"]) == 1
    assert "03_roulette/exercise.py" in capsys.readouterr().out


def test_bad_input_is_one_line_not_a_traceback():
    for argv, message in ((["check", "nonsense"], "no lesson 'nonsense'"),
                          (["check", "setup", "/nonexistent/x.py"], "no such file"),
                          (["check", "ambient_occlusion", "/nonexistent/x.py"], "no such file"),
                          (["grade", "/nonexistent"], "no such folder"),
                          (["grade"], "give a submission folder")):
        proc = subprocess.run([sys.executable, "-m", "photonlab", *argv], capture_output=True, text=True, cwd=ROOT)
        assert proc.returncode == 2, (argv, proc.stderr)
        assert message in proc.stderr and "Traceback" not in proc.stderr, (argv, proc.stderr)


HIDDEN_SUITE = '''
import numpy as np
from photonlab.grading import framework

SUITE = framework.Suite("00_setup")


@SUITE.test("instructor: normalize keeps huge vectors finite", points=4, uses=("normalize",),
            visibility="hidden")
def huge(student, seed):
    return {"u": student.normalize(np.array([[1e200, 1e200, 0.0]]))}


@huge.judge
def _(out, seed, ctx):
    if not np.allclose(out["u"], [[2 ** -0.5, 2 ** -0.5, 0.0]]):
        raise framework.Fail("huge vectors overflow: divide by the largest component first")
    return "fine"
'''


#: A correct lesson 00 of a student's own (the reference's text itself would be refused as a copy).
OWN_SETUP = """
import numpy as np

def normalize(v):
    v = np.asarray(v, dtype=float)
    return v / np.sqrt(np.sum(v * v, axis=1))[:, None]

def cube_points(n, rng):
    return rng.uniform(-1.0, 1.0, size=(n, 3))
"""


def test_grade_runs_an_instructors_hidden_tests(tmp_path):
    hidden = tmp_path / "hidden"
    hidden.mkdir()
    (hidden / "setup_extra.py").write_text(HIDDEN_SUITE)
    submission = tmp_path / "submission" / "00_setup"
    submission.mkdir(parents=True)
    (submission / "exercise.py").write_text(OWN_SETUP)
    out = tmp_path / "results.json"
    assert cli(["grade", str(submission.parent), "--hidden-tests", str(hidden), "--results", str(out)]) == 1   # the hidden test fails
    results = json.loads(out.read_text())
    _schema_ok(results)
    extra = [t for t in results["tests"] if "instructor" in t["name"]]
    assert len(extra) == 1 and extra[0]["visibility"] == "hidden" and extra[0]["max_score"] == 4
    # The reference normalise overflows (|v|² = inf), so the instructor's test fails it.
    assert extra[0]["status"] == "failed" and "overflow" in extra[0]["output"]
    assert results["score"] == results["extra_data"]["max_score"] - 4
    # Listed lessons missing from the submission score zero.
    assert cli(["grade", str(submission.parent), "--lessons", "setup,emission", "--results", str(out)]) == 1   # lesson 01 is missing
    results = json.loads(out.read_text())
    assert any("not in the submission" in t["output"] for t in results["tests"])


# -------------------------------------------------------------------- lessons and data

@pytest.mark.parametrize("lesson", LESSONS, ids=lambda l: l.folder)
def test_walkthrough_runs_as_a_script_in_percent_format(lesson, tmp_path):
    # One test per lesson: the twelve scripts take 40 s together, which the suite's workers
    # share better apart.
    env = dict(os.environ, MPLBACKEND="Agg", PHOTONLAB_FIGURE_DIR=str(tmp_path), PHOTONLAB_USE_REFERENCE="1")
    path = ROOT / "lessons" / lesson.folder / "walkthrough.py"
    text = path.read_text()
    assert "format_name: percent" in text and "# %% [markdown]" in text
    proc = subprocess.run([sys.executable, str(path)], capture_output=True, text=True, env=env, cwd=tmp_path)
    assert proc.returncode == 0, (lesson.folder, proc.stderr[-2000:])
    assert len(list(tmp_path.glob("*.png"))) == 1, lesson.folder


def test_lessons_have_their_readme():
    for lesson in LESSONS:
        readme = (ROOT / "lessons" / lesson.folder / "README.md").read_text()
        assert "## Objectives" in readme and f"photonlab check {lesson.short}" in readme


def test_reference_data_is_current():
    from photonlab.grading.reference_data import is_current

    assert is_current(), "run: python -m photonlab.grading.reference_data"


def test_homogeneity_test_is_calibrated_against_a_stored_sample():
    # The two-sample chi-square must not reject a sample of the reference's own distribution
    # more often than its level, though the stored counts carry noise of their own.
    from photonlab.grading.checks import homogeneity_pvalue

    rng = np.random.default_rng(0)
    p = rng.dirichlet(np.full(65, 2.0))
    ref = rng.multinomial(2_000_000, p)
    ps = np.array([homogeneity_pvalue(rng.multinomial(100_000, p), ref) for _ in range(400)])
    assert 0.02 < (ps < 0.05).mean() < 0.09
    assert (ps < 0.001).mean() < 0.01


@pytest.mark.slow
def test_false_failure_rate_over_many_seeds():
    from photonlab.grading.false_failures import measure

    results = measure(LESSONS, runs=40)
    assert sum(len(r["failed"]) for r in results.values()) == 0


# ----------------------------------------------------------------------- mutation testing

def test_mutation_bundles_are_self_contained_and_pass_their_lesson(tmp_path):
    # The unmutated bundle is a student-style file holding all the code the lesson's
    # functions run; it must get full marks, or no mutant's verdict would mean anything.
    from photonlab.grading import mutation

    for name in ("03_roulette", "08_irradiance_caching"):
        lesson = find_lesson(name)
        tree = mutation.bundle(lesson)
        source = __import__("ast").unparse(tree)
        assert "from photonlab" not in source and "import photonlab" not in source
        verdict = mutation.grade(lesson, tree, None, tmp_path)
        assert not verdict.killed, (name, verdict.by, verdict.feedback)


def test_mutants_are_made_and_a_plain_mistake_is_killed(tmp_path):
    from photonlab.grading import mutation

    lesson = find_lesson("03_roulette")
    tree = mutation.bundle(lesson)
    found = {m.id: m for m in mutation.mutants(lesson, tree)}
    assert len(found) > 30 and len({m.path for m in found.values()}) > 10
    # Reflect when ξ ≥ P_R: the events' probabilities are swapped, a visible test fails.
    flipped = found["russian_roulette+31: xi < p_reflect -> xi >= p_reflect"]
    verdict = mutation.grade(lesson, tree, flipped, tmp_path)
    assert verdict.killed and verdict.by
    # An infinite loop is stopped by the time limit and counts as killed.
    loop = mutation.Mutant(lesson.folder, "russian_roulette", 0, "", "", flipped.path,
                           __import__("ast").parse("(lambda: [None for _ in iter(int, 1)])()").body[0].value)
    saved = mutation.TEST_TIMEOUT
    mutation.TEST_TIMEOUT = 0.5
    try:
        verdict = mutation.grade(lesson, tree, loop, tmp_path)
    finally:
        mutation.TEST_TIMEOUT = saved
    assert verdict.killed


def test_equivalent_mutants_are_listed_with_a_reason_and_exist():
    # Each line names a mutant the tool still makes, so the list stays true to the code.
    from photonlab.grading import mutation

    listed = mutation.load_equivalent()
    assert listed, "photonlab/grading/data/equivalent_mutants.txt is empty"
    made = {}
    for (folder, mid), reason in listed.items():
        if folder not in made:
            made[folder] = {m.id for m in mutation.mutants(find_lesson(folder))}
        assert mid in made[folder], (folder, mid)
        assert len(reason) > 10, (folder, mid)


def test_mutant_ids_holding_a_bar_are_read_whole():
    # "a | b" mutants (an or of two masks) hold the file's separator: the lesson is the first
    # field and, in the equivalent list, the reason the last.
    from photonlab.grading import mutation

    mid = "store_photon+24: (d[:, 0] > 0) & (d[:, 1] > 0) -> (d[:, 0] > 0) | (d[:, 1] > 0)"
    wanted = mutation._wanted_ids(f"10_two_passes | {mid}\n# 10_two_passes | commented\n05_storage | x+1: a -> b | why\n")
    assert wanted == {"10_two_passes": {mid}, "05_storage": {"x+1: a -> b | why"}}
    assert mutation._is_wanted(mid, wanted["10_two_passes"])
    assert mutation._is_wanted("x+1: a -> b", wanted["05_storage"])
    assert not mutation._is_wanted("x+1: a -> c", wanted["05_storage"])


def test_mutation_summary_names_listed_mutants_that_a_test_killed():
    # A listed "equivalent" mutant that dies is a wrong or stale line of the list.
    from types import SimpleNamespace

    from photonlab.grading import mutation

    verdicts = [mutation.Verdict(SimpleNamespace(id=f"f+{i}: a -> b"), killed, "t" if killed else "", "", 0.1)
                for i, killed in enumerate((True, True, False, False))]
    text = mutation.summary({"01_emission": verdicts}, {("01_emission", "f+1: a -> b"): "why",
                                                        ("01_emission", "f+2: a -> b"): "why"})
    assert "01_emission | f+3: a -> b" in text.split("survivors (not listed as equivalent):")[1]
    listed_but_killed = text.split("killed, yet listed as equivalent")[1]
    assert "f+1: a -> b" in listed_but_killed and "f+0" not in listed_but_killed and "f+2" not in listed_but_killed


def test_stream_tests_catch_code_that_draws_from_np_random():
    # The random stream is the student's argument: np.random fails every stochastic stage.
    for folder, name, test in (("01_emission", "global_random", "point_stream"),
                               ("03_roulette", "global_random", "xi_stream"),
                               ("09_ambient_occlusion", "global_random", "ao_stream")):
        (o,) = _graded(WRONG / folder / f"{name}.py", [test]).values()
        assert not o.passed and "np.random" in o.feedback
    for lesson in LESSONS:
        suite = lesson.suite()
        streams = [t for t in suite.tests if t.name.endswith("_stream")]
        outcomes = run_tests(streams, lesson.solution, sandbox=False)
        assert all(o.passed for o in outcomes), [(o.name, o.feedback) for o in outcomes]
