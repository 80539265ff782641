"""Graded tests: how a lesson's suite declares them, and what a judge works with.

A suite declares each test as a *collect* function, run in a sandboxed child process with
the student's functions, and a *judge*, run in the grader's process on the arrays that
``collect`` returned::

    suite = Suite("01_emission")

    @suite.test("point light: directions uniform over the sphere", points=3,
                uses=("point_emission",), stats=1)
    def point_directions(student, seed):
        rng = np.random.default_rng(seed)
        _, d, _ = student.point_emission(np.zeros(3), np.ones(3), 100_000, rng)
        return {"direction": d}

    @point_directions.judge
    def _(out, seed, ctx):
        p = ...                           # a p-value
        ctx.require(p, "directions are not uniform over the sphere")
        return f"uniform (p = {p:.2g})"

``collect`` may only return a dict of numeric or boolean arrays: that is all that crosses
from the child to the grader. The judge recomputes any input it needs from ``seed``, raises
:class:`Fail` with feedback for the student, and returns a short message when the test
passes.
"""

from __future__ import annotations

from dataclasses import dataclass, field

#: Family-wise false-failure rate of one run of one lesson's statistical comparisons: a
#: correct implementation fails a lesson run with at most this probability.
ALPHA = 1e-3

#: Gradescope's visibilities. ``check`` runs only "visible" tests; ``grade`` runs all.
VISIBILITIES = ("visible", "hidden", "after_due_date", "after_published")


class Fail(Exception):
    """Raised by a judge: the test fails, and the message is the student's feedback."""


@dataclass
class GradedTest:
    """One graded test of a lesson (see the module docstring).

    Attributes
    ----------
    suite : Suite
    name : str
        Stable identifier (the collect function's name).
    title : str
        What the student sees, e.g. "point light: directions uniform over the sphere".
    points : float
    uses : tuple of str
        The exercise functions the test calls; a missing one fails the test at once.
    stats : int
        How many statistical comparisons the judge makes (its share of the lesson's
        Šidák split).
    visibility : str
        One of :data:`VISIBILITIES`.
    timeout : float
        Seconds the collect step may take.
    """

    suite: "Suite"
    name: str
    title: str
    points: float
    uses: tuple
    stats: int
    visibility: str
    timeout: float
    collect: callable
    judge_fn: callable = None

    def judge(self, fn):
        """Decorator: register ``fn(outputs, seed, ctx) -> str`` as this test's judge."""
        self.judge_fn = fn
        return fn

    @property
    def lesson(self):
        return self.suite.lesson

    @property
    def hidden(self):
        return self.visibility != "visible"


class Suite:
    """The graded tests of one lesson.

    Parameters
    ----------
    lesson : str
        The lesson's folder name, e.g. ``"01_emission"``.
    alpha : float
        Family-wise false-failure rate of this suite's statistical comparisons. An
        instructor's extra (hidden) suite gets its own share.
    """

    def __init__(self, lesson, alpha=ALPHA):
        self.lesson = lesson
        self.alpha = alpha
        self.tests = []
        #: How the worker imports this suite: a module name, or a file path for an
        #: instructor's suite loaded with ``--hidden-tests``. Set by whoever loads it.
        self.source = None

    def test(self, title, *, points, uses, stats=0, visibility="visible", timeout=10.0):
        """Decorator that declares a graded test; see the module docstring."""
        if visibility not in VISIBILITIES:
            raise ValueError(f"visibility must be one of {VISIBILITIES}, not {visibility!r}")

        def declare(collect):
            test = GradedTest(self, collect.__name__, title, float(points), tuple(uses), int(stats),
                              visibility, float(timeout), collect)
            if any(t.name == test.name for t in self.tests):
                raise ValueError(f"suite {self.lesson}: two tests named {test.name!r}")
            self.tests.append(test)
            return test

        return declare

    @property
    def n_stats(self):
        """int: the statistical comparisons of all the suite's tests, hidden ones included."""
        return sum(t.stats for t in self.tests)

    @property
    def level(self):
        """float: the Šidák-corrected significance level of each comparison."""
        from ..stats import sidak

        return sidak(self.alpha, max(self.n_stats, 1))

    def get(self, name):
        for t in self.tests:
            if t.name == name:
                return t
        raise KeyError(f"suite {self.lesson} has no test {name!r}")


@dataclass
class Context:
    """What a judge is given besides the outputs: the level, and a record of p-values.

    Attributes
    ----------
    level : float
        Significance level of each statistical comparison.
    pvalues : list of (str, float)
        Every comparison the judge made, for the false-failure measurement.
    """

    level: float
    pvalues: list = field(default_factory=list)

    def significant(self, p, what=""):
        """Record the p-value of a comparison; True if it rejects at :attr:`level`."""
        p = float(p)
        self.pvalues.append((what, p))
        return not p >= self.level   # NaN rejects

    def require(self, p, feedback, what=""):
        """Fail with ``feedback`` (a string, or a callable returning one) if ``p`` rejects."""
        if self.significant(p, what):
            raise Fail(feedback() if callable(feedback) else feedback)
