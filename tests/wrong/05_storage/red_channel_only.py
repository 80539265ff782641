"""Wrong: a surface counts as diffuse only if its red channel is."""
from _tree import make

EXPECT = {"global_rule": "only one channel"}

locate_photons = make()


def store_photon(diffuse, specular_bounces, diffuse_bounces):
    at_diffuse = diffuse[:, 0] > 0
    return at_diffuse, at_diffuse & (specular_bounces > 0) & (diffuse_bounces == 0)
