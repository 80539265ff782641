"""The graded lessons: their folders, exercise functions, suites and reference solutions.

A lesson is named by its folder (``01_emission``), and on the command line also by its
number (``1``, ``01``) or its short name (``emission``).
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from pathlib import Path

from ..errors import OptionError
from ..stages.registry import STAGES, lesson_stages

HERE = Path(__file__).resolve().parent


@dataclass(frozen=True)
class Lesson:
    """One graded lesson.

    Attributes
    ----------
    folder : str
        ``NN_name``, the folder under ``lessons/``.
    title : str
    suite_module : str
        The module that defines its :class:`~photonlab.grading.framework.Suite` as ``SUITE``.
    bundles : tuple of str
        For a lesson that grades earlier lessons' stages together, those stages' names;
        otherwise empty, and the lesson grades the stages the registry gives it.
    """

    folder: str
    title: str
    suite_module: str
    bundles: tuple = ()

    @property
    def stages(self):
        """tuple of StageRecord: the registry's records of the stages it grades, in order."""
        if self.bundles:
            return tuple(STAGES[name] for name in self.bundles)
        return lesson_stages(self.folder)

    @property
    def functions(self):
        """tuple of str: the functions its ``exercise.py`` defines, in the order they are taught."""
        return tuple(r.function for r in self.stages)

    @property
    def number(self):
        return int(self.folder.split("_", 1)[0])

    @property
    def short(self):
        return self.folder.split("_", 1)[1]

    @property
    def solution(self):
        """Path of the reference solution file (the reference functions, re-exported)."""
        return HERE / "solutions" / f"{self.folder}.py"

    def suite(self):
        """The lesson's suite (imported on first use)."""
        suite = importlib.import_module(self.suite_module).SUITE
        suite.source = self.suite_module
        return suite


LESSONS = (
    Lesson("00_setup", "Setting up: arrays of photons", "photonlab.grading.suites.setup"),
    Lesson("01_emission", "Photon emission", "photonlab.grading.suites.emission"),
    Lesson("02_scattering", "Photon scattering", "photonlab.grading.suites.scattering"),
    Lesson("03_roulette", "Russian roulette", "photonlab.grading.suites.roulette"),
    Lesson("04_brdf", "Sampling a BRDF", "photonlab.grading.suites.brdf"),
    Lesson("05_storage", "Photon storage and the kd-tree", "photonlab.grading.suites.storage"),
    Lesson("06_radiance_estimate", "The radiance estimate", "photonlab.grading.suites.estimate"),
    Lesson("07_four_terms", "Rendering the four terms", "photonlab.grading.suites.four_terms"),
    Lesson("08_irradiance_caching", "Irradiance caching", "photonlab.grading.suites.irradiance_caching"),
    Lesson("09_ambient_occlusion", "Ambient occlusion", "photonlab.grading.suites.ambient_occlusion"),
    # The tracing pass's stages of lessons 01-05, graded together in the whole pass.
    Lesson("10_two_passes", "The two passes together", "photonlab.grading.suites.two_passes",
           bundles=("point_emission", "square_emission", "reflect", "refract", "fresnel", "roulette", "brdf",
                    "storage")),
    Lesson("11_progressive", "Progressive photon mapping", "photonlab.grading.suites.progressive"),
)

#: The lessons of the course that have no graded exercise yet.
UNGRADED = ()


def find_lesson(text):
    """The lesson named by ``text``: a folder name, number or short name (or a path to it).

    Raises
    ------
    OptionError
        If no graded lesson matches, naming the lessons that exist.
    """
    key = Path(str(text).rstrip("/")).name.lower()
    for lesson in LESSONS:
        names = {lesson.folder, lesson.short, str(lesson.number), f"{lesson.number:02d}"}
        if key in names:
            return lesson
    if key in UNGRADED or key in {u.split("_", 1)[1] for u in UNGRADED}:
        raise OptionError(f"lesson {text!r} has no graded exercise yet (it comes with the renderer)")
    from ..scenes.loader import did_you_mean

    known = ", ".join(f"{l.folder} ({l.short})" for l in LESSONS)
    names = [n for l in LESSONS for n in (l.folder, l.short)]
    hint = did_you_mean(key, names).lstrip("; ")
    raise OptionError(f"no lesson {text!r}" + (f"; {hint} " if hint else ". ") + f"The graded lessons are: {known}")


def lessons_dir():
    """The ``lessons/`` folder of a source checkout, or None if photonlab is installed alone."""
    candidate = HERE.parents[1] / "lessons"
    return candidate if candidate.is_dir() else None
