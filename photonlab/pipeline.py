"""Named, swappable stages.

A :class:`Pipeline` holds one function per stage of the lecture. The reference
implementation of each is the default; any stage can be replaced by a function with the same
signature, from code::

    Pipeline(roulette=my_roulette)

or from the command line (``--use roulette=my_roulette.py``). A replacement is checked when
it is plugged in (its signature) and every time it runs (the shape, dtype and finiteness of
what it returns), so a mistake gets a :class:`~photonlab.errors.StageError` naming the
stage instead of a wrong image.
"""

from __future__ import annotations

import importlib.util
import inspect
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import StageError
from .stages import brdf, emission, roulette, scattering, storage


@dataclass(frozen=True)
class Stage:
    """What a stage is: its reference function, parameters and outputs.

    ``outputs`` lists ``(name, kind)`` with kind one of ``"vec"`` (N, 3) finite floats,
    ``"unit"`` (N, 3) unit vectors, ``"power"`` (N, 3) finite non-negative floats,
    ``"scalar"`` (N,) finite floats, ``"bool"`` (N,) booleans and ``"event"`` (N,) integers in
    {0, 1, 2}. ``size`` says where N comes from: the name of a parameter that is N itself
    (``"n"``) or whose length is N.
    """

    reference: callable
    params: tuple
    outputs: tuple
    size: str
    lesson: str


STAGES = {
    "point_emission": Stage(emission.point_emission, ("position", "flux", "n", "rng"),
                            (("origin", "vec"), ("direction", "unit"), ("power", "power")), "n", "emission"),
    "square_emission": Stage(emission.square_emission, ("corner", "edge_u", "edge_v", "flux", "n", "rng"),
                             (("origin", "vec"), ("direction", "unit"), ("power", "power")), "n", "emission"),
    "spot_emission": Stage(emission.spot_emission, ("position", "axis", "cutoff_deg", "flux", "n", "rng"),
                           (("origin", "vec"), ("direction", "unit"), ("power", "power")), "n", "emission"),
    "sun_emission": Stage(emission.sun_emission, ("direction", "irradiance", "center", "radius", "n", "rng"),
                          (("origin", "vec"), ("direction", "unit"), ("power", "power")), "n", "emission"),
    "sky_emission": Stage(emission.sky_emission, ("radiance", "up", "center", "radius", "n", "rng"),
                          (("origin", "vec"), ("direction", "unit"), ("power", "power")), "n", "emission"),
    "reflect": Stage(scattering.reflect, ("direction", "normal"), (("direction", "unit"),), "direction", "scattering"),
    "refract": Stage(scattering.refract, ("direction", "normal", "eta"),
                     (("direction", "unit"), ("total_internal", "bool")), "direction", "scattering"),
    "fresnel": Stage(scattering.fresnel, ("cos_i", "eta"), (("reflectance", "fraction"),), "cos_i", "scattering"),
    "roulette": Stage(roulette.russian_roulette, ("reflectance", "transmittance", "xi"),
                      (("event", "event"), ("power_scale", "power")), "xi", "roulette"),
    "brdf": Stage(brdf.sample_brdf, ("direction", "normal", "diffuse", "specular", "weights", "exponent", "rng"),
                  (("direction", "unit"), ("power_scale", "power"), ("is_specular", "bool")), "direction", "brdf"),
    "storage": Stage(storage.store_photon, ("diffuse", "specular_bounces", "diffuse_bounces"),
                     (("global_map", "bool"), ("caustic_map", "bool")), "diffuse", "storage"),
}


def _check_signature(name, fn):
    stage = STAGES[name]
    try:
        sig = inspect.signature(fn)
    except (TypeError, ValueError):
        return
    params = list(sig.parameters.values())
    if any(p.kind == p.VAR_POSITIONAL for p in params):
        return
    positional = [p for p in params if p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD)]
    required = [p for p in positional if p.default is p.empty]
    if len(required) > len(stage.params) or len(positional) < len(stage.params):
        got = ", ".join(p.name for p in positional) or "no parameters"
        raise StageError(
            f"stage {name!r}: the replacement {getattr(fn, '__name__', fn)!r} takes ({got}) but the "
            f"stage is called as {name}({', '.join(stage.params)}); give it that signature"
        )


def _check_outputs(name, result, n):
    """Raise StageError unless ``result`` matches the stage's declared outputs for size n."""
    stage = STAGES[name]
    single = len(stage.outputs) == 1
    values = (result,) if single else result
    if not single and (not isinstance(values, (tuple, list)) or len(values) != len(stage.outputs)):
        want = ", ".join(o for o, _ in stage.outputs)
        raise StageError(f"stage {name!r} must return a tuple ({want}); it returned {type(result).__name__}"
                         + (f" of length {len(values)}" if isinstance(values, (tuple, list)) else ""))
    checked = []
    for (out, kind), value in zip(stage.outputs, values):
        what = f"stage {name!r} returned {out}"
        try:
            arr = np.asarray(value)
        except Exception:  # noqa: BLE001 - any failure to convert is the stage's error
            raise StageError(f"{what} that is not an array") from None
        shape = (n, 3) if kind in ("vec", "unit", "power") else (n,)
        if arr.shape != shape:
            raise StageError(f"{what} of shape {arr.shape}, but shape {shape} is expected "
                             f"(one {'row of 3' if len(shape) == 2 else 'value'} per photon)")
        if kind == "bool":
            if arr.dtype != bool:
                raise StageError(f"{what} of dtype {arr.dtype}; a boolean array is expected")
        elif not np.issubdtype(arr.dtype, np.number) or np.iscomplexobj(arr):
            raise StageError(f"{what} of dtype {arr.dtype}; a real numeric array is expected")
        elif not np.isfinite(arr).all():
            bad = int((~np.isfinite(arr)).sum())
            raise StageError(f"{what} with {bad} NaN or infinite values; every value must be finite "
                             "(look for a division by zero)")
        elif kind == "power" and (arr < 0).any():
            raise StageError(f"{what} with negative values (min {arr.min():.3g}); power cannot be negative")
        elif kind == "fraction" and ((arr < -1e-9) | (arr > 1 + 1e-9)).any():
            raise StageError(f"{what} outside [0, 1] (from {arr.min():.3g} to {arr.max():.3g})")
        elif kind == "event" and not np.isin(arr, (0, 1, 2)).all():
            raise StageError(f"{what} with values other than 0 (absorb), 1 (reflect), 2 (transmit)")
        elif kind == "unit" and n:
            length = np.linalg.norm(arr, axis=1)
            if np.abs(length - 1).max() > 1e-6:
                raise StageError(f"{what} that are not unit vectors (lengths from {length.min():.3g} "
                                 f"to {length.max():.3g}); normalise the directions")
        checked.append(arr)
    return checked[0] if single else tuple(checked)


class _Checked:
    """A replacement stage wrapped so that every call checks its outputs."""

    def __init__(self, name, fn):
        self.name, self.fn = name, fn
        self.__name__ = getattr(fn, "__name__", name)

    def __call__(self, *args):
        stage = STAGES[self.name]
        size = args[stage.params.index(stage.size)]
        n = int(size) if stage.size == "n" else len(size)
        # Copies, so a replacement that writes into its inputs cannot change the tracer's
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
        return _check_outputs(self.name, result, n)


class Pipeline:
    """The stages of photon tracing, the reference implementation of each by default.

    Parameters
    ----------
    **stages : callable
        Replacements by stage name, for example ``Pipeline(roulette=my_roulette)``. See
        :data:`STAGES` for the names and signatures.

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
        unknown = sorted(set(stages) - set(STAGES))
        if unknown:
            raise StageError(f"unknown stage {unknown[0]!r}; the stages are: {', '.join(STAGES)}")
        self._replaced = {}
        for name in STAGES:
            fn = stages.get(name)
            if fn is None:
                setattr(self, name, STAGES[name].reference)
                continue
            if not callable(fn):
                raise StageError(f"stage {name!r}: expected a function, got {type(fn).__name__}")
            _check_signature(name, fn)
            self._replaced[name] = fn
            setattr(self, name, _Checked(name, fn))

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
                name, path = use.split("=", 1)
                if name not in STAGES:
                    from .errors import did_you_mean

                    raise StageError(f"--use {use}: unknown stage {name!r}{did_you_mean(name, STAGES)}; the "
                                     f"stages are: {', '.join(STAGES)}")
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
        for candidate in (name, stage.reference.__name__):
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
                     f"{STAGES[name].reference.__name__!r}, and not exactly one public function to use instead")
