"""Named, swappable stages of both passes.

A :class:`Pipeline` holds one function per stage of the lecture, the photon tracing pass's
(emission, scattering, Russian roulette, BRDF sampling, storage) and the rendering pass's
(the radiance estimate, direct light, final gathering, the irradiance cache's weights and
interpolation, ambient occlusion). The stages and their signatures are the records of
:mod:`photonlab.stages.registry`; the reference implementation of each is the default, and
any stage can be replaced by a function with the same signature, from code::

    Pipeline(roulette=my_roulette)
    Pipeline(direct_irradiance=my_direct_irradiance)

or from the command line (``photonlab trace --use roulette=my_roulette.py``, ``photonlab render
--use final_gather=my_gather.py``). A replacement is checked when it is plugged in (its
signature) and every time it runs (the shape, dtype and finiteness of what it returns), so a
mistake gets a :class:`~photonlab.errors.StageError` naming the stage instead of a wrong image.
The grader wraps a student's functions in the same checks, so ``photonlab check`` and
``--use`` give the same messages.
"""

from __future__ import annotations

import importlib.util
import inspect
import types
from pathlib import Path

import numpy as np

from .errors import StageError
from .stages.registry import STAGES, by_function

#: Output kinds of shape (N, K) and of shape (N,); the others are (N, 3).
MATRIX_KINDS = ("dist2", "index", "weight")
ROW_KINDS = ("scalar", "fraction", "bool", "event")


def stage_named(name):
    """The registry record for a stage name or its function's name (``roulette`` or
    ``russian_roulette``); raise StageError naming the stages if there is none."""
    record = STAGES.get(name) or by_function(name)
    if record is None:
        from .errors import did_you_mean

        raise StageError(f"unknown stage {name!r}{did_you_mean(name, list(STAGES))}; the stages are: "
                         f"{', '.join(STAGES)}")
    return record


def check_signature(name, fn):
    """Raise StageError unless ``fn`` can be called as stage ``name`` is called."""
    record = STAGES[name]
    try:
        sig = inspect.signature(fn)
    except (TypeError, ValueError):
        return
    params = list(sig.parameters.values())
    if any(p.kind == p.VAR_POSITIONAL for p in params):
        return
    positional = [p for p in params if p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD)]
    required = [p for p in positional if p.default is p.empty]
    if len(required) > len(record.params) or len(positional) < len(record.params):
        got = ", ".join(p.name for p in positional) or "no parameters"
        raise StageError(
            f"stage {name!r}: the replacement {getattr(fn, '__name__', fn)!r} takes ({got}) but the "
            f"stage is called as {record.function}({', '.join(record.params)}); give it that signature "
            "(keep the signature of the exercise stub)"
        )


def _rows_and_width(record, args):
    """N (rows of every output) and K (columns of (N, K) outputs) for a call with ``args``."""
    size = args[record.params.index(record.size)]
    n = int(size) if record.size == "n" else len(size)
    width = None
    if record.width:
        w = args[record.params.index(record.width)]
        width = int(w) if np.ndim(w) == 0 else (np.shape(w)[1] if np.ndim(w) == 2 else len(w))
    return n, width


def check_outputs(name, result, n, width=None):
    """Raise StageError unless ``result`` is what stage ``name`` must return for N = n.

    Parameters
    ----------
    name : str
        The stage.
    result : object
        What the stage's function returned.
    n : int
        Expected rows.
    width : int, optional
        Expected columns of (N, K) outputs.

    Returns
    -------
    ndarray or tuple of ndarray
        The outputs as arrays.
    """
    record = STAGES[name]
    single = len(record.outputs) == 1
    values = (result,) if single else result
    if not single and (not isinstance(values, (tuple, list)) or len(values) != len(record.outputs)):
        want = ", ".join(o for o, _ in record.outputs)
        raise StageError(f"stage {name!r} must return a tuple ({want}); it returned {type(result).__name__}"
                         + (f" of length {len(values)}" if isinstance(values, (tuple, list)) else ""))
    checked = []
    for (out, kind), value in zip(record.outputs, values):
        what = f"stage {name!r} returned {out}"
        if value is None:
            raise StageError(f"{what} = None; did you forget a return statement?")
        try:
            arr = np.asarray(value)
        except Exception:  # noqa: BLE001 - any failure to convert is the stage's error
            raise StageError(f"{what} that is not an array") from None
        shape = (n, width) if kind in MATRIX_KINDS else (n,) if kind in ROW_KINDS else (n, 3)
        if arr.shape != shape:
            per = {2: "one row of 3", 1: "one value"}[len(shape)] if kind not in MATRIX_KINDS else f"{width} values"
            raise StageError(f"{what} of shape {arr.shape}, but shape {shape} is expected ({per} per "
                             f"{'photon' if record.pass_ == 'tracing' else 'point'})")
        _check_values(what, kind, arr, n)
        checked.append(arr)
    return checked[0] if single else tuple(checked)


def _check_values(what, kind, arr, n):
    if kind == "bool":
        if arr.dtype != bool:
            raise StageError(f"{what} of dtype {arr.dtype}; a boolean array is expected")
        return
    if kind == "index":
        if not np.issubdtype(arr.dtype, np.integer):
            raise StageError(f"{what} of dtype {arr.dtype}; an integer array is expected")
        if arr.size and arr.min() < -1:
            raise StageError(f"{what} with values below -1; pad missing photons with -1")
        return
    if not np.issubdtype(arr.dtype, np.number) or np.iscomplexobj(arr):
        raise StageError(f"{what} of dtype {arr.dtype}; a real numeric array is expected")
    if kind == "weight":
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
    elif kind == "fraction" and ((arr < -1e-9) | (arr > 1 + 1e-9)).any():
        raise StageError(f"{what} outside [0, 1] (from {arr.min():.3g} to {arr.max():.3g}); it is a fraction")
    elif kind == "event" and not np.isin(arr, (0, 1, 2)).all():
        raise StageError(f"{what} with values other than 0 (absorb), 1 (reflect), 2 (transmit)")
    elif kind == "unit" and n:
        length = np.linalg.norm(arr, axis=1)
        if np.abs(length - 1).max() > 1e-6:
            raise StageError(f"{what} that are not unit vectors (lengths from {length.min():.3g} "
                             f"to {length.max():.3g}); normalise the directions")


class Checked:
    """A replacement stage wrapped so that every call checks its outputs."""

    def __init__(self, name, fn):
        self.name, self.fn = name, fn
        self.__name__ = getattr(fn, "__name__", name)

    def __call__(self, *args):
        n, width = _rows_and_width(STAGES[self.name], args)
        # Copies, so a replacement that writes into its inputs cannot change the caller's
        # own arrays (the photons already stored among them).
        args = tuple(a.copy() if isinstance(a, np.ndarray) else a for a in args)
        try:
            result = self.fn(*args)
        except StageError:
            raise
        except NotImplementedError:
            raise StageError(f"stage {self.name!r} is not implemented yet ({self.__name__} raises "
                             "NotImplementedError); fill in its body") from None
        except Exception as exc:  # noqa: BLE001 - the student's error is reported, not re-raised
            raise StageError(f"stage {self.name!r} raised {type(exc).__name__}: {exc}") from exc
        return check_outputs(self.name, result, n, width)


def _rebound(fn, names):
    """``fn`` with some of the global names it calls resolved to other functions: the reference
    of a stage that calls another stage, given that stage's replacement (no global changes)."""
    bound = types.FunctionType(fn.__code__, {**fn.__globals__, **names}, fn.__name__, fn.__defaults__,
                               fn.__closure__)
    bound.__kwdefaults__, bound.__doc__ = fn.__kwdefaults__, fn.__doc__
    return bound


class Pipeline:
    """The stages of both passes, the reference implementation of each by default.

    Parameters
    ----------
    **stages : callable
        Replacements by stage name (or the name of its function), for example
        ``Pipeline(roulette=my_roulette)`` or ``Pipeline(final_gather=my_gather)``. See
        :data:`~photonlab.stages.registry.STAGES` (or ``photonlab stages``) for the names and
        signatures. References are imported when they are first used.

    Examples
    --------
    >>> from photonlab.pipeline import Pipeline
    >>> def always_reflect(reflectance, transmittance, xi):
    ...     import numpy as np
    ...     return np.ones(len(xi), dtype=int), reflectance
    >>> p = Pipeline(roulette=always_reflect)
    >>> p.replaced
    ('roulette',)
    """

    def __init__(self, **stages):
        self._replaced = {}
        for key, fn in stages.items():
            if fn is None:
                continue
            record = stage_named(key)
            name = record.name
            if not record.swappable:
                raise StageError(f"stage {name!r} is graded by lesson {record.lesson} but no pass calls it, so it "
                                 f"cannot be swapped in; check it with 'photonlab check {record.lesson}'")
            if not callable(fn):
                raise StageError(f"stage {name!r}: expected a function, got {type(fn).__name__}")
            check_signature(name, fn)
            self._replaced[name] = fn
            setattr(self, name, Checked(name, fn))

    def __getattr__(self, name):
        # The references, on first use: the tracer never imports the renderer's stages.
        record = STAGES.get(name)
        if record is None or name.startswith("_"):
            raise AttributeError(name)
        fn = record.load()
        swapped = {STAGES[c].function: getattr(self, c) for c in record.calls if c in self._replaced}
        if swapped:
            fn = _rebound(fn, swapped)
        setattr(self, name, fn)
        return fn

    def for_pass(self, pass_):
        """dict of str to callable: the stages of one pass (``"tracing"`` or ``"rendering"``)."""
        return {name: getattr(self, name) for name, r in STAGES.items() if r.pass_ == pass_}

    @property
    def replaced(self):
        """tuple of str: the names of the stages that are not the reference."""
        return tuple(self._replaced)

    def __repr__(self):
        inner = ", ".join(f"{k}={getattr(v, '__name__', v)}" for k, v in self._replaced.items())
        return f"Pipeline({inner})"

    @classmethod
    def from_uses(cls, uses):
        """Build a pipeline from ``--use`` options.

        Parameters
        ----------
        uses : list of str
            ``"STAGE=FILE.py"`` takes the stage from the file: the function named like the
            stage, or like the reference function (``russian_roulette`` for ``roulette``), or
            the file's only public function. ``"FILE.py"`` takes every stage whose name (or
            reference function's name) the file defines.
        """
        stages = {}
        for use in uses:
            if "=" in use:
                key, path = use.split("=", 1)
                try:
                    name = stage_named(key).name
                except StageError as exc:
                    raise StageError(f"--use {use}: {exc}") from None
                stages[name] = _function_from_file(path, name)
            else:
                module = load_module(use)
                found = {n: f for n, f in _stages_in(module).items()}
                if not found:
                    raise StageError(f"--use {use}: the file defines no function named like a stage "
                                     f"({', '.join(STAGES)})")
                stages.update(found)
        return cls(**stages)


def load_module(path):
    """Import a Python file as a fresh module (isolated from photonlab's own modules)."""
    path = Path(path)
    if not path.is_file():
        raise StageError(f"--use: no such file {str(path)!r}")
    if path.suffix != ".py":
        # importlib finds no loader for other extensions; say so instead of failing inside it.
        raise StageError(f"--use {path}: not a Python file; give the .py file that defines the stage")
    spec = importlib.util.spec_from_file_location(f"photonlab_user_{path.stem}", path)
    module = importlib.util.module_from_spec(spec)
    try:
        spec.loader.exec_module(module)
    except Exception as exc:  # noqa: BLE001 - a broken user file is reported, not a traceback
        raise StageError(f"--use: importing {path} failed with {type(exc).__name__}: {exc}") from None
    return module


def _stages_in(module):
    found = {}
    for name, stage in STAGES.items():
        if not stage.swappable:
            continue
        for candidate in (name, stage.function):
            fn = getattr(module, candidate, None)
            if callable(fn):
                found[name] = fn
                break
    return found


def _function_from_file(path, name):
    module = load_module(path)
    fn = _stages_in(module).get(name)
    if fn is not None:
        return fn
    public = [v for k, v in vars(module).items()
              if inspect.isfunction(v) and not k.startswith("_") and v.__module__ == module.__name__]
    if len(public) == 1:
        return public[0]
    raise StageError(f"--use {name}={path}: the file has no function called {name!r} or "
                     f"{STAGES[name].function!r}, and not exactly one public function to use instead")
