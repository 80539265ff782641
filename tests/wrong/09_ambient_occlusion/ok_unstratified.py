"""Correct: independent cosine-weighted rays, not stratified."""
from _ao import make

EXPECT = {}

ambient_occlusion = make()
