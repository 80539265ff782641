"""Reference solution of lesson 05: the reference functions themselves."""

from photonlab.photonmap.locate import locate_photons  # noqa: F401
from photonlab.stages.storage import store_photon  # noqa: F401
