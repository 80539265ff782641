"""The graded lessons: their folders, exercise functions, suites and reference solutions.

A lesson is named by its folder (``01_emission``), and on the command line also by its
number (``1``, ``01``) or its short name (``emission``).
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from pathlib import Path

from ..errors import OptionError

HERE = Path(__file__).resolve().parent


@dataclass(frozen=True)
class Lesson:
    """One graded lesson.

    Attributes
    ----------
    folder : str
        ``NN_name``, the folder under ``lessons/``.
    title : str
    functions : tuple of str
        The functions its ``exercise.py`` defines, in the order they are taught.
    suite_module : str
        The module that defines its :class:`~photonlab.grading.framework.Suite` as ``SUITE``.
    """

    folder: str
    title: str
    functions: tuple
    suite_module: str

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
    Lesson("00_setup", "Setting up: arrays of photons", ("normalize", "cube_points"),
           "photonlab.grading.suites.setup"),
    Lesson("01_emission", "Photon emission", ("point_emission", "square_emission"),
           "photonlab.grading.suites.emission"),
    Lesson("02_scattering", "Photon scattering", ("reflect", "refract", "fresnel"),
           "photonlab.grading.suites.scattering"),
    Lesson("03_roulette", "Russian roulette", ("russian_roulette",),
           "photonlab.grading.suites.roulette"),
    Lesson("04_brdf", "Sampling a BRDF", ("sample_brdf",),
           "photonlab.grading.suites.brdf"),
    Lesson("05_storage", "Photon storage and the kd-tree", ("store_photon", "locate_photons"),
           "photonlab.grading.suites.storage"),
    Lesson("06_radiance_estimate", "The radiance estimate", ("radiance_estimate",),
           "photonlab.grading.suites.estimate"),
    Lesson("07_four_terms", "Rendering the four terms", ("direct_irradiance", "final_gather"),
           "photonlab.grading.suites.four_terms"),
    Lesson("08_irradiance_caching", "Irradiance caching", ("ward_weight", "interpolate_irradiance"),
           "photonlab.grading.suites.irradiance_caching"),
    Lesson("09_ambient_occlusion", "Ambient occlusion", ("ambient_occlusion",),
           "photonlab.grading.suites.ambient_occlusion"),
    Lesson("10_two_passes", "The two passes together",
           ("point_emission", "square_emission", "reflect", "refract", "fresnel", "russian_roulette",
            "sample_brdf", "store_photon"),
           "photonlab.grading.suites.two_passes"),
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
    raise OptionError(f"no lesson {text!r}{did_you_mean(key, names)}; the graded lessons are: {known}")


def lessons_dir():
    """The ``lessons/`` folder of a source checkout, or None if photonlab is installed alone."""
    candidate = HERE.parents[1] / "lessons"
    return candidate if candidate.is_dir() else None
