"""Correct: the same functions written with other array operations."""
from _cache import make

EXPECT = {}

ward_weight, interpolate_irradiance = make()
