"""Reference solution of lesson 06: the reference radiance estimate."""

from photonlab.render.estimate import radiance_estimate  # noqa: F401
