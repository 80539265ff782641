"""Loading a student's exercise file and checking every value its functions return.

Functions that are pipeline stages are wrapped exactly as the pipeline wraps a replacement
(:class:`photonlab.pipeline._Checked`), so the student gets the same messages from
``photonlab check`` as from ``photonlab trace --use``. The lessons' other functions
(:data:`FUNCTIONS`) get the same checks from :func:`check_outputs`.
"""

from __future__ import annotations

import importlib.util
import inspect
import itertools
import sys
import traceback
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import StageError
from ..pipeline import STAGES, _check_outputs, _check_signature, _Checked


class StudentError(Exception):
    """The student's file or function cannot be graded; the message says why."""


#: Exercise function name -> pipeline stage name, for the functions that are stages.
STAGE_OF = {stage.reference.__name__: name for name, stage in STAGES.items()}


@dataclass(frozen=True)
class FunctionSpec:
    """The signature and outputs of an exercise function that is not a pipeline stage.

    ``outputs`` lists ``(name, kind)`` as in :class:`photonlab.pipeline.Stage`, plus the
    kinds ``"dist2"`` (m, k) squared distances (finite and non-negative, or ``inf`` as
    padding), ``"index"`` (m, k) integers, padded with -1, ``"weight"`` (m, k) non-negative
    weights (``inf`` allowed, NaN not), ``"fraction"`` (m,) finite values in [0, 1] and
    ``"bool"`` (m,) booleans. ``size`` names the parameter whose length (or value, for
    ``"n"``) is the number of rows; ``width`` the parameter that is the number of columns of
    (m, k) outputs (or whose length is).
    """

    params: tuple
    outputs: tuple
    size: str
    width: str = ""


FUNCTIONS = {
    "normalize": FunctionSpec(("v",), (("unit_vectors", "vec"),), "v"),  # unit-ness is graded
    "cube_points": FunctionSpec(("n", "rng"), (("points", "vec"),), "n"),
    "locate_photons": FunctionSpec(("tree", "points", "k", "max_radius"),
                                   (("dist2", "dist2"), ("index", "index")), "points", "k"),
    "radiance_estimate": FunctionSpec(
        ("photon_map", "position", "normal", "diffuse", "k", "max_radius", "filter", "cone_k"),
        (("radiance", "power"),), "position"),
    # The rendering lessons (07-09): estimators given the scene's rays as callables.
    "direct_irradiance": FunctionSpec(
        ("point", "normal", "corner", "edge_u", "edge_v", "radiance", "visible", "n_samples", "rng"),
        (("irradiance", "power"),), "point"),
    "final_gather": FunctionSpec(("point", "normal", "incoming", "n_rays", "rng"),
                                 (("irradiance", "power"),), "point"),
    "ward_weight": FunctionSpec(("point", "normal", "rec_position", "rec_normal", "rec_radius"),
                                (("weight", "weight"),), "point", "rec_position"),
    "interpolate_irradiance": FunctionSpec(
        ("point", "normal", "rec_position", "rec_normal", "rec_irradiance", "rec_radius", "a"),
        (("irradiance", "power"), ("covered", "bool")), "point"),
    "ambient_occlusion": FunctionSpec(("point", "normal", "hit_distance", "n_rays", "max_distance", "rng"),
                                      (("visibility", "fraction"),), "point"),
}

#: Output kinds of (m, k) shape and of (m,) shape; the others are (m, 3).
_MATRIX_KINDS = ("dist2", "index", "weight")
_ROW_KINDS = ("bool", "fraction")


def _signature_problem(name, fn, params):
    """A message if ``fn`` cannot be called with ``params`` positionally, else None."""
    try:
        sig = inspect.signature(fn)
    except (TypeError, ValueError):
        return None
    ps = list(sig.parameters.values())
    if any(p.kind == p.VAR_POSITIONAL for p in ps):
        return None
    positional = [p for p in ps if p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD)]
    required = [p for p in positional if p.default is p.empty]
    if len(required) > len(params) or len(positional) < len(params):
        got = ", ".join(p.name for p in positional) or "no parameters"
        return (f"{name} takes ({got}) but is called as {name}({', '.join(params)}); "
                "keep the signature of the exercise stub")
    return None


def check_outputs(name, spec, result, n, width=None):
    """Check what a non-stage exercise function returned; raise StageError if wrong.

    Parameters
    ----------
    name : str
    spec : FunctionSpec
    result : object
        What the function returned.
    n : int
        Expected number of rows.
    width : int, optional
        Expected number of columns of (m, k) outputs.

    Returns
    -------
    ndarray or tuple of ndarray
    """
    single = len(spec.outputs) == 1
    values = (result,) if single else result
    if not single and (not isinstance(values, (tuple, list)) or len(values) != len(spec.outputs)):
        want = ", ".join(o for o, _ in spec.outputs)
        raise StageError(f"{name} must return a tuple ({want}); it returned {type(result).__name__}"
                         + (f" of length {len(values)}" if isinstance(values, (tuple, list)) else ""))
    checked = []
    for (out, kind), value in zip(spec.outputs, values):
        what = f"{name} returned {out}"
        if value is None:
            raise StageError(f"{what} = None; did you forget a return statement?")
        try:
            arr = np.asarray(value)
        except Exception:  # noqa: BLE001 - any failure to convert is the student's error
            raise StageError(f"{what} that is not an array") from None
        shape = (n, width) if kind in _MATRIX_KINDS else (n,) if kind in _ROW_KINDS else (n, 3)
        if arr.shape != shape:
            raise StageError(f"{what} of shape {arr.shape}, but shape {shape} is expected")
        if kind == "bool":
            if arr.dtype != bool:
                raise StageError(f"{what} of dtype {arr.dtype}; a boolean array is expected")
        elif kind == "index":
            if not np.issubdtype(arr.dtype, np.integer):
                raise StageError(f"{what} of dtype {arr.dtype}; an integer array is expected")
            if arr.size and arr.min() < -1:
                raise StageError(f"{what} with values below -1; pad missing photons with -1")
        elif not np.issubdtype(arr.dtype, np.number) or np.iscomplexobj(arr):
            raise StageError(f"{what} of dtype {arr.dtype}; a real numeric array is expected")
        elif kind == "weight":
            if np.isnan(arr).any() or (arr < 0).any():
                raise StageError(f"{what} with NaN or negative values; weights are >= 0 (clip n · n_i to "
                                 "[-1, 1] before the square root)")
        elif kind == "dist2":
            if np.isnan(arr).any() or (arr < 0).any():
                raise StageError(f"{what} with NaN or negative values; squared distances are >= 0 "
                                 "(pad missing photons with inf)")
        elif not np.isfinite(arr).all():
            bad = int((~np.isfinite(arr)).sum())
            raise StageError(f"{what} with {bad} NaN or infinite values; every value must be finite "
                             "(look for a division by zero)")
        elif kind == "power" and (arr < 0).any():
            raise StageError(f"{what} with negative values (min {arr.min():.3g}); it cannot be negative")
        elif kind == "fraction" and ((arr < 0) | (arr > 1)).any():
            raise StageError(f"{what} outside [0, 1] (from {arr.min():.3g} to {arr.max():.3g}); it is a fraction "
                             "of the rays")
        elif kind == "unit" and n:
            length = np.linalg.norm(arr, axis=1)
            if np.abs(length - 1).max() > 1e-6:
                raise StageError(f"{what} that are not unit vectors (lengths from {length.min():.3g} "
                                 f"to {length.max():.3g}); normalise them")
        checked.append(arr)
    return checked[0] if single else tuple(checked)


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
        self.stage = STAGE_OF.get(name)
        if self.stage:
            self.spec = None
            self.checked = _Checked(self.stage, fn)
        else:
            self.spec = FUNCTIONS[name]
            self.checked = None

    def __call__(self, *args):
        args = tuple(_copy(a) for a in args)
        WATCH.enter()
        try:
            if self.checked is not None:
                return self.checked(*args)
            spec = self.spec
            size = args[spec.params.index(spec.size)]
            n = int(size) if spec.size == "n" else len(size)
            width = None
            if spec.width:
                w = args[spec.params.index(spec.width)]
                width = int(w) if np.ndim(w) == 0 else len(w)
            try:
                result = self.fn(*args)
            except NotImplementedError:
                raise StageError(f"{self.name} is not implemented yet (it raises NotImplementedError); "
                                 "fill in its body") from None
            except StageError:
                raise
            except Exception as exc:  # noqa: BLE001 - reported to the student
                raise StageError(f"{self.name} raised {type(exc).__name__}: {exc}") from exc
            return check_outputs(self.name, spec, result, n, width)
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
            if name in STAGE_OF:
                try:
                    _check_signature(STAGE_OF[name], fn)
                except StageError as exc:
                    problem = str(exc)
            else:
                problem = _signature_problem(name, fn, FUNCTIONS[name].params)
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
