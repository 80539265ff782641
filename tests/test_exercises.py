"""The exercise stubs and the READMEs' "Slides and code" blocks are generated from the stage
registry and the references (photonlab.grading.exercises); what is committed is what the
command generates, and every generated stub is what an untouched lesson must be."""

import importlib.util
import inspect
import shutil
from pathlib import Path

import pytest

from photonlab.grading import exercises
from photonlab.grading.catalog import LESSONS, find_lesson
from photonlab.stages import registry

ROOT = Path(__file__).resolve().parents[1]
LESSONS_DIR = ROOT / "lessons"


def _report(differ):
    return "\n".join(f"{path}\n{diff}" for path, diff in differ)


def test_committed_stubs_are_the_generated_ones():
    differ = exercises.differences(exercises.stub_targets(LESSONS, LESSONS_DIR))
    assert not differ, ("regenerate with `python -m photonlab.grading.exercises --write`:\n" + _report(differ))


def test_committed_readme_blocks_are_the_generated_ones():
    differ = exercises.differences(exercises.readme_targets(LESSONS, LESSONS_DIR))
    assert not differ, ("regenerate with `python -m photonlab.grading.exercises --readme --write`:\n"
                        + _report(differ))


@pytest.fixture(scope="module")
def generated(tmp_path_factory):
    """Every lesson's generated stub, imported from a folder of its own (lesson 10 finds its
    earlier lessons beside it)."""
    root = tmp_path_factory.mktemp("lessons")
    for path, text in exercises.stub_targets(LESSONS, root):
        path.parent.mkdir()
        path.write_text(text, encoding="utf-8")
    modules = {}
    for lesson in LESSONS:
        spec = importlib.util.spec_from_file_location(f"generated_{lesson.folder}",
                                                      root / lesson.folder / "exercise.py")
        modules[lesson.folder] = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(modules[lesson.folder])
    return modules


@pytest.mark.parametrize("lesson", LESSONS, ids=lambda l: l.folder)
def test_generated_stub_defines_the_stages_with_the_reference_signatures_and_hints(generated, lesson):
    stub = generated[lesson.folder]
    records = exercises.stages_of(lesson)
    assert records, lesson.folder
    # The grader loads the functions catalog.LESSONS lists: the registry's, in its order.
    assert tuple(r.function for r in records) == lesson.functions
    defined = {name for name, value in vars(stub).items()
               if inspect.isfunction(value) and not name.startswith("_")}
    assert defined == set(lesson.functions)
    for record in records:
        fn, reference = getattr(stub, record.function), record.load()
        assert inspect.signature(fn) == inspect.signature(reference), record.name
        assert inspect.getdoc(fn) == inspect.getdoc(reference), record.name
        with pytest.raises(NotImplementedError) as raised:
            fn(*[None] * len(inspect.signature(fn).parameters))
        assert str(raised.value) == record.hint


def test_every_lesson_stage_has_a_stub():
    taught = {r.name for r in registry.STAGES.values() if r.lesson}
    stubbed = {r.name for lesson in LESSONS for r in exercises.stages_of(lesson)}
    assert taught == stubbed


def test_readme_block_links_each_stage_to_its_reference_module():
    for lesson in LESSONS:
        block = exercises.lesson_block(lesson)
        for record in exercises.stages_of(lesson):
            link = f"(../../{record.module.replace('.', '/')}.py)"
            assert link in block and ", ".join(record.slides) in block
            assert (LESSONS_DIR / lesson.folder / link[1:-1]).resolve().is_file(), link
    index = exercises.index_block()
    assert all(f"`{name}`" in index for name in registry.STAGES)


def test_signature_source_writes_inf_as_numpy():
    def f(a, k=50, max_radius=float("inf"), filter="none", *, low=-float("inf")):
        pass

    assert exercises.signature_source(f) == '(a, k=50, max_radius=np.inf, filter="none", *, low=-np.inf)'


def test_block_marks_must_be_once_and_in_order():
    block = f"{exercises.BEGIN}\nnew\n{exercises.END}"
    assert exercises.with_block("text\n", block) == f"text\n\n{block}\n"
    assert exercises.with_block(f"a\n{exercises.BEGIN}\nold\n{exercises.END}\nb\n", block) == f"a\n{block}\nb\n"
    with pytest.raises(ValueError, match="once each"):
        exercises.with_block(f"{exercises.END}\n{exercises.BEGIN}\n", block)


def test_command_checks_and_writes_only_the_stubs_that_differ(tmp_path, capsys):
    for lesson in LESSONS:
        (tmp_path / lesson.folder).mkdir()
        for name in ("exercise.py", "README.md"):
            shutil.copy(LESSONS_DIR / lesson.folder / name, tmp_path / lesson.folder / name)
    shutil.copy(LESSONS_DIR / "README.md", tmp_path / "README.md")
    edited = tmp_path / "03_roulette" / "exercise.py"
    edited.write_text(edited.read_text().replace("Parameters", "Params", 1))
    readme = tmp_path / "03_roulette" / "README.md"
    readme_before = readme.read_text()
    untouched = {p: p.stat().st_mtime_ns for p in tmp_path.rglob("*") if p.is_file() and p != edited}

    args = ["--lessons-dir", str(tmp_path)]
    assert exercises.main(["--check", *args]) == 1
    out = capsys.readouterr().out
    assert "03_roulette/exercise.py differs" in out and "-    Params" in out and "+    Parameters" in out
    assert "01_emission" not in out
    assert exercises.main(["--check", "--readme", *args]) == 0

    assert exercises.main(["--write", *args]) == 0
    assert "wrote" in capsys.readouterr().out
    assert edited.read_text() == exercises.stub_source(find_lesson("roulette"))
    assert {p: p.stat().st_mtime_ns for p in untouched} == untouched
    assert sorted(p.name for p in edited.parent.iterdir()) == sorted(["exercise.py", "README.md"])
    assert exercises.main(["--check", "--all", *args]) == 0

    readme.write_text(readme_before.replace("## Slides and code", "## Slides"))
    assert exercises.main(["--check", "--readme", "--lesson", "3", *args]) == 1
    assert exercises.main(["--write", "--readme", "--lesson", "3", *args]) == 0
    assert readme.read_text() == readme_before


def test_command_prints_one_stub_and_rejects_unknown_lessons(capsys):
    assert exercises.main(["--lesson", "roulette"]) == 0
    assert capsys.readouterr().out == exercises.stub_source(find_lesson("roulette"))
    assert exercises.main(["--lesson", "nope"]) == 2
    assert "no lesson 'nope'" in capsys.readouterr().err
