"""Direct illumination (the first integral of the slide's rendering equation): light that
reaches a diffuse point straight from a light source, computed with shadow rays.

For a square light of radiance L_e and area A, sampled at points y with density 1 / A,

    L_direct(x) = (ρ / π) · (A / S) Σ_s L_e V(x, y_s) cos θ_x cos θ_y / |x − y_s|²,

with S samples stratified on an s × s grid over the light (less noise than S independent
samples). Point and spot lights give ``Φ / (4π)`` (or ``Φ / (2π (1 − cos θ_c))`` inside a
spot's cone) intensity over ``|x − y|²``; the sun gives ``E cos θ_x``.
"""

import numpy as np

from ..scenes.model import PointLight, SpotLight, SquareLight, SunLight
from ..stages.sampling import stratified_square  # noqa: F401  (re-exported)
from .surfaces import isotropic_density, open_density, spot_density


def _visible(scene, point, normal, to_light, distance):
    geom = scene.geometry
    origin = geom.offset_origin(point, normal, to_light)
    # Stop just short of the light so its own surface does not shadow it: a relative
    # margin, far above the rounding of t and far below any gap between a wall and a light.
    return ~geom.occluded(origin, to_light, distance * (1 - 1e-6))


def irradiance_direct(scene, point, normal, rng, light_samples=4, pipeline=None):
    """Irradiance from the lights at each point, shadow rays included.

    Parameters
    ----------
    scene : Scene
    point, normal : ndarray of shape (m, 3)
        Points on surfaces and their unit normals, facing the side to light.
    rng : numpy.random.Generator
    light_samples : int
        Shadow rays per point for each square light.
    pipeline : photonlab.pipeline.Pipeline, optional
        Whose ``direct_irradiance`` stage samples the square lights (the reference by default).

    Returns
    -------
    ndarray of shape (m, 3)
        Direct irradiance E; the reflected radiance at a diffuse point is ``ρ / π · E``.
    """
    m = len(point)
    e = np.zeros((m, 3))
    if m == 0:
        return e
    from ..pipeline import Pipeline

    stage = (pipeline or Pipeline()).direct_irradiance
    geom = scene.geometry
    # Shadow rays leave on the normal's side: one offset off the surface serves them all.
    origin = geom.offset_origin(point, normal, normal)

    def visible(o, w, dist):
        # Stop just short of the light so its own surface does not shadow it.
        return ~geom.occluded(np.ascontiguousarray(o, dtype=float), np.ascontiguousarray(w, dtype=float),
                              np.asarray(dist, dtype=float) * (1 - 1e-6))

    for light in scene.lights:
        if isinstance(light, SquareLight):
            e += stage(origin, normal, light.corner, light.edge_u, light.edge_v, light.radiance, visible,
                       light_samples, rng)
        elif isinstance(light, (PointLight, SpotLight)):
            d = light.position - point
            dist = np.linalg.norm(d, axis=1)
            w = d / dist[:, None]
            cos_x = np.einsum("ij,ij->i", w, normal)
            # Intensity over flux, the density of the light's directions; a light on a wall
            # shines all of its flux into the open side (surfaces.open_side).
            if isinstance(light, PointLight):
                density = (isotropic_density, "isotropic")
            else:
                density = spot_density(light)
            intensity = np.outer(open_density(scene, light.position, -w, *density), light.flux)
            ok = cos_x > 0
            g = np.zeros(m)
            if ok.any():
                g[ok] = _visible(scene, point[ok], normal[ok], w[ok], dist[ok]) * cos_x[ok] / dist[ok] ** 2
            e += intensity * g[:, None]
        elif isinstance(light, SunLight):
            w = np.broadcast_to(-light.direction, (m, 3))
            cos_x = normal @ -light.direction
            ok = cos_x > 0
            g = np.zeros(m)
            if ok.any():
                far = np.full(int(ok.sum()), 4 * scene.scale)
                g[ok] = _visible(scene, point[ok], normal[ok], np.ascontiguousarray(w[ok]), far) * cos_x[ok]
            e += g[:, None] * light.irradiance
        elif hasattr(light, "irradiance_at"):
            e += light.irradiance_at(scene, point, normal, rng, light_samples)
    return e
