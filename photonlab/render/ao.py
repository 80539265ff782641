"""Ambient occlusion (slide "Ambient Occlusion"): a rendering trick, not a solution of the
rendering equation. The fraction of cosine-weighted rays from x that travel a maximum
distance without hitting anything,

    AO(x) = (1 / N) Σ_i V(x, ω_i, d_max),    ω_i ~ cos θ / π,

shades the surface as if it were lit by a uniform sky, darkening creases and contacts.
"""

import numpy as np

from ..geometry import scene_geometry
from ..stages.sampling import cosine_hemisphere, to_world
from ..stages.sampling import stratified_square


def ambient_occlusion(scene, point, normal, rng, n_rays=16, max_distance=None):
    """Unoccluded fraction of cosine-weighted rays within ``max_distance``.

    Parameters
    ----------
    scene : Scene
    point, normal : ndarray of shape (m, 3)
    rng : numpy.random.Generator
    n_rays : int
    max_distance : float, optional
        Occluders farther than this do not count; default a fifth of the scene's size.

    Returns
    -------
    ndarray of shape (m,)
        1 for a fully open point, 0 for a fully occluded one.
    """
    m = len(point)
    if m == 0:
        return np.zeros(0)
    if max_distance is None:
        max_distance = 0.2 * scene.scale
    st = stratified_square(m, n_rays, rng).reshape(-1, 2)
    nr = np.repeat(normal, n_rays, axis=0)
    d = to_world(cosine_hemisphere(st[:, 0], st[:, 1]), nr)
    o = scene_geometry(scene).offset_origin(np.repeat(point, n_rays, axis=0), nr, d)
    blocked = scene_geometry(scene).occluded(o, d, float(max_distance))
    return (~blocked).reshape(m, n_rays).mean(axis=1)
