"""Wrong: the rays' origins are built with np.tile but the answers reshaped as if built
with np.repeat, so each point averages other points' rays. Every visible test's scene
looks the same from every point, so it passes them."""
import numpy as np

from photonlab.stages.sampling import stratified_square
from photonlab.stages.sampling import cosine_hemisphere, to_world

EXPECT = {"ao_domain": "np.tile mixes the points up"}


def ambient_occlusion(point, normal, hit_distance, n_rays, max_distance, rng):
    m = len(point)
    st = stratified_square(m, n_rays, rng).reshape(-1, 2)
    d = to_world(cosine_hemisphere(st[:, 0], st[:, 1]), np.tile(normal, (n_rays, 1)))
    t = np.asarray(hit_distance(np.tile(point, (n_rays, 1)), d), dtype=float)
    return (~(t < max_distance)).reshape(m, n_rays).mean(axis=1)
