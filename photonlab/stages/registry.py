"""The stage registry: one record per stage of both passes, the only place a stage is described.

Everything that needs to know the stages reads them from here: the :class:`~photonlab.pipeline.Pipeline`
that the tracer and the renderer call (and its checks of a replacement's signature and
outputs), the lesson catalogue and the grader (:mod:`photonlab.grading.catalog`), the
generated exercise stubs (:mod:`photonlab.grading.exercises`), the tables of the docs and
``photonlab stages``.

A record names its reference function as ``"module:function"`` and imports it only when it
is asked for, so this module depends on nothing and ``import photonlab`` stays fast.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass

#: The passes, in the order the lecture runs them. ``setup`` holds lesson 00's warm-up
#: functions, which no pass calls.
PASSES = ("tracing", "rendering", "setup")

#: Output kinds: ``vec`` (N, 3) finite floats, ``unit`` (N, 3) unit vectors, ``power`` (N, 3)
#: finite non-negative floats, ``scalar`` (N,) finite floats, ``fraction`` (N,) finite values
#: in [0, 1], ``bool`` (N,) booleans, ``event`` (N,) integers in {0, 1, 2}, and the (N, K)
#: kinds ``dist2`` (squared distances, ``inf`` as padding), ``index`` (integers, -1 as
#: padding) and ``weight`` (non-negative, ``inf`` allowed).
OUTPUT_KINDS = ("vec", "unit", "power", "scalar", "fraction", "bool", "event", "dist2", "index", "weight")


@dataclass(frozen=True)
class StageRecord:
    """Everything about one stage.

    Attributes
    ----------
    name : str
        The stage's name in a :class:`~photonlab.pipeline.Pipeline` and in ``--use NAME=FILE``.
    pass_ : str
        ``"tracing"``, ``"rendering"`` or ``"setup"``.
    reference : str
        The reference function, ``"module:function"``; the exercise's function has its name.
    params : tuple of str
        The positional parameters the stage is called with.
    outputs : tuple of (str, str)
        ``(name, kind)`` of each returned array (see :data:`OUTPUT_KINDS`).
    size : str
        The parameter that gives N, the number of rows of every output: its value if it is
        called ``n``, its length otherwise.
    lesson : str
        The folder of the lesson that teaches and grades it (``"03_roulette"``).
    slides : tuple of str
        The titles of the lecture's slides it implements (``slides/slides.md``).
    hint : str
        The message of the exercise stub's ``NotImplementedError``.
    width : str
        For (N, K) outputs, the parameter whose value (an int) or shape[1] or length is K.
    calls : tuple of str
        Other stages the reference calls by name; a pipeline that replaces one of them
        gives the reference the replacement.
    swappable : bool
        Whether a pass calls it, so that ``--use`` can replace it (lesson 00's warm-up and
        lesson 05's kd-tree search are graded only).
    also : tuple of str
        Other implementations of the same stage in photonlab (``"module:function"``, such as
        the teaching kd-tree's search): the grader treats them as the reference too.
    """

    name: str
    pass_: str
    reference: str
    params: tuple
    outputs: tuple
    size: str
    lesson: str
    slides: tuple
    hint: str
    width: str = ""
    calls: tuple = ()
    swappable: bool = True
    also: tuple = ()

    @property
    def function(self):
        """str: the reference function's name (the exercise's function)."""
        return self.reference.split(":", 1)[1]

    @property
    def module(self):
        """str: the module that defines the reference function."""
        return self.reference.split(":", 1)[0]

    def load(self):
        """The reference function (imported on first use)."""
        return getattr(importlib.import_module(self.module), self.function)

    def as_dict(self):
        """The record as plain data (``photonlab stages --json``)."""
        return {"name": self.name, "pass": self.pass_, "lesson": self.lesson, "reference": self.reference,
                "function": self.function, "params": list(self.params), "swappable": self.swappable,
                "outputs": [{"name": o, "kind": k} for o, k in self.outputs], "slides": list(self.slides)}


_EMITTED = (("origin", "vec"), ("direction", "unit"), ("power", "power"))


def _records():
    t, r = "tracing", "rendering"
    return (
        # --- the photon tracing pass (lessons 01-05, together in lesson 10)
        StageRecord("point_emission", t, "photonlab.stages.emission:point_emission",
                    ("position", "flux", "n", "rng"), _EMITTED, "n", "01_emission",
                    ("Photon emission", "What is a photon?", "Diffuse point light"),
                    "point_emission: directions uniform on the sphere by rejection, power flux / n"),
        StageRecord("square_emission", t, "photonlab.stages.emission:square_emission",
                    ("corner", "edge_u", "edge_v", "flux", "n", "rng"), _EMITTED, "n", "01_emission",
                    ("Photon emission", "Example: Diffuse square light"),
                    "square_emission: uniform points on the light, cosine-weighted directions"),
        StageRecord("spot_emission", t, "photonlab.stages.emission:spot_emission",
                    ("position", "axis", "cutoff_deg", "flux", "n", "rng"), _EMITTED, "n", "",
                    ("Photon emission",), "spot_emission: directions uniform in the cone"),
        StageRecord("sun_emission", t, "photonlab.stages.emission:sun_emission",
                    ("direction", "irradiance", "center", "radius", "n", "rng"), _EMITTED, "n", "",
                    ("Photon emission",), "sun_emission: parallel photons from a disk upstream of the scene"),
        StageRecord("sky_emission", t, "photonlab.stages.emission:sky_emission",
                    ("radiance", "up", "center", "radius", "n", "rng"), _EMITTED, "n", "",
                    ("Photon emission",), "sky_emission: photons from the sky's hemisphere onto the scene"),
        StageRecord("reflect", t, "photonlab.stages.scattering:reflect", ("direction", "normal"),
                    (("direction", "unit"),), "direction", "02_scattering",
                    ("Surface interactions", "Photon scattering"), "reflect: d - 2 (d . n) n"),
        StageRecord("refract", t, "photonlab.stages.scattering:refract", ("direction", "normal", "eta"),
                    (("direction", "unit"), ("total_internal", "bool")), "direction", "02_scattering",
                    ("Photon scattering",), "refract: Snell's law, and where total internal reflection happens"),
        StageRecord("fresnel", t, "photonlab.stages.scattering:fresnel", ("cos_i", "eta"),
                    (("reflectance", "fraction"),), "cos_i", "02_scattering", ("Photon scattering",),
                    "fresnel: the unpolarised Fresnel reflectance"),
        StageRecord("roulette", t, "photonlab.stages.roulette:russian_roulette",
                    ("reflectance", "transmittance", "xi"), (("event", "event"), ("power_scale", "power")),
                    "xi", "03_roulette",
                    ("Russian Roulette", "Russian Roulette Example", "Russian Roulette Intuition"),
                    "russian_roulette: absorb, reflect or transmit from one uniform number"),
        StageRecord("brdf", t, "photonlab.stages.brdf:sample_brdf",
                    ("direction", "normal", "diffuse", "specular", "weights", "exponent", "rng"),
                    (("direction", "unit"), ("power_scale", "power"), ("is_specular", "bool")), "direction",
                    "04_brdf", ("Sampling a BRDF",), "sample_brdf: pick diffuse or specular by r * (w1 + w2)"),
        StageRecord("storage", t, "photonlab.stages.storage:store_photon",
                    ("diffuse", "specular_bounces", "diffuse_bounces"),
                    (("global_map", "bool"), ("caustic_map", "bool")), "diffuse", "05_storage",
                    ("Surface interactions", "Photon tracing"),
                    "store_photon: store at diffuse surfaces; caustic photons are L S+ D"),
        StageRecord("locate_photons", r, "photonlab.photonmap.locate:locate_photons",
                    ("tree", "points", "k", "max_radius"), (("dist2", "dist2"), ("index", "index")), "points",
                    "05_storage", ("Photon tracing",),
                    "locate_photons: the k nearest photons, with a max-heap, pruning by the k-th distance",
                    width="k", swappable=False, also=("photonlab.photonmap.jensen_kdtree:locate_photons",)),
        # --- the rendering pass (lessons 06-09, 11)
        StageRecord("radiance_estimate", r, "photonlab.render.estimate:radiance_estimate",
                    ("photon_map", "position", "normal", "diffuse", "k", "max_radius", "filter", "cone_k"),
                    (("radiance", "power"),), "position", "06_radiance_estimate", ("Caustics", "Rendering"),
                    "radiance_estimate: sum the k nearest photons' power over the disk"),
        StageRecord("direct_irradiance", r, "photonlab.stages.direct:direct_irradiance",
                    ("point", "normal", "corner", "edge_u", "edge_v", "radiance", "visible", "n_samples", "rng"),
                    (("irradiance", "power"),), "point", "07_four_terms", ("Direct Illumination",),
                    "direct_irradiance: sum L_e V cos θ_x cos θ_y / d² over points on the light"),
        StageRecord("final_gather", r, "photonlab.stages.gather:final_gather",
                    ("point", "normal", "incoming", "n_rays", "rng"), (("irradiance", "power"),), "point",
                    "07_four_terms", ("Indirect Illumination", "Rendering Equation Solution"),
                    "final_gather: average the incoming radiance over cosine-weighted directions"),
        StageRecord("ward_weight", r, "photonlab.stages.irradiance_cache:ward_weight",
                    ("point", "normal", "rec_position", "rec_normal", "rec_radius"), (("weight", "weight"),),
                    "point", "08_irradiance_caching", ("Indirect Illumination", "Box: Indirect Irradiance"),
                    "ward_weight: 1 / (distance / R_i + sqrt(1 - n . n_i))", width="rec_radius"),
        StageRecord("interpolate_irradiance", r, "photonlab.stages.irradiance_cache:interpolate_irradiance",
                    ("point", "normal", "rec_position", "rec_normal", "rec_irradiance", "rec_radius", "a"),
                    (("irradiance", "power"), ("covered", "bool")), "point", "08_irradiance_caching",
                    ("Indirect Illumination", "Box: Indirect Irradiance"),
                    "interpolate_irradiance: the weighted mean over the valid records", calls=("ward_weight",)),
        StageRecord("ambient_occlusion", r, "photonlab.stages.ambient_occlusion:ambient_occlusion",
                    ("point", "normal", "hit_distance", "n_rays", "max_distance", "rng"),
                    (("visibility", "fraction"),), "point", "09_ambient_occlusion", ("Ambient Occlusion",),
                    "ambient_occlusion: the fraction of cosine-weighted rays that hit nothing near"),
        # --- progressive photon mapping (lesson 11, the course's last step)
        StageRecord("sppm_update", r, "photonlab.stages.progressive:sppm_update",
                    ("radius", "count", "flux", "new_count", "new_flux", "alpha"),
                    (("radius", "scalar"), ("count", "scalar"), ("flux", "power")), "radius", "11_progressive",
                    ("Progressive photon mapping",),
                    "sppm_update: N' = N + alpha M, R' = R sqrt((N + alpha M) / (N + M)), tau' = (tau + Phi_M) R'^2 / R^2"),
        StageRecord("sppm_radiance", r, "photonlab.stages.progressive:sppm_radiance",
                    ("flux", "radius", "n_emitted"), (("radiance", "power"),), "flux", "11_progressive",
                    ("Progressive photon mapping",), "sppm_radiance: L = tau / (pi R^2 N_e)"),
        # --- lesson 00's warm-up, called by no pass
        StageRecord("normalize", "setup", "photonlab.stages.setup:normalize", ("v",),
                    (("unit_vectors", "vec"),), "v", "00_setup", ("What is a photon?",),
                    "normalize: divide each row by its length", swappable=False),
        StageRecord("cube_points", "setup", "photonlab.stages.setup:cube_points", ("n", "rng"),
                    (("points", "vec"),), "n", "00_setup", ("What is a photon?",),
                    "cube_points: n points uniform in [-1, 1]^3 from rng", swappable=False),
    )


#: Every stage by name, in the lecture's order.
STAGES = {record.name: record for record in _records()}


def by_function(name):
    """The record whose reference function is called ``name`` (an exercise's function), or None."""
    for record in STAGES.values():
        if record.function == name:
            return record
    return None


def lesson_stages(folder):
    """The records a lesson grades, in the order it teaches them."""
    return tuple(r for r in STAGES.values() if r.lesson == folder)
