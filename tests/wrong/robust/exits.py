"""Lesson 00: normalize exits the interpreter; cube_points kills it outright."""
import os
import sys

import numpy as np


def normalize(v):
    sys.exit(3)


def cube_points(n, rng):
    os._exit(7)
