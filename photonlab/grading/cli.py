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
    p.add_argument("--seed", type=int, default=0, help="base seed of the tests' random numbers (default 0)")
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
    p.add_argument("--seed", type=int, default=0, help="base seed (default 0)")
    p.add_argument("--jobs", type=_positive, default=None, help="tests run at once (default: CPUs)")
    p.set_defaults(func=_cmd_grade)


def _positive(text):
    from ..cli import _positive_int

    return _positive_int(text)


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


def find_in_submission(root, lesson):
    """The lesson's exercise in a submission folder, or None."""
    candidates = [root / lesson.folder / "exercise.py", root / "lessons" / lesson.folder / "exercise.py",
                  root / f"{lesson.folder}.py"]
    if root.name == lesson.folder:
        candidates.insert(0, root / "exercise.py")
    for c in candidates:
        if c.is_file():
            return c
    return None


def _cmd_check(args):
    from .catalog import find_lesson
    from .report import format_check
    from .runner import run_lesson

    lesson = find_lesson(args.lesson)
    path = find_exercise(lesson, args.file)
    result = run_lesson(lesson, path, seed=args.seed, jobs=args.jobs)
    print(format_check(result, verbose=args.verbose))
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
    results = []
    for lesson in (chosen or LESSONS):
        path = lesson.solution if args.reference else find_in_submission(root, lesson)
        if path is None:
            if chosen:
                results.append(_not_submitted(lesson, extra.get(lesson.folder, ())))
            continue
        results.append(run_lesson(lesson, path, hidden=True, extra_suites=extra.get(lesson.folder, ()),
                                  seed=args.seed, jobs=args.jobs))
    if not results:
        names = ", ".join(l.folder for l in LESSONS)
        raise OptionError(f"no lesson found in {root}; expected folders such as {names}, each with exercise.py")
    elapsed = time.perf_counter() - t0
    print(format_table(results))
    if args.results:
        out = Path(args.results)
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(json.dumps(gradescope(results, elapsed), indent=1))
        print(f"wrote {out}")
    if args.reference:
        full = all(r.passed for r in results)
        print("the reference implementations get full marks" if full else
              "the reference implementations do NOT get full marks: the grader or its data is broken")
        return 0 if full else 1
    return 0


def _not_submitted(lesson, extra):
    from .runner import LessonResult, Outcome

    tests = list(lesson.suite().tests) + [t for s in extra for t in s.tests]
    message = f"{lesson.folder}/exercise.py is not in the submission"
    outcomes = [Outcome(t.lesson, t.name, t.title, t.points, 0.0, False, message, t.visibility) for t in tests]
    return LessonResult(lesson.folder, "", outcomes, note="not submitted")
