"""Correct: the reference stages, collected as a student's lesson-10 file would."""
from _reference import *  # noqa: F401,F403

EXPECT = {}
