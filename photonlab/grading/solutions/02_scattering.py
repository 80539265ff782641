"""Reference solution of lesson 02: the reference scattering stages."""

from photonlab.stages.scattering import fresnel, reflect, refract  # noqa: F401
