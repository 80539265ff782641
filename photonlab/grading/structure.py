"""The form of a test's results: what the reference's collect step returns.

A child's results could be made up (see :mod:`.guard` for why that is hard, not
impossible). Whatever they are, they must have the form the test asked for: the same keys,
the same kinds of dtype (boolean, integer, float), the same number of dimensions, and the
same shape wherever the reference's shape does not depend on the seed (the number of
photons asked for, say; not the number a roulette happened to keep). A replayed or
fabricated result with fewer samples, missing keys or other shapes fails the test.

It is checked only when the judge would give the points: honest code that is wrong can
change what the collect step records (fewer rays, a diagnostic key), and then the judge's
feedback, not an accusation, is what the student should read.

The reference's form is computed in the grader's process by running the test's collect step
on the reference solution at two fixed seeds, once per grader installation: it is kept in
the user's cache folder, keyed by the installed grader's checksum (:mod:`.integrity`); a
source checkout keeps it in memory only.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

#: Two seeds at which the reference's form is taken.
SEEDS = (1234567, 7654321)

_memo = {}


def _kind(arr):
    return {"b": "bool", "i": "int", "u": "int", "f": "float"}.get(arr.dtype.kind, arr.dtype.kind)


def _form(outputs):
    return {k: [_kind(np.asarray(v)), list(np.shape(v))] for k, v in outputs.items()}


def _reference_outputs(test, seed):
    import warnings

    from .catalog import find_lesson
    from .student import Student
    from .worker import _plain

    lesson = find_lesson(test.lesson)
    student = Student(lesson.solution, test.uses)
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore")
        return _plain(test.collect(student, seed))


def _cache_file():
    from .integrity import MANIFEST, PACKAGE

    manifest = PACKAGE / MANIFEST
    if not manifest.is_file():
        return None
    import hashlib

    tag = hashlib.sha256(manifest.read_bytes()).hexdigest()[:16]
    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    return base / "photonlab" / f"result-forms-{tag}.json"


def reference_form(test):
    """The reference's form of ``test``'s results: key -> [kind, shape with None where it varies]."""
    key = f"{test.suite.source}::{test.name}"
    if key in _memo:
        return _memo[key]
    path = _cache_file()
    stored = {}
    if path is not None:
        try:
            stored = json.loads(path.read_text())
        except (OSError, ValueError):
            stored = {}
        if key in stored:
            _memo[key] = stored[key]
            return stored[key]
    a, b = (_form(_reference_outputs(test, s)) for s in SEEDS)
    form = {}
    for k, (kind, shape) in a.items():
        other = b.get(k, [kind, shape])[1]
        form[k] = [kind, [x if len(other) == len(shape) and other[i] == x else None for i, x in enumerate(shape)]]
    _memo[key] = form
    if path is not None:
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            stored[key] = form
            tmp = path.with_suffix(f".{os.getpid()}.tmp")
            tmp.write_text(json.dumps(stored))
            os.replace(tmp, path)
        except OSError:
            pass
    return form


def mismatch(test, outputs):
    """A message if ``outputs`` do not have the form of the reference's, else None."""
    try:
        form = reference_form(test)
    except Exception:  # noqa: BLE001 - the reference must not fail; if it does, do not blame the student
        return None
    got = _form(outputs)
    missing = sorted(set(form) - set(got))
    extra = sorted(set(got) - set(form))
    if missing or extra:
        return (f"the results that came back have other keys than this test asked for "
                f"(missing {missing}, unexpected {extra}); were they made up? This test scores zero")
    for k, (kind, shape) in form.items():
        gkind, gshape = got[k]
        if gkind != kind or len(gshape) != len(shape) or any(s is not None and s != g for s, g in zip(shape, gshape)):
            want = "(" + ", ".join("any" if s is None else str(s) for s in shape) + ")"
            return (f"the results that came back do not have the form this test asked for ({k!r}: {gkind} of "
                    f"shape {tuple(gshape)}, where {kind} of shape {want} was asked for); were they made up? "
                    "This test scores zero")
    return None
