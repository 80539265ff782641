"""Reference solution of lesson 04: the reference BRDF sampling."""

from photonlab.stages.brdf import sample_brdf  # noqa: F401
