"""A whole class graded at once (``photonlab grade-class``): one task per (student, lesson).

Each task is exactly what ``photonlab grade`` does for one lesson of one submission
(:func:`photonlab.grading.runner.run_lesson`, hidden tests included, every test's code in
the sandbox), with the same base seed: a student's scores in the gradebook are the ones
``photonlab grade STUDENT --seed N`` gives them alone. The tasks run one after another
here, or on a Dask cluster (``scheduler``), where each worker starts the sandboxed children
on its own machine.

Whatever a submission does, only its own cells suffer: a grader error in a task becomes a
zero for that lesson with the error in the student's ``note``, and the class goes on.
"""

from __future__ import annotations

import contextlib
import csv
import json
import shutil
import tempfile
import traceback
from dataclasses import dataclass, field
from pathlib import Path


@dataclass
class StudentGrades:
    """One student's lessons: ``results`` (LessonResult, in lesson order) and what went wrong."""

    student: str
    results: list = field(default_factory=list)
    problems: list = field(default_factory=list)
    elapsed: float = 0.0

    @property
    def total(self):
        return sum(r.score for r in self.results)

    @property
    def max_score(self):
        return sum(r.max_score for r in self.results)


def student_folders(root):
    """The submission folders of a class folder, one per student, sorted by name."""
    return sorted((p for p in Path(root).iterdir() if p.is_dir() and not p.name.startswith((".", "__"))),
                  key=lambda p: p.name)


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


def zero_marks(lesson, message, note, extra=()):
    """Every test of a lesson scored zero with the same ``message`` (not submitted, or not run)."""
    from .runner import LessonResult, Outcome

    tests = list(lesson.suite().tests) + [t for s in extra for t in s.tests]
    outcomes = [Outcome(t.lesson, t.name, t.title, t.points, 0.0, False, message, t.visibility) for t in tests]
    return LessonResult(lesson.folder, "", outcomes, note=note)


def not_submitted(lesson, extra=()):
    """A lesson that is not in the submission: every test zero, saying so."""
    return zero_marks(lesson, f"{lesson.folder}/exercise.py is not in the submission", "not submitted", extra)


def class_jobs(root, lessons=None):
    """The tasks ``(student, lesson folder, exercise path or None)`` of a class.

    As ``photonlab grade``: with ``lessons`` given, a lesson missing from a submission is a
    task that scores zero ("not submitted"); without, only the lessons found are graded.
    """
    from .catalog import LESSONS

    jobs = []
    for folder in student_folders(root):
        for lesson in lessons or LESSONS:
            path = find_in_submission(folder, lesson)
            if path is not None or lessons:
                jobs.append((folder.name, lesson.folder, None if path is None else str(path)))
    return jobs


def pack_submission(path):
    """The files a cluster's worker needs to grade ``path``: exactly those the jail would get.

    Returns
    -------
    (str, dict of str to bytes)
        The exercise's path inside the submission, and every file staged for the jail
        (:func:`photonlab.grading.runner.stage_submission`: no links, capped sizes) by its
        relative path. A worker on another machine needs no shared file system.
    """
    from .runner import JAIL_SUBMISSION, stage_submission

    tmp = tempfile.mkdtemp(prefix="photonlab_pack_")
    try:
        staged = stage_submission(path, Path(tmp) / "s")
        folder = Path(staged.folder)
        files = {p.relative_to(folder).as_posix(): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}
        return staged.jail_file[len(JAIL_SUBMISSION) + 1:], files
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


@contextlib.contextmanager
def unpacked(packed):
    """A packed submission written to a private temporary folder; yields the exercise's path."""
    exercise, files = packed
    tmp = tempfile.mkdtemp(prefix="photonlab_unpack_")
    try:
        root = Path(tmp) / "submission"
        for name, data in files.items():
            target = root / name
            target.parent.mkdir(parents=True, exist_ok=True)
            target.write_bytes(data)
        yield root / exercise
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def grade_task(options, job):
    """Grade one lesson of one student (the task a worker runs); never raises.

    Parameters
    ----------
    options : dict
        ``seed``, ``jobs`` (sandboxed tests at once) and ``masks`` (host folders hidden from the
        children): the same for every task.
    job : (str, str, str or tuple or None)
        Student, lesson folder, exercise file (or its :func:`pack_submission`; None: not
        submitted).

    Returns
    -------
    (str, str, LessonResult or None, str)
        Student, lesson, the result, and the grader's error (``""`` when it ran).
    """
    from .catalog import find_lesson
    from .runner import run_lesson

    student, folder, path = job
    try:
        lesson = find_lesson(folder)
        if path is None:
            return student, folder, not_submitted(lesson), ""
        with contextlib.nullcontext(path) if isinstance(path, str) else unpacked(path) as exercise:
            result = run_lesson(lesson, exercise, hidden=True, seed=options["seed"], jobs=options["jobs"],
                                masks=options["masks"])
        return student, folder, result, ""
    except Exception as exc:  # noqa: BLE001 - one student's task must not stop the class
        last = traceback.format_exception_only(type(exc), exc)[-1].strip()
        return student, folder, None, f"{folder}: the grader failed ({last})"


def grade_class(root, lessons=None, *, seed, jobs=None, masks=(), scheduler=None, done=None):
    """Grade every student folder of ``root``; return a StudentGrades per student, by name.

    Parameters
    ----------
    root : str or Path
        The class: one submission folder per student.
    lessons : list of Lesson, optional
        The lessons graded (default: every lesson found in each submission).
    seed : int
        Base seed of every test, as ``photonlab grade --seed``.
    jobs : int, optional
        Sandboxed tests at once within a task (default: the CPUs here, 1 on a cluster,
        whose workers are one per core already).
    masks : sequence of str
    scheduler : str or distributed.Client, optional
    done : callable, optional
        Called with each task's ``(student, lesson, result, error)`` as it finishes.

    Returns
    -------
    list of StudentGrades
    """
    jobs_list = class_jobs(root, lessons)
    if scheduler is not None:
        # The workers may be other machines: each task carries its student's files.
        jobs_list = [(s, f, p if p is None else _packed_or_path(p)) for s, f, p in jobs_list]
    options = {"seed": seed, "jobs": jobs or (1 if scheduler else None), "masks": list(masks)}
    from ..cluster import run_all

    outcomes = run_all(scheduler, grade_task, options, jobs_list, done)
    grades = {f.name: StudentGrades(f.name) for f in student_folders(root)}
    for student, folder, result, error in outcomes:
        g = grades[student]
        if result is not None:
            g.results.append(result)
            g.elapsed += result.elapsed
        if error:
            g.problems.append(error)
            g.results.append(_failed(folder, error))
    for g in grades.values():
        if not g.results:
            g.problems.append("no lesson found in this folder (expected folders such as 00_setup, each with "
                              "exercise.py)")
    return list(grades.values())


def _packed_or_path(path):
    try:
        return pack_submission(path)
    except OSError:
        return path  # unreadable here: the worker's grader says why, for this task alone


def _failed(folder, error):
    """A lesson the grader could not run: every test zero, with the error as feedback."""
    from .catalog import find_lesson
    from .runner import LessonResult

    try:
        return zero_marks(find_lesson(folder), error, "grader error")
    except Exception:  # noqa: BLE001 - even the lesson is unknown: a row without its tests
        return LessonResult(folder, "", [], note="grader error")


def note(grades):
    """What happened to a student, in a few words: lessons not submitted, failed tests, errors."""
    parts = list(grades.problems)
    for r in grades.results:
        if r.note == "not submitted":
            parts.append(f"{r.lesson}: not submitted")
        elif r.note != "grader error":
            failed = [o for o in r.outcomes if not o.passed]
            if failed:
                first = " ".join(failed[0].feedback.split())[:80]
                parts.append(f"{r.lesson}: {len(failed)} of {len(r.outcomes)} tests failed ({first})")
    return "; ".join(parts)


def _points(x):
    return f"{x:g}"


def gradebook_rows(grades, lessons):
    """The gradebook's header and rows: student, total, max, one column per lesson, note."""
    header = ["student", "total", "max", *lessons, "note"]
    rows = []
    for g in grades:
        by_lesson = {r.lesson: r for r in g.results}
        rows.append([g.student, _points(g.total), _points(g.max_score),
                     *(_points(by_lesson[l].score) if l in by_lesson else "" for l in lessons), note(g)])
    return header, rows


def write_gradebook(path, grades, lessons):
    """Write the gradebook CSV atomically (readers see the old file or the whole new one)."""
    from ..files import atomic_write

    header, rows = gradebook_rows(grades, lessons)
    with atomic_write(path) as tmp, open(tmp, "w", newline="", encoding="utf-8") as f:
        writer = csv.writer(f)
        writer.writerow(header)
        writer.writerows(rows)


def write_results(folder, grades, seed, extra_data=None):
    """Each student's Gradescope results.json, as ``photonlab grade --results``, in ``folder/STUDENT/``."""
    from ..files import atomic_write
    from .report import gradescope

    written = []
    for g in grades:
        if not g.results:
            continue
        out = Path(folder) / g.student / "results.json"
        data = {"seed": seed, **(extra_data or {})}
        with atomic_write(out) as tmp:
            tmp.write_text(json.dumps(gradescope(g.results, g.elapsed, extra_data=data), indent=1))
        written.append(out)
    return written
