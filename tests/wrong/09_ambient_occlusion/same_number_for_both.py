"""Wrong: θ and φ come from the same random number (u for both), so each has the right
distribution but they are tied together. Not "not cosine-weighted"."""
import numpy as np

from photonlab.stages.sampling import to_world

EXPECT = {"directions": "not independent"}


def ambient_occlusion(point, normal, hit_distance, n_rays, max_distance, rng):
    m = len(point)
    u = rng.random(m * n_rays)
    phi = 2 * np.pi * u
    local = np.stack([np.cos(phi) * np.sqrt(u), np.sin(phi) * np.sqrt(u), np.sqrt(1 - u)], axis=1)
    d = to_world(local, np.repeat(normal, n_rays, axis=0))
    t = np.asarray(hit_distance(np.repeat(point, n_rays, axis=0), d), dtype=float)
    return (~(t < max_distance)).reshape(m, n_rays).mean(axis=1)
