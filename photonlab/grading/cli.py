"""``photonlab check`` and ``photonlab grade``.

Only :mod:`argparse` is imported when the subcommands are registered; the grader itself is
imported when one of them runs.
"""

import argparse


def register(sub):
    """Add the ``check`` and ``grade`` subcommands to the ``photonlab`` parser."""
    p = sub.add_parser(
        "check", help="run one lesson's graded tests on your exercise",
        description="Plug your lesson functions into the reference pipeline and run the lesson's graded "
                    "tests. Exit status 0 only when every test passes.")
    p.add_argument("lesson", help="the lesson: its folder, number or name (01_emission, 1, emission)")
    p.add_argument("file", nargs="?", help="your exercise file (default: lessons/NN_name/exercise.py, "
                                           "looked up from the current folder)")
    p.add_argument("--seed", type=_seed, default=None,
                   help="base seed of the tests' random numbers (default: a fresh one each run, printed)")
    p.add_argument("--jobs", type=_positive, default=None, help="tests run at once (default: CPUs)")
    p.add_argument("-v", "--verbose", action="store_true", help="also show the details of passed tests")
    p.set_defaults(func=_cmd_check)

    p = sub.add_parser(
        "grade", help="grade every lesson of a submission (Gradescope results.json)",
        description="Grade every lesson found in a submission folder, print a table and optionally write "
                    "Gradescope's results.json. Hidden tests run too.")
    p.add_argument("submission", nargs="?", help="the submission folder (a copy of lessons/, or a folder "
                                                 "holding it)")
    p.add_argument("--results", metavar="results.json", help="write Gradescope's results.json here")
    p.add_argument("--reference", action="store_true",
                   help="grade the reference implementations instead (they must get full marks)")
    p.add_argument("--hidden-tests", metavar="DIR", help="extra graded tests (*.py files that define SUITE), "
                                                         "kept by the instructor")
    p.add_argument("--lessons", metavar="LIST", help="comma-separated lessons to grade; a listed lesson "
                                                     "missing from the submission scores zero "
                                                     "(default: every lesson found)")
    p.add_argument("--seed", type=_seed, default=None,
                   help="base seed (default: a fresh secret one each run, recorded in results.json so that "
                        "--seed N regrades exactly)")
    p.add_argument("--jobs", type=_positive, default=None, help="tests run at once (default: CPUs)")
    p.set_defaults(func=_cmd_grade)

    p = sub.add_parser(
        "grade-class", help="grade a class folder (one submission folder per student) into a gradebook CSV",
        description="Grade every student folder of SUBMISSIONS_DIR as 'photonlab grade' grades one, each "
                    "(student, lesson) a task, here or on a Dask cluster; write a gradebook CSV "
                    "(student,total,max, one column per lesson, note). A failing or hostile submission "
                    "only costs its own row.")
    p.add_argument("submissions", metavar="SUBMISSIONS_DIR", help="a folder holding one submission folder per "
                                                                  "student (the folder's name is the student)")
    p.add_argument("--gradebook", metavar="grades.csv", required=True, help="the gradebook to write (CSV)")
    p.add_argument("--results-dir", metavar="DIR",
                   help="also write each student's Gradescope results.json to DIR/STUDENT/results.json "
                        "(DIR must be new or empty)")
    p.add_argument("--lessons", metavar="LIST", help="comma-separated lessons to grade; a listed lesson "
                                                     "missing from a submission scores zero (default: every "
                                                     "lesson found in each submission, as 'grade')")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="grade on a Dask cluster: 'local' (one on this machine) or a scheduler's address, "
                        'tcp://HOST:8786 (needs pip install "photonlab[dask]")')
    p.add_argument("--seed", type=_seed, default=None,
                   help="base seed (default: a fresh secret one, printed, so that --seed N regrades exactly)")
    p.add_argument("--jobs", type=_positive, default=None,
                   help="sandboxed tests at once per task (default: CPUs here; 1 per worker with --scheduler)")
    p.set_defaults(func=_cmd_grade_class)


def _positive(text):
    from ..cli import _positive_int

    return _positive_int(text)


def _seed(text):
    """A seed: an integer from 0 to 2**63 - 1."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer seed") from None
    if not 0 <= value < 2**63:
        raise argparse.ArgumentTypeError(f"the seed must be from 0 to 2**63 - 1, not {text}")
    return value


def _progress(text, end="\n"):
    """A progress line on stderr (the table and the report go to stdout)."""
    import sys

    print(text, end=end, file=sys.stderr, flush=True)


def fresh_seed():
    """A secret seed for one grading run: nobody can precompute its test inputs."""
    import secrets

    return secrets.randbits(48)


def _prepare(quiet=False):
    """Check the installed grader and say how it isolates students; return (integrity, sandbox) lines."""
    import sys

    from . import sandbox
    from .integrity import check_not_writable, verify

    import os

    integrity = verify()
    if os.geteuid() == 0:
        check_not_writable(sandbox.sandbox_uid(0))
    sandbox.preflight()
    line = sandbox.describe()
    if not quiet:
        print(f"grader: {integrity}; {line}", file=sys.stderr)
    return integrity, line


def find_exercise(lesson, file=None):
    """The exercise file ``check`` grades: ``file``, or the lesson's ``exercise.py`` nearby."""
    from pathlib import Path

    from ..errors import OptionError
    from .catalog import lessons_dir

    if file:
        path = Path(file)
        if path.is_dir():
            path = path / "exercise.py"
        if not path.is_file():
            raise OptionError(f"no such file: {path}")
        if path.suffix != ".py":
            raise OptionError(f"{path} is not a Python file")
        return path
    cwd = Path.cwd()
    candidates = [cwd / "lessons" / lesson.folder / "exercise.py", cwd / lesson.folder / "exercise.py"]
    if cwd.name == lesson.folder:
        candidates.insert(0, cwd / "exercise.py")
    if cwd.parent.name == "lessons" or (cwd / "exercise.py").is_file():
        candidates.append(cwd.parent / lesson.folder / "exercise.py")
    if lessons_dir():
        candidates.append(lessons_dir() / lesson.folder / "exercise.py")
    for c in candidates:
        if c.is_file():
            return c
    raise OptionError(f"cannot find {lesson.folder}/exercise.py from {cwd}; run from the folder that holds "
                      "lessons/, or give the file: photonlab check "
                      f"{lesson.short} path/to/exercise.py")


def _cmd_check(args):
    from .catalog import find_lesson
    from .report import format_check
    from .runner import run_lesson

    lesson = find_lesson(args.lesson)
    path = find_exercise(lesson, args.file)
    _prepare(quiet=True)
    seed = fresh_seed() if args.seed is None else args.seed
    _progress(f"grading {lesson.folder} ({path}) ...")
    result = run_lesson(lesson, path, seed=seed, jobs=args.jobs)
    print(format_check(result, verbose=args.verbose))
    print(f"  seed {seed} (photonlab check {lesson.short} --seed {seed} repeats this run)")
    return 0 if result.passed else 1


def _extra_suites(directory):
    from pathlib import Path

    from ..errors import OptionError
    from .catalog import find_lesson
    from .runner import load_suite

    folder = Path(directory)
    if not folder.is_dir():
        raise OptionError(f"--hidden-tests: no such folder {folder}")
    suites = {}
    for path in sorted(folder.glob("*.py")):
        try:
            suite = load_suite(str(path.resolve()))
        except Exception as exc:  # noqa: BLE001 - the instructor's file: say which and why
            raise OptionError(f"--hidden-tests: {path} failed to load ({type(exc).__name__}: {exc})") from None
        lesson = find_lesson(suite.lesson)
        for t in suite.tests:
            if t.judge_fn is None:
                raise OptionError(f"--hidden-tests: test {t.name!r} of {path} has no judge")
        suites.setdefault(lesson.folder, []).append(suite)
    if not suites:
        raise OptionError(f"--hidden-tests: {folder} holds no .py file with tests")
    return suites


def _cmd_grade(args):
    import json
    import time
    from pathlib import Path

    from ..errors import OptionError
    from .catalog import LESSONS, find_lesson
    from .report import format_table, gradescope
    from .classroom import find_in_submission, not_submitted
    from .runner import run_lesson

    t0 = time.perf_counter()
    if args.reference == bool(args.submission):
        raise OptionError("give a submission folder, or --reference to grade the reference implementations")
    chosen = [find_lesson(x) for x in args.lessons.split(",") if x.strip()] if args.lessons else None
    extra = _extra_suites(args.hidden_tests) if args.hidden_tests else {}
    root = None
    if args.submission:
        root = Path(args.submission)
        if not root.is_dir():
            raise OptionError(f"no such folder: {root}")
    out = None
    if args.results:
        from ..io import check_output

        out = Path(check_output(args.results, "--results", {".json": "Gradescope's results.json"}))
    integrity, isolation = _prepare()
    seed = fresh_seed() if args.seed is None else args.seed
    # What the children must not see: where the grades go, the instructor's hidden tests.
    masks = [str(p.resolve()) for p in (out.parent if out else None,
                                        Path(args.hidden_tests) if args.hidden_tests else None) if p]
    results = []
    for lesson in (chosen or LESSONS):
        path = lesson.solution if args.reference else find_in_submission(root, lesson)
        if path is None:
            if chosen:
                results.append(not_submitted(lesson, extra.get(lesson.folder, ())))
            continue
        _progress(f"grading {lesson.folder} ...", end="")
        result = run_lesson(lesson, path, hidden=True, extra_suites=extra.get(lesson.folder, ()),
                            seed=seed, jobs=args.jobs, masks=masks)
        _progress(f" {result.score:g}/{result.max_score:g} ({result.elapsed:.1f} s)")
        results.append(result)
    if not results:
        names = ", ".join(l.folder for l in LESSONS)
        raise OptionError(f"no lesson found in {root}; expected folders such as {names}, each with exercise.py")
    elapsed = time.perf_counter() - t0
    print(format_table(results))
    print(f"seed {seed} (photonlab grade ... --seed {seed} regrades exactly)")
    if out:
        extra_data = {"seed": seed, "grader": integrity, "sandbox": isolation}
        from ..io import atomic_write

        # Last, and atomically: every child has been stopped and reaped by now.
        with atomic_write(out) as tmp:
            tmp.write_text(json.dumps(gradescope(results, elapsed, extra_data=extra_data), indent=1))
        print(f"wrote {out}")
    full = all(r.passed for r in results)
    if args.reference:
        print("the reference implementations get full marks" if full else
              "the reference implementations do NOT get full marks: the grader or its data is broken")
    # As `check`: 0 when every test passed, 1 when some failed (2: bad input, an error).
    return 0 if full else 1


def _cmd_grade_class(args):
    from pathlib import Path

    from ..errors import OptionError
    from ..io import check_output
    from .catalog import LESSONS, find_lesson
    from .classroom import grade_class, write_gradebook, write_results

    root = Path(args.submissions)
    if not root.is_dir():
        raise OptionError(f"no such folder: {root}")
    chosen = [find_lesson(x) for x in args.lessons.split(",") if x.strip()] if args.lessons else None
    book = Path(check_output(args.gradebook, "--gradebook", {".csv": "the gradebook (CSV)"}))
    results_dir = Path(args.results_dir) if args.results_dir else None
    if results_dir is not None:
        if results_dir.exists() and (not results_dir.is_dir() or any(results_dir.iterdir())):
            raise OptionError(f"--results-dir {results_dir}: exists and is not an empty folder; give a new "
                              "folder, so no earlier results.json is overwritten")
    if args.scheduler:
        from ..cluster import check_scheduler

        check_scheduler(args.scheduler)
    integrity, isolation = _prepare()
    seed = fresh_seed() if args.seed is None else args.seed
    # What the children must not see: the gradebook, the results, the other students' folders.
    masks = [str(p.resolve()) for p in (book.parent, results_dir, root) if p]

    def done(task):
        student, folder, result, error = task
        _progress(f"{student} {folder}: " + (error or f"{result.score:g}/{result.max_score:g}"))

    grades = grade_class(root, chosen, seed=seed, jobs=args.jobs, masks=masks, scheduler=args.scheduler,
                         done=done)
    if not grades:
        raise OptionError(f"{root} holds no student folder")
    lessons = [l.folder for l in (chosen or LESSONS)
               if chosen or any(r.lesson == l.folder for g in grades for r in g.results)]
    write_gradebook(book, grades, lessons)
    if results_dir is not None:
        write_results(results_dir, grades, seed, {"grader": integrity, "sandbox": isolation})
    for g in grades:
        print(f"{g.student}: {g.total:g}/{g.max_score:g}")
    print(f"seed {seed} (photonlab grade-class ... --seed {seed} regrades exactly)")
    print(f"wrote {book}" + (f" and {results_dir}/STUDENT/results.json" if results_dir else ""))
    return 0
