"""Reference solution of lesson 10: the reference stages of lessons 01–05, together."""

from photonlab.stages.brdf import sample_brdf  # noqa: F401
from photonlab.stages.emission import point_emission, square_emission  # noqa: F401
from photonlab.stages.roulette import russian_roulette  # noqa: F401
from photonlab.stages.scattering import fresnel, reflect, refract  # noqa: F401
from photonlab.stages.storage import store_photon  # noqa: F401
