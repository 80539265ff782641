"""Untouched lesson exercises made from the reference, for tests that must not depend on
what a student has written in the working tree's ``lessons/``.

:func:`write_stub_lessons` writes, for every graded lesson, ``DEST/NN_name/exercise.py``
whose functions have the reference's signature and docstring and raise
``NotImplementedError``, exactly what an untouched lesson is to the grader.
"""

import importlib.util
import inspect
from pathlib import Path

from photonlab.grading.catalog import LESSONS


def stub_source(lesson):
    """The text of an untouched ``exercise.py`` for ``lesson``."""
    spec = importlib.util.spec_from_file_location(f"ref_{lesson.folder}", lesson.solution)
    ref = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(ref)
    parts = [f'"""Lesson {lesson.folder}, untouched (made by tests/lesson_stubs.py)."""', "",
             "import numpy as np  # noqa: F401", "from numpy import inf, pi  # noqa: F401", ""]
    for name in lesson.functions:
        fn = getattr(ref, name)
        doc = (inspect.getdoc(fn) or "").replace('"""', "'''")
        parts += ["", f"def {name}{inspect.signature(fn)}:", f'    """{doc}\n    """',
                  f'    raise NotImplementedError("{name}: not implemented yet")', ""]
    return "\n".join(parts)


def write_stub_lessons(dest):
    """Write every lesson's untouched exercise under ``dest``; return ``dest``."""
    dest = Path(dest)
    for lesson in LESSONS:
        folder = dest / lesson.folder
        folder.mkdir(parents=True, exist_ok=True)
        (folder / "exercise.py").write_text(stub_source(lesson), encoding="utf-8")
    return dest
