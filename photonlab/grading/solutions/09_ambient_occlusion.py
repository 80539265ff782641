"""Reference solution of lesson 09: the reference function itself, which the renderer calls."""

from photonlab.stages.ambient_occlusion import ambient_occlusion  # noqa: F401
