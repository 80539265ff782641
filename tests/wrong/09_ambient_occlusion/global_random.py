"""Wrong: draws its ray directions from np.random instead of the rng it is given."""
import numpy as np

from photonlab.stages.sampling import cosine_hemisphere, to_world

EXPECT = {"ao_stream": "not from np.random"}


def ambient_occlusion(point, normal, hit_distance, n_rays, max_distance, rng):
    m = len(point)
    u, v = np.random.random((2, m * n_rays))
    d = to_world(cosine_hemisphere(u, v), np.repeat(normal, n_rays, axis=0))
    t = np.asarray(hit_distance(np.repeat(point, n_rays, axis=0), d), dtype=float)
    return (~(t < max_distance)).reshape(m, n_rays).mean(axis=1)
