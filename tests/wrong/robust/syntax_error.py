"""Lesson 00: does not even parse."""
import numpy as np


def normalize(v)
    return v
