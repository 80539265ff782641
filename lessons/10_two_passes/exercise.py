"""Lesson 10 -- the two passes together: nothing new to write here.

This file collects your stages of lessons 01–05 from their folders beside this one, so that
``photonlab check two_passes`` traces the Box with all of them together and renders it.
Fill them in there (``../01_emission/exercise.py``, ...), not here.
"""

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


_emission = _lesson("01_emission")
_scattering = _lesson("02_scattering")
_roulette = _lesson("03_roulette")
_brdf = _lesson("04_brdf")
_storage = _lesson("05_storage")

point_emission = _emission.point_emission
square_emission = _emission.square_emission
reflect = _scattering.reflect
refract = _scattering.refract
fresnel = _scattering.fresnel
russian_roulette = _roulette.russian_roulette
sample_brdf = _brdf.sample_brdf
store_photon = _storage.store_photon
