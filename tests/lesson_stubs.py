"""Untouched lesson exercises made from the reference, for tests that must not depend on
what a student has written in the working tree's ``lessons/``.

:func:`write_stub_lessons` writes, for every graded lesson, ``DEST/NN_name/exercise.py`` as
``python -m photonlab.grading.exercises`` generates it (the reference's signatures and
docstrings, bodies that raise ``NotImplementedError``): exactly what an untouched lesson is
to the grader.
"""

from pathlib import Path

from photonlab.grading.catalog import LESSONS
from photonlab.grading.exercises import stub_source  # noqa: F401 - imported from here by tests


def write_stub_lessons(dest):
    """Write every lesson's untouched exercise under ``dest``; return ``dest``."""
    dest = Path(dest)
    for lesson in LESSONS:
        folder = dest / lesson.folder
        folder.mkdir(parents=True, exist_ok=True)
        (folder / "exercise.py").write_text(stub_source(lesson), encoding="utf-8")
    return dest
