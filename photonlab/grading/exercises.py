"""The lessons' exercise stubs and their "Slides and code" tables, generated from the stages.

Every ``lessons/NN_name/exercise.py`` is written from the reference, never by hand: for each
stage the lesson teaches (:func:`photonlab.stages.registry.lesson_stages`, in the registry's
order) the stub has the reference function's exact signature and docstring, and a body that
raises ``NotImplementedError`` with the stage's hint. Only the lesson's header docstring
(:data:`HEADERS`) is kept here. Lesson 10 writes nothing new: its stub imports the tracing
stages of lessons 01–05 that :data:`photonlab.grading.catalog.LESSONS` lists for it from their
own folders.

Each lesson's ``README.md`` ends in a generated block (between :data:`BEGIN` and :data:`END`)
that names the slides of each of its stages and links the reference module, and
``lessons/README.md`` holds one such table of every stage.

Usage::

    python -m photonlab.grading.exercises                 # print every stub
    python -m photonlab.grading.exercises --lesson 3      # print one
    python -m photonlab.grading.exercises --check         # exit 1 if a committed stub differs
    python -m photonlab.grading.exercises --write         # regenerate lessons/*/exercise.py
    python -m photonlab.grading.exercises --readme --check    # the README blocks instead
    python -m photonlab.grading.exercises --all --check       # both
"""

from __future__ import annotations

import argparse
import difflib
import importlib
import inspect
import math
import sys
from pathlib import Path

from ..errors import OptionError
from ..stages import registry
from . import catalog

#: The header docstring of each lesson's ``exercise.py``: the only hand-written text of a stub.
HEADERS = {
    "00_setup": '''\
Lesson 00 -- setting up: rows of vectors, and random numbers from a generator.

Fill in the two functions below, then check them::

    photonlab check setup

Every function in photonlab works on whole arrays: N photons are N rows of an (N, 3)
array, never a Python loop over photons. And every function that needs randomness takes a
``numpy.random.Generator`` called ``rng`` and draws from it only, so a run can be repeated
exactly from its seed.
''',
    "01_emission": '''\
Lesson 01 -- photon emission: fill in the two lights, then ``photonlab check emission``.

You may use the frame helpers of :mod:`photonlab.stages.sampling` (``orthonormal_basis``,
``to_world``) to turn a direction about +z into one about a normal; write the sampling
itself yourself.
''',
    "02_scattering": '''\
Lesson 02 -- photon scattering: fill in the three functions, then ``photonlab check scattering``.

Convention: ``direction`` is the photon's direction of travel and ``normal`` the unit normal
on the side the photon arrives from (``direction · normal < 0``).
''',
    "03_roulette": "Lesson 03 -- Russian roulette: fill in the function, then ``photonlab check roulette``.",
    "04_brdf": '''\
Lesson 04 -- sampling a BRDF: fill in the function, then ``photonlab check brdf``.

You may use the frame helpers of :mod:`photonlab.stages.sampling` (``orthonormal_basis``,
``to_world``) and your own ``reflect`` from lesson 02.
''',
    "05_storage": '''\
Lesson 05 -- photon storage and the kd-tree: fill in both functions, then
``photonlab check storage``.''',
    "06_radiance_estimate": '''\
Lesson 06 -- the radiance estimate: fill in the function, then
``photonlab check radiance_estimate``.''',
    "07_four_terms": '''\
Lesson 07 -- rendering the four terms: fill in the two estimators, then
``photonlab check four_terms``.''',
    "08_irradiance_caching": '''\
Lesson 08 -- irradiance caching: fill in Ward's weight and the interpolation, then
``photonlab check irradiance_caching``.''',
    "09_ambient_occlusion": '''\
Lesson 09 -- ambient occlusion: fill in the function, then
``photonlab check ambient_occlusion``.''',
    "10_two_passes": '''\
Lesson 10 -- the two passes together: nothing new to write here.

This file collects your stages of lessons 01–05 from their folders beside this one, so that
``photonlab check two_passes`` traces the Box with all of them together and renders it.
Fill them in there (``../01_emission/exercise.py``, ...), not here.
''',
    "11_progressive": '''\
Lesson 11 -- progressive photon mapping: fill in the update and the estimate, then
``photonlab check progressive``.

Every visible point keeps a radius R, a photon count N and a flux τ (already weighted by
the BRDF ρ/π). After each pass of photons, M of them landed within R, bringing flux Φ_M:
the update keeps a fraction α of them and shrinks the disk. Render with your functions::

    photonlab render box --method sppm --iterations 16 --use exercise.py
''',
}

#: Module constants a stub repeats from the reference module, so that a student's function can
#: use them: ``{lesson folder: (module, names)}``. Their values are read from the module.
CONSTANTS = {"03_roulette": ("photonlab.stages.roulette", ("ABSORB", "REFLECT", "TRANSMIT"))}

#: The lessons whose stub collects the stages of earlier lessons instead of defining them.
BUNDLES = ("10_two_passes",)

#: How a bundle's stub imports an earlier lesson's ``exercise.py``.
_BUNDLE_LOADER = '''\
import importlib.util
from pathlib import Path

_HERE = Path(__file__).resolve().parent


def _lesson(folder):
    """Import ``../folder/exercise.py`` (your earlier lesson) as a module."""
    path = _HERE.parent / folder / "exercise.py"
    if not path.is_file():
        raise ImportError(f"lesson 10 uses your earlier lessons, but there is no {folder}/exercise.py beside "
                          f"{_HERE.name}/")
    spec = importlib.util.spec_from_file_location(f"lesson10_{folder}", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module
'''

#: The marks around the generated block of a README.
BEGIN, END = "<!-- stages:begin -->", "<!-- stages:end -->"

_REGENERATE = "python -m photonlab.grading.exercises --readme --write"


# ------------------------------------------------------------------------------ the stubs

def stages_of(lesson):
    """The stage records a lesson's stub has, in the order it teaches them.

    A lesson that teaches stages has its own records (:func:`registry.lesson_stages`); a
    bundle (lesson 10) has those of the functions :data:`catalog.LESSONS` lists for it.

    Raises
    ------
    ValueError
        If one of a bundle's functions has no stage record.
    """
    own = registry.lesson_stages(lesson.folder)
    if own:
        return own
    records = tuple(registry.by_function(name) for name in lesson.functions)
    missing = [name for name, r in zip(lesson.functions, records) if r is None]
    if missing:
        raise ValueError(f"{lesson.folder} lists {', '.join(missing)} in catalog.LESSONS, but no stage record "
                         "of photonlab/stages/registry.py has that function")
    return records


class _Literal:
    """A default value shown as the source text that makes it (``np.inf``, not ``inf``)."""

    def __init__(self, text):
        self.text = text

    def __repr__(self):
        return self.text


def _default_source(value):
    if isinstance(value, float) and math.isinf(value):
        return "np.inf" if value > 0 else "-np.inf"
    if isinstance(value, float) and math.isnan(value):
        return "np.nan"
    text = f'"{value}"' if isinstance(value, str) and _string_literal(value) == f'"{value}"' else repr(value)
    try:
        same = eval(text, {"__builtins__": {}})  # noqa: S307 - a repr of the reference's own default
    except Exception:  # noqa: BLE001
        same = object()
    if not (same == value or same is value):
        raise ValueError(f"the default {text} cannot be written into a stub; give the reference a literal default")
    return text


def signature_source(fn):
    """``(a, b, k=50, max_radius=np.inf)``: ``fn``'s signature as source text."""
    sig = inspect.signature(fn)
    params = [p.replace(default=_Literal(_default_source(p.default))) if p.default is not p.empty else p
              for p in sig.parameters.values()]
    return str(sig.replace(parameters=params, return_annotation=inspect.Signature.empty))


def _string_literal(text):
    return f'"{text}"' if '"' not in text and "\\" not in text and "\n" not in text else repr(text)


def _docstring_source(doc, indent="    "):
    """``doc`` as a triple-quoted literal, its lines after the first indented by ``indent``."""
    if '"""' in doc:
        raise ValueError('a reference docstring contains """; use \'\'\' inside it')
    prefix = "r" if "\\" in doc else ""
    lines = doc.split("\n")
    if len(lines) == 1:
        return f'{indent}{prefix}"""{doc}"""'
    body = [lines[0]] + [indent + line if line.strip() else "" for line in lines[1:]]
    return f'{indent}{prefix}"""' + "\n".join(body) + f'\n{indent}"""'


def function_source(record):
    """The stub of one stage: the reference's signature and docstring, raising its hint."""
    fn = record.load()
    doc = inspect.getdoc(fn)
    if not doc:
        raise ValueError(f"{record.reference} has no docstring; the exercise stub is made from it")
    return "\n".join([f"def {record.function}{signature_source(fn)}:", _docstring_source(doc),
                      f"    raise NotImplementedError({_string_literal(record.hint)})"])


def _header_source(lesson):
    try:
        header = HEADERS[lesson.folder]
    except KeyError:
        raise ValueError(f"no header for lesson {lesson.folder}: add its text to HEADERS in "
                         f"{Path(__file__).name}") from None
    return f'"""{header}"""'


def stub_source(lesson):
    """The text of ``lesson``'s untouched ``exercise.py`` (a :class:`catalog.Lesson`)."""
    parts = [_header_source(lesson), ""]
    records = stages_of(lesson)
    if lesson.folder in BUNDLES:
        parts += [_BUNDLE_LOADER, ""]
        folders = list(dict.fromkeys(r.lesson for r in records))
        alias = {folder: "_" + folder.split("_", 1)[1] for folder in folders}
        parts += [f'{alias[folder]} = _lesson("{folder}")' for folder in folders] + [""]
        parts += [f"{r.function} = {alias[r.lesson]}.{r.function}" for r in records]
        return "\n".join(parts) + "\n"
    parts.append("import numpy as np")
    if lesson.folder in CONSTANTS:
        module, names = CONSTANTS[lesson.folder]
        values = [repr(getattr(importlib.import_module(module), name)) for name in names]
        parts += ["", f"{', '.join(names)} = {', '.join(values)}"]
    for record in records:
        parts += ["", "", function_source(record)]
    return "\n".join(parts) + "\n"


# ------------------------------------------------------------------ the READMEs' tables

def _module_path(record):
    return record.module.replace(".", "/") + ".py"


def _link(record, up):
    path = _module_path(record)
    return f"[{path}]({up}{path})"


def _name(record):
    return f"`{record.name}`" if record.name == record.function else f"`{record.name}` (`{record.function}`)"


def lesson_block(lesson):
    """The generated "Slides and code" block of ``lesson``'s README (markers included)."""
    records = stages_of(lesson)
    bundle = lesson.folder in BUNDLES
    lines = [BEGIN, "## Slides and code", "",
             f"<!-- generated from photonlab/stages/registry.py by `{_REGENERATE}` -->", ""]
    if bundle:
        lines += ["The stages this lesson runs together, each written in its own lesson:", "",
                  "| stage | lesson | the slides | reference |", "| --- | --- | --- | --- |"]
        lines += [f"| {_name(r)} | [{r.lesson}](../{r.lesson}/) | {', '.join(r.slides)} | {_link(r, '../../')} |"
                  for r in records]
    else:
        lines += ["| stage | the slides | reference |", "| --- | --- | --- |"]
        lines += [f"| {_name(r)} | {', '.join(r.slides)} | {_link(r, '../../')} |" for r in records]
    return "\n".join(lines + [END])


def index_block():
    """The generated table of every stage for ``lessons/README.md`` (markers included)."""
    lines = [BEGIN, "## Every stage: slides and code", "",
             f"<!-- generated from photonlab/stages/registry.py by `{_REGENERATE}` -->", "",
             "| stage | pass | lesson | the slides | reference |", "| --- | --- | --- | --- | --- |"]
    for r in registry.STAGES.values():
        taught = f"[{r.lesson}]({r.lesson}/)" if r.lesson else "—"
        lines.append(f"| {_name(r)} | {r.pass_} | {taught} | {', '.join(r.slides)} | {_link(r, '../')} |")
    return "\n".join(lines + [END])


def with_block(text, block):
    """``text`` with its block between :data:`BEGIN` and :data:`END` replaced by ``block``
    (appended at the end if it has none).

    Raises
    ------
    ValueError
        If the marks are there but not once each and in order.
    """
    begin, end = text.count(BEGIN), text.count(END)
    if begin == end == 0:
        return text.rstrip("\n") + "\n\n" + block + "\n"
    if begin != 1 or end != 1 or text.index(BEGIN) > text.index(END):
        raise ValueError(f"the marks {BEGIN} and {END} must appear once each, in that order")
    head, rest = text.split(BEGIN, 1)
    return head + block + rest.split(END, 1)[1]


# ------------------------------------------------------------------------------ the files

def stub_targets(lessons, root):
    """``[(path, generated text)]`` of the lessons' ``exercise.py`` under ``root``."""
    return [(root / lesson.folder / "exercise.py", stub_source(lesson)) for lesson in lessons]


def readme_targets(lessons, root, index=True):
    """``[(path, generated text)]`` of the lessons' READMEs (and the index) under ``root``.

    Raises
    ------
    FileNotFoundError
        If a README is missing: the block goes into an existing README.
    """
    out = []
    for path, block in ([(root / l.folder / "README.md", lesson_block(l)) for l in lessons]
                        + ([(root / "README.md", index_block())] if index else [])):
        if not path.is_file():
            raise FileNotFoundError(f"{path} does not exist: write the README first, then add its block")
        out.append((path, with_block(path.read_text(encoding="utf-8"), block)))
    return out


def differences(targets, max_lines=40):
    """``[(path, short unified diff)]`` of the targets whose file differs from the text."""
    out = []
    for path, text in targets:
        old = path.read_text(encoding="utf-8") if path.is_file() else ""
        if old != text:
            diff = list(difflib.unified_diff(old.splitlines(), text.splitlines(), f"{path} (committed)",
                                             f"{path} (generated)", n=1, lineterm=""))
            if len(diff) > max_lines:
                diff = diff[:max_lines] + [f"... ({len(diff) - max_lines} more lines)"]
            out.append((path, "\n".join(diff)))
    return out


def write_atomically(path, text):
    """Replace ``path`` by ``text`` in one step (:func:`photonlab.io.atomic_write`)."""
    from ..io import atomic_write

    with atomic_write(path) as tmp:
        tmp.write_text(text, encoding="utf-8", newline="\n")


def main(argv=None):
    """The command line; returns the exit status (0 ok, 1 files differ, 2 bad input)."""
    parser = argparse.ArgumentParser(prog="python -m photonlab.grading.exercises",
                                     description="Generate the lessons' exercise stubs (and their READMEs' "
                                                 "'Slides and code' blocks) from the stage registry.")
    mode = parser.add_mutually_exclusive_group()
    mode.add_argument("--check", action="store_true",
                      help="exit 1 and show the files that differ from what would be generated")
    mode.add_argument("--write", action="store_true", help="regenerate the files that differ")
    what = parser.add_mutually_exclusive_group()
    what.add_argument("--readme", action="store_true",
                      help="the README blocks (lessons/*/README.md and lessons/README.md) instead of the stubs")
    what.add_argument("--all", action="store_true", help="the stubs and the README blocks")
    parser.add_argument("--lesson", metavar="N", help="one lesson (number, folder or short name)")
    parser.add_argument("--lessons-dir", metavar="DIR", type=Path,
                        help="the lessons/ folder (default: the source checkout's)")
    args = parser.parse_args(argv)

    try:
        lessons = (catalog.find_lesson(args.lesson),) if args.lesson else catalog.LESSONS
    except OptionError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    stubs, readmes = not args.readme, args.readme or args.all
    if not (args.check or args.write):
        titled = len(lessons) > 1 or readmes
        for lesson in lessons:
            if stubs:
                print((f"# ---- {lesson.folder}/exercise.py\n" if titled else "") + stub_source(lesson), end="")
            if readmes:
                print(f"# ---- {lesson.folder}/README.md\n{lesson_block(lesson)}")
        if readmes and not args.lesson:
            print(f"# ---- README.md\n{index_block()}")
        return 0

    root = args.lessons_dir or catalog.lessons_dir()
    if root is None or not Path(root).is_dir():
        print("error: no lessons/ folder: run from a source checkout, or pass --lessons-dir", file=sys.stderr)
        return 2
    root = Path(root)
    try:
        targets = (stub_targets(lessons, root) if stubs else []) + \
                  (readme_targets(lessons, root, index=not args.lesson) if readmes else [])
    except (FileNotFoundError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    differ = differences(targets)
    if args.check:
        for path, diff in differ:
            print(f"{path} differs from what is generated\n{diff}")
        if differ:
            regenerate = " ".join(["python -m photonlab.grading.exercises --write"]
                                  + (["--all"] if args.all else ["--readme"] if args.readme else []))
            print(f"{len(differ)} of {len(targets)} files differ; regenerate them with `{regenerate}`")
            return 1
        print(f"{len(targets)} files up to date")
        return 0
    for path, _ in differ:
        write_atomically(path, dict(targets)[path])
        print(f"wrote {path}")
    print(f"{len(differ)} of {len(targets)} files rewritten")
    return 0


if __name__ == "__main__":
    sys.exit(main())
