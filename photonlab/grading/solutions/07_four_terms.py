"""Reference solution of lesson 07: the reference functions themselves, which the renderer calls."""

from photonlab.stages.direct import direct_irradiance  # noqa: F401
from photonlab.stages.gather import final_gather  # noqa: F401
