"""The stub lessons of tests/lesson_stubs.py (the generated exercises, tests/test_exercises.py)
are what an untouched lessons/ is to the grader, whatever the working tree's lessons/ holds:
the grading tests can use them instead."""

import pytest

from lesson_stubs import write_stub_lessons
from photonlab.grading.catalog import LESSONS
from photonlab.grading.runner import run_lesson


@pytest.fixture(scope="module")
def stubs(tmp_path_factory):
    return write_stub_lessons(tmp_path_factory.mktemp("lessons"))


def test_stub_lessons_grade_to_zero(stubs):
    for lesson in LESSONS:
        result = run_lesson(lesson, stubs / lesson.folder / "exercise.py", hidden=True, sandbox=False)
        assert result.score == 0 and result.max_score > 0
        assert all("not implemented yet" in o.feedback for o in result.outcomes)
