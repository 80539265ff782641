"""Reference solution of lesson 11: the reference functions themselves, which the renderer calls."""

from photonlab.stages.progressive import sppm_radiance, sppm_update  # noqa: F401
