"""Helpers for the lessons' walkthroughs: your function if it is filled in, else the reference.

A walkthrough starts with::

    from photonlab.grading.lesson_tools import exercise_or_reference, figure_path
    fns = exercise_or_reference("01_emission", globals().get("__file__"))

and then calls ``fns.point_emission(...)``. Each function of the lesson's ``exercise.py``
is tried once on a tiny input: if it raises ``NotImplementedError`` (the stub) or fails,
the reference is used instead and a line says so. Set ``PHOTONLAB_USE_REFERENCE=1`` to draw
the figures from the reference whatever the exercise holds, and ``PHOTONLAB_FIGURE_DIR``
to save them elsewhere than ``out/`` beside the walkthrough.
"""

from __future__ import annotations

import importlib.util
import os
from pathlib import Path
from types import SimpleNamespace

import numpy as np


def _probe_args(name):
    """A tiny, valid call of each exercise function."""
    rng = np.random.default_rng(0)
    down = np.array([[0.0, -0.6, -0.8], [0.6, -0.8, 0.0]])
    up = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0]])
    if name == "normalize":
        return (np.array([[1.0, 2.0, 3.0], [0.0, 0.0, 2.0]]),)
    if name == "cube_points":
        return (4, rng)
    if name == "point_emission":
        return (np.zeros(3), np.ones(3), 4, rng)
    if name == "square_emission":
        return (np.zeros(3), np.array([1.0, 0, 0]), np.array([0, 0, 1.0]), np.ones(3), 4, rng)
    if name == "reflect":
        return (down, up)
    if name == "refract":
        return (down, up, np.array([1 / 1.5, 1.5]))
    if name == "fresnel":
        return (np.array([0.5, 1.0]), np.array([1 / 1.5, 1.5]))
    if name == "russian_roulette":
        return (np.full((2, 3), 0.5), np.zeros((2, 3)), np.array([0.2, 0.7]))
    if name == "sample_brdf":
        return (down, up, np.full((2, 3), 0.5), np.zeros((2, 3)), np.array([[1.0, 0.0]] * 2), np.full(2, np.inf), rng)
    if name == "store_photon":
        return (np.array([[0.5] * 3, [0.0] * 3]), np.array([0, 1]), np.array([0, 0]))
    if name == "locate_photons":
        from ..photonmap import BalancedKDTree

        return (BalancedKDTree(rng.random((20, 3))), rng.random((2, 3)), 3, np.inf)
    if name == "radiance_estimate":
        from ..photonmap import PhotonMap

        pm = PhotonMap(rng.random((30, 3)), np.tile([0, 0, -1.0], (30, 1)), np.full((30, 3), 0.01))
        return (pm, rng.random((2, 3)), np.tile([0, 0, 1.0], (2, 1)), np.full((2, 3), 0.5), 5, np.inf, "none", 1.0)
    floor, up3 = np.array([[0.1, 0.2, 0.0], [0.3, 0.1, 0.0]]), np.tile([0.0, 0.0, 1.0], (2, 1))
    if name == "direct_irradiance":
        return (floor, up3, np.array([-0.5, 0.5, 1.0]), np.array([1.0, 0, 0]), np.array([0, -1.0, 0]), np.ones(3),
                lambda o, d, t: np.ones(len(o), dtype=bool), 4, rng)
    if name == "final_gather":
        return (floor, up3, lambda o, d: np.ones((len(o), 3)), 4, rng)
    records = (rng.random((3, 3)) * [1, 1, 0], np.tile([0.0, 0.0, 1.0], (3, 1)))
    if name == "ward_weight":
        return (floor, up3, *records, np.full(3, 0.5))
    if name == "interpolate_irradiance":
        return (floor, up3, *records, np.ones((3, 3)), np.full(3, 0.5), 0.3)
    if name == "ambient_occlusion":
        return (floor, up3, lambda o, d: np.full(len(o), np.inf), 4, 1.0, rng)
    raise KeyError(name)


def _reference(lesson):
    spec = importlib.util.spec_from_file_location(f"photonlab_reference_{lesson.folder}", lesson.solution)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def exercise_or_reference(lesson, here=None, quiet=False):
    """The lesson's functions: yours where they are filled in and work, else the reference.

    Parameters
    ----------
    lesson : str
        The lesson, e.g. ``"01_emission"``.
    here : str, optional
        The walkthrough's ``__file__`` (None in a notebook: the current folder is used).
    quiet : bool
        Do not print which implementation each function comes from.

    Returns
    -------
    types.SimpleNamespace
        One attribute per function, plus ``source``: a dict saying ``"yours"`` or
        ``"reference"`` for each.
    """
    from ..errors import StageError
    from .catalog import find_lesson, lessons_dir
    from .student import Student, StudentError

    lesson = find_lesson(lesson)
    reference = _reference(lesson)
    folder = Path(here).resolve().parent if here else Path.cwd()
    path = folder / "exercise.py"
    if not path.is_file() and lessons_dir() is not None:
        path = lessons_dir() / lesson.folder / "exercise.py"
    out = SimpleNamespace(source={})
    student = None
    if os.environ.get("PHOTONLAB_USE_REFERENCE") not in (None, "", "0"):
        note = "PHOTONLAB_USE_REFERENCE is set"
    elif not path.is_file():
        note = f"there is no {path}"
    else:
        try:
            student = Student(path, lesson.functions)
            note = ""
        except StudentError as exc:
            note = str(exc)
    for name in lesson.functions:
        mine = getattr(student, name, None) if student is not None else None
        why = note
        if mine is not None:
            try:
                mine(*_probe_args(name))
                setattr(out, name, mine)
                out.source[name] = "yours"
                continue
            except NotImplementedError:
                why = "it is not filled in yet"
            except (StageError, StudentError) as exc:
                why = "not filled in yet" if "not implemented yet" in str(exc) else f"it fails: {exc}"
        setattr(out, name, getattr(reference, name))
        out.source[name] = "reference"
        if not quiet:
            print(f"{name}: using the reference ({why})")
    if not quiet:
        mine = [n for n, s in out.source.items() if s == "yours"]
        if mine:
            print(f"using your {', '.join(mine)} from {path}")
    return out


def figure_path(name, here=None):
    """Where a walkthrough saves figure ``name``: ``$PHOTONLAB_FIGURE_DIR`` or ``out/`` beside it."""
    folder = os.environ.get("PHOTONLAB_FIGURE_DIR")
    base = Path(folder) if folder else (Path(here).resolve().parent if here else Path.cwd()) / "out"
    base.mkdir(parents=True, exist_ok=True)
    return base / name
