"""The stub lessons of tests/lesson_stubs.py are what an untouched lessons/ is to the grader,
whatever the working tree's lessons/ holds: the grading tests can use them instead."""

import importlib.util
import inspect

import pytest

from lesson_stubs import write_stub_lessons
from photonlab.grading.catalog import LESSONS
from photonlab.grading.runner import run_lesson


@pytest.fixture(scope="module")
def stubs(tmp_path_factory):
    return write_stub_lessons(tmp_path_factory.mktemp("lessons"))


@pytest.mark.parametrize("lesson", LESSONS, ids=lambda l: l.folder)
def test_stub_has_the_reference_signatures_and_raises(stubs, lesson):
    path = stubs / lesson.folder / "exercise.py"
    spec = importlib.util.spec_from_file_location(f"stub_{lesson.folder}", path)
    stub = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(stub)
    spec = importlib.util.spec_from_file_location(f"ref_{lesson.folder}", lesson.solution)
    ref = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(ref)
    for name in lesson.functions:
        assert inspect.signature(getattr(stub, name)) == inspect.signature(getattr(ref, name))
        with pytest.raises(NotImplementedError):
            getattr(stub, name)(*[None] * len(inspect.signature(getattr(stub, name)).parameters))


def test_stub_lessons_grade_to_zero(stubs):
    for lesson in LESSONS:
        result = run_lesson(lesson, stubs / lesson.folder / "exercise.py", hidden=True, sandbox=False)
        assert result.score == 0 and result.max_score > 0
        assert all("not implemented yet" in o.feedback for o in result.outcomes)
