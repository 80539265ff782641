"""Reference solution of lesson 08: the reference functions themselves, which the renderer calls."""

from photonlab.stages.irradiance_cache import interpolate_irradiance, ward_weight  # noqa: F401
