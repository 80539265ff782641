"""Lesson 06 -- the radiance estimate: fill in the function, then
``photonlab check radiance_estimate``."""

import numpy as np


def radiance_estimate(photon_map, position, normal, diffuse, k=50, max_radius=np.inf, filter="none", cone_k=1.0):
    """Reflected radiance ``L_r = Σ_p f_r Φ_p / (π r²)`` at diffuse surfaces, ``f_r = ρ / π``.

    ``photon_map.nearest(position, k, max_radius)`` gives the k nearest photons of each
    point as ``(dist2, index)`` arrays of shape (m, k), padded with ``inf`` / ``-1``;
    ``photon_map.direction`` and ``photon_map.power`` are the photons' directions of travel
    and RGB powers. ``r`` is the distance of the k-th photon, or ``max_radius`` when fewer
    than k lie inside it. Photons that arrived from behind the surface (``direction · n >
    0``) are left out of the sum. Filters weight each photon by its distance ``d_p``:

    - ``"none"``: ``w_p = 1``;
    - ``"cone"``: ``w_p = max(0, 1 − d_p / (k_f r)) / (1 − 2 / (3 k_f))``, ``k_f = cone_k``;
    - ``"gaussian"``: ``w_p = (1 − (1 − exp(−β d_p² / (2 r²))) / (1 − exp(−β))) / c`` with
      ``β = 1.953`` (Jensen, after Pavicic), divided by its mean over the disk,
      ``c = 1 − (1 − (2/β)(1 − exp(−β/2))) / (1 − exp(−β))``, so that a uniform photon
      density gives the true irradiance.

    Parameters
    ----------
    photon_map : photonlab.photonmap.PhotonMap
    position, normal : ndarray of shape (m, 3)
        The points and their unit surface normals, on the side the estimate is for.
    diffuse : ndarray of shape (m, 3)
        Diffuse albedo ρ at each point.
    k : int
        Photons per estimate.
    max_radius : float
        Only photons at distance ``<= max_radius`` count.
    filter : {"none", "cone", "gaussian"}
    cone_k : float
        The cone filter's constant ``k_f ≥ 1``.

    Returns
    -------
    ndarray of shape (m, 3)

    Notes
    -----
    A scene's photon map also knows its photons' normals (``photon_map.normal``, None
    otherwise). Then only the photons of the point's own surface count: those stored with
    the point's normal (``n_p · n > 0.9``, not a wall beside it) and on its tangent plane
    (``|(x_p − x) · n| ≤ 0.1 |x_p − x|``, not another sheet above it); the others are left
    out of the sum, though they still count among the k nearest. The irradiance alone, without ``ρ / π``, is
    :func:`photonlab.render.estimate.irradiance_estimate`.
    """
    raise NotImplementedError("radiance_estimate: sum the k nearest photons' power over the disk")
