"""Reference solutions of the lessons' exercises, graded by ``photonlab grade --reference``.

Each ``NN_name.py`` defines the exercise's functions -- the reference stages of
:mod:`photonlab.stages` re-exported, or, for the functions that are not pipeline stages, a
short reference written here -- so the grader can be checked end to end: the reference
must get full marks.
"""
