"""Wrong: a scene's map, but every photon found counts (the wall's and the sheet's too)."""
import numpy as np

from _estimate import make

EXPECT = {"scene_map": "also those of the wall beside the point"}

_estimate = make()


def radiance_estimate(photon_map, position, normal, diffuse, k=50, max_radius=np.inf, filter="none", cone_k=1.0):
    from photonlab.photonmap import PhotonMap

    bare = PhotonMap(photon_map.position, photon_map.direction, photon_map.power)
    return _estimate(bare, position, normal, diffuse, k, max_radius, filter, cone_k)
