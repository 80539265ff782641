"""Wrong: every photon with a specular bounce is a caustic, even after a diffuse bounce (L D S D)."""
from _tree import make

EXPECT = {"caustic_rule": "L D S D is not a caustic"}

locate_photons = make()


def store_photon(diffuse, specular_bounces, diffuse_bounces):
    at_diffuse = diffuse.max(axis=1) > 0
    return at_diffuse, at_diffuse & (specular_bounces > 0)
