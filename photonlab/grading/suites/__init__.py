"""The graded tests of each lesson, one module per lesson, each defining ``SUITE``.

Every module follows the same pattern (see :mod:`photonlab.grading.framework`): a
``collect`` step that calls the student's functions on inputs made from the test's seed,
and a ``judge`` that compares the outputs with what the lecture says they must be.
Statistical judges record one p-value per comparison (``ctx.require``), held to the
suite's Šidák level; exact identities use tolerances far above round-off, so they cannot
fail a correct implementation by chance.
"""
