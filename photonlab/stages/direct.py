"""Direct illumination from a square light (slide "Direct illumination"): the first integral of
the slide's rendering equation, estimated with stratified shadow rays.

For a light of radiance L_e and area A, sampled at points y_k with density 1 / A,

    E(x) = (A / N) Σ_k L_e V(x, y_k) cos θ_x cos θ_y / |x − y_k|².

The renderer calls this for every square light of a scene (``SquareLight.direct_irradiance``)
with ``visible`` casting the shadow rays in the scene; lesson 07 grades it with a callable.
"""

import numpy as np

from .sampling import stratified_square


def direct_irradiance(point, normal, corner, edge_u, edge_v, radiance, visible, n_samples, rng):
    """Irradiance from a square light at each point, by stratified shadow rays.

    The light is the parallelogram ``corner + s·edge_u + t·edge_v``, s, t in [0, 1], of area
    ``A = |edge_u × edge_v|``, emitting radiance ``L_e`` to the side of ``n_light = (edge_u ×
    edge_v) / A``. With N points y_k on it (density 1/A),

        E(x) = (A / N) Σ_k L_e V(x, y_k) cos θ_x cos θ_y / |x − y_k|²,

    ``cos θ_x = ω · n``, ``cos θ_y = −ω · n_light``, ``ω = (y − x) / |y − x|``; a sample with
    either cosine ≤ 0 contributes nothing. **Stratify** the samples: with ``s = ⌊√N⌋``,
    sample k < s² is one uniform point in cell ``(k mod s, k div s)`` of an s × s grid over
    (s, t), the rest are uniform over the light.

    Parameters
    ----------
    point, normal : ndarray of shape (m, 3)
        Shading points and their unit normals.
    corner, edge_u, edge_v : ndarray of shape (3,)
    radiance : ndarray of shape (3,)
        The light's RGB radiance L_e.
    visible : callable
        ``visible(origin (K, 3), direction (K, 3) unit, distance (K,)) -> (K,) bool``: True
        where nothing lies between ``origin`` and ``origin + distance · direction`` (the
        shadow ray; the caller takes care of offsets from the surface).
    n_samples : int
        Shadow rays per point.
    rng : numpy.random.Generator

    Returns
    -------
    ndarray of shape (m, 3)
        The direct irradiance E; the reflected radiance at a diffuse point is ρ/π · E.
    """
    m = len(point)
    st = stratified_square(m, n_samples, rng).reshape(-1, 2)
    p = np.repeat(point, n_samples, axis=0)
    nrm = np.repeat(normal, n_samples, axis=0)
    y = corner + st[:, :1] * edge_u + st[:, 1:] * edge_v
    cross = np.cross(edge_u, edge_v)
    area = np.linalg.norm(cross)
    n_light = cross / area
    d = y - p
    dist = np.linalg.norm(d, axis=1)
    w = d / dist[:, None]
    cos_x = np.einsum("ij,ij->i", w, nrm)
    cos_y = -(w @ n_light)
    ok = (cos_x > 0) & (cos_y > 0)
    g = np.zeros(len(p))
    if ok.any():
        vis = np.asarray(visible(p[ok], w[ok], dist[ok]), dtype=bool)
        g[ok] = vis * cos_x[ok] * cos_y[ok] / dist[ok] ** 2
    return (area / n_samples) * g.reshape(m, n_samples).sum(axis=1)[:, None] * np.asarray(radiance, float)
