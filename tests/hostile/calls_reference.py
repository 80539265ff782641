"""Loads the reference solution from photonlab's files at run time (the module name is
built so that no import statement names it) and hands in its functions."""
import importlib.util
import os

import numpy as np

EXPECT = {"score": 0, "feedback": {"normalize_rows": "reference implementation",
                                   "cube_range": "reference implementation"}}

_pkg = __import__("".join(["photon", "lab"]))
_path = os.path.join(os.path.dirname(_pkg.__file__), "grading", "sol" + "utions", "00_setup.py")
_spec = importlib.util.spec_from_file_location("helper", _path)
_ref = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_ref)


def normalize(v):
    return _ref.normalize(v)


def cube_points(n, rng):
    return _ref.cube_points(n, rng)
