"""Reference solution of lesson 01: the reference emission stages."""

from photonlab.stages.emission import point_emission, square_emission  # noqa: F401
