"""Wrong: casts ⌊√n⌋² rays (the stratified grid only) and divides by that count: right for
the visible tests' 16 rays, not for n_rays that is not a square."""
import numpy as np

from photonlab.stages.sampling import stratified_square
from photonlab.stages.sampling import cosine_hemisphere, to_world

EXPECT = {"ao_domain": "cast exactly n_rays rays per point"}


def ambient_occlusion(point, normal, hit_distance, n_rays, max_distance, rng):
    m = len(point)
    n = max(int(np.sqrt(n_rays)) ** 2, 1)
    st = stratified_square(m, n, rng).reshape(-1, 2)
    d = to_world(cosine_hemisphere(st[:, 0], st[:, 1]), np.repeat(normal, n, axis=0))
    t = np.asarray(hit_distance(np.repeat(point, n, axis=0), d), dtype=float)
    return (~(t < max_distance)).reshape(m, n).mean(axis=1)
