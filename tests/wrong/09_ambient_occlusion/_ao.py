"""Ambient occlusion with switches for the typical mistakes (not a submission)."""
import numpy as np


def make(cosine=True, use_max=True, misses=True):
    def ambient_occlusion(point, normal, hit_distance, n_rays, max_distance, rng):
        from photonlab.stages.sampling import to_world

        m = len(point)
        u, v = rng.random((2, m * n_rays))
        z = np.sqrt(1 - u) if cosine else u
        r = np.sqrt(1 - z**2)
        local = np.column_stack([r * np.cos(2 * np.pi * v), r * np.sin(2 * np.pi * v), z])
        d = to_world(local, np.repeat(normal, n_rays, axis=0))
        t = np.asarray(hit_distance(np.repeat(point, n_rays, axis=0), d))
        hit = t < (max_distance if use_max else np.inf)
        return (~hit if misses else hit).reshape(m, n_rays).mean(axis=1)

    return ambient_occlusion
