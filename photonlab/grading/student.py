"""Loading a student's exercise file and checking every value its functions return.

Every exercise function is a stage of the registry (:mod:`photonlab.stages.registry`) and is
wrapped exactly as the pipeline wraps a replacement (:class:`photonlab.pipeline.Checked`), so
the student gets the same messages from ``photonlab check`` as from ``--use``.
"""

from __future__ import annotations

import importlib.util
import itertools
import sys
import traceback
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import StageError
from ..pipeline import Checked, check_signature
from ..stages.registry import STAGES


class StudentError(Exception):
    """The student's file or function cannot be graded; the message says why."""


#: Exercise function name -> stage name: every function of every lesson is a stage of the
#: registry, checked by the pipeline's own checks.
STAGE_OF = {record.function: name for name, record in STAGES.items()}


_counter = itertools.count()


class _NoWatch:
    """What a student's call tells when nobody watches (the grader's own process)."""

    def enter(self):
        pass

    def leave(self):
        pass


#: Told when a student's function starts and ends; the sandboxed worker's guard
#: (:mod:`.guard`) replaces it to watch what the student's code calls.
WATCH = _NoWatch()


def callables(module):
    """The public names of ``module`` that can be called: functions, partials, callable objects."""
    import types

    return sorted(k for k, v in vars(module).items()
                  if not k.startswith("_") and callable(v) and not isinstance(v, (type, types.ModuleType)))


def load_module(path):
    """Import the student's file as a fresh module; raise StudentError if that fails.

    The file's folder goes first on ``sys.path`` so that it can import helper files of its
    own. The message of a failed import names the line, not a traceback.
    """
    path = Path(path).resolve()
    if not path.is_file():
        raise StudentError(f"no such file: {path}")
    folder = str(path.parent)
    if folder not in sys.path:
        sys.path.insert(0, folder)
    name = f"photonlab_student_{path.stem}_{next(_counter)}"
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    try:
        spec.loader.exec_module(module)
    except SyntaxError as exc:
        raise StudentError(f"{path.name} has a syntax error at line {exc.lineno}: {exc.msg}") from None
    except BaseException as exc:  # noqa: BLE001 - SystemExit too: the file is the student's
        if isinstance(exc, KeyboardInterrupt):
            raise
        raise StudentError(f"importing {path.name} failed with {type(exc).__name__}: {exc}"
                           f"{where(exc, path)}") from None
    return module


def where(exc, path):
    """`` (exercise.py, line 12: `code`)`` for the innermost frame of ``exc`` in ``path``."""
    path = str(Path(path).resolve())
    found = None
    while exc is not None:
        for frame in traceback.extract_tb(exc.__traceback__):
            try:
                same = str(Path(frame.filename).resolve()) == path
            except (OSError, ValueError):
                same = False
            if same:
                found = frame
        exc = exc.__cause__ or exc.__context__
    if found is None:
        return ""
    code = f": `{found.line.strip()}`" if found.line else ""
    return f" ({Path(path).name}, line {found.lineno}{code})"


def _copy(arg):
    # A student who modifies an input in place must not change what the next call sees.
    return arg.copy() if isinstance(arg, np.ndarray) else arg


class _Missing:
    def __init__(self, name, path):
        self.name, self.path = name, path

    def __call__(self, *args):
        raise StudentError(f"{Path(self.path).name} has no function {self.name!r}; keep the "
                           f"exercise's function names (defined: {self.defined})")


class _Wrapped:
    """A student's function: arguments copied, outputs checked, errors located."""

    def __init__(self, name, fn, path):
        self.name, self.fn, self.path = name, fn, path
        self.stage = STAGE_OF[name]
        self.checked = Checked(self.stage, fn)

    def __call__(self, *args):
        # Checked copies the arguments, so an input the student writes into stays the grader's.
        WATCH.enter()
        try:
            return self.checked(*args)
        except StageError as exc:
            located = "" if "not implemented yet" in str(exc) else where(exc, self.path)
            raise StageError(f"{exc}{located}") from None
        except RecursionError:
            raise StageError(f"{self.name} recursed too deeply (RecursionError)"
                             f"{where(sys.exc_info()[1], self.path)}") from None
        finally:
            WATCH.leave()


class Student:
    """The student's exercise functions, as attributes, each wrapped by :class:`_Wrapped`.

    Parameters
    ----------
    path : str or Path
        The student's ``exercise.py``.
    names : iterable of str
        The function names to take from it.
    module : module, optional
        An already-imported module (in-process grading); imported from ``path`` otherwise.
    """

    def __init__(self, path, names, module=None):
        self.path = str(path)
        self.module = module if module is not None else load_module(path)
        defined = ", ".join(callables(self.module)) or "none"
        self.problems = {}
        for name in names:
            fn = getattr(self.module, name, None)
            if not callable(fn):
                missing = _Missing(name, path)
                missing.defined = defined
                setattr(self, name, missing)
                continue
            problem = None
            try:
                check_signature(STAGE_OF[name], fn)
            except StageError as exc:
                problem = str(exc)
            if problem:
                self.problems[name] = problem
                setattr(self, name, _BadSignature(problem))
            else:
                setattr(self, name, _Wrapped(name, fn, path))


    def call_raw(self, name, *args):
        """Call the student's ``name`` without checking its outputs, for a diagnosis.

        Returns
        -------
        tuple of ndarray of float
            Each output as a float array (NaN and wrong shapes left as they are).

        Raises
        ------
        StageError
            If the function raises or returns something that is not numeric.
        """
        fn = getattr(self.module, name, None)
        if not callable(fn):
            raise StudentError(f"{Path(self.path).name} has no function {name!r}")
        try:
            result = fn(*(_copy(a) for a in args))
            values = result if isinstance(result, (tuple, list)) else (result,)
            return tuple(np.asarray(v, dtype=float) for v in values)
        except NotImplementedError:
            raise StageError(f"{name} is not implemented yet (it raises NotImplementedError)") from None
        except Exception as exc:  # noqa: BLE001 - reported to the student
            raise StageError(f"{name} raised {type(exc).__name__}: {exc}{where(exc, self.path)}") from None


class _BadSignature:
    def __init__(self, message):
        self.message = message

    def __call__(self, *args):
        raise StudentError(self.message)
