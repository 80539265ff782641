"""Reference solution of lesson 00: the reference functions themselves."""

from photonlab.stages.setup import cube_points, normalize  # noqa: F401
