"""Ambient occlusion in a scene: the stage :func:`photonlab.stages.ambient_occlusion.ambient_occlusion`
given the scene's rays.

    AO(x) = (1 / N) Σ_i V(x, ω_i, d_max),    ω_i ~ cos θ / π.
"""

import numpy as np

from ..geometry import scene_geometry


def scene_ambient_occlusion(scene, point, normal, rng, n_rays=16, max_distance=None, pipeline=None):
    """Unoccluded fraction of cosine-weighted rays within ``max_distance`` at points of a scene.

    Parameters
    ----------
    scene : Scene
    point, normal : ndarray of shape (m, 3)
        Points on surfaces and their unit normals, facing the side the rays leave into.
    rng : numpy.random.Generator
    n_rays : int
    max_distance : float, optional
        Occluders farther than this do not count; default a fifth of the scene's size.
    pipeline : photonlab.pipeline.Pipeline, optional
        Whose ``ambient_occlusion`` stage to call (the reference by default).

    Returns
    -------
    ndarray of shape (m,)
        1 for a fully open point, 0 for a fully occluded one.
    """
    from ..pipeline import Pipeline

    stage = (pipeline or Pipeline()).ambient_occlusion
    if len(point) == 0:
        return np.zeros(0)
    if max_distance is None:
        max_distance = 0.2 * scene.scale
    geom = scene_geometry(scene)
    # The rays leave on the normal's side, so one offset off the surface serves them all.
    origin = geom.offset_origin(point, normal, normal)

    def hit_distance(o, d):
        hit = geom.intersect(np.ascontiguousarray(o, dtype=float), np.ascontiguousarray(d, dtype=float))
        return np.where(hit.hit, hit.t, np.inf)

    return stage(origin, normal, hit_distance, int(n_rays), float(max_distance), rng)
