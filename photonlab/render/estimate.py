"""The radiance estimate (Jensen): radiance from the k nearest photons.

Around a point x, find the k photons nearest to x within a maximum radius. If they lie on a
disk of radius r, the flux they carry per unit area is the irradiance, and reflected
radiance follows by the BRDF:

    L_r(x, ω) ≈ Σ_p f_r(x, ω_p, ω) · Φ_p / (π r²).

The estimate is biased (it blurs over the disk) but consistent: with more photons r shrinks
and the error goes to zero, and the error stays local to where photons are sparse.
For diffuse surfaces ``f_r = ρ / π`` and the sum is just the irradiance times ``ρ / π``.

Photons that arrived from behind the surface (``direction · n > 0``) lit the other side of
a thin wall and are left out; so are photons stored on a surface whose normal differs from
the estimate's (where a wall meets the floor, the disc would otherwise take in the floor's
photons), when the map knows its photons' normals. Photons off the tangent plane of x by more than ``PLANE_SLOPE`` times their
distance are left out too (Jensen's disc instead of a sphere): they lie on another sheet of
surface that faces the same way, such as the outside of a ceiling above the inside of a
floor, and would carry light through the wall. ``r`` is the distance to the k-th photon, or
the maximum radius when fewer than k lie inside it (as in Jensen's ``irradiance_estimate``).

Filters weight nearer photons more, sharpening caustic edges:

- cone (Jensen): ``w_p = 1 − d_p / (k_f r)``, the estimate divided by ``1 − 2 / (3 k_f)``,
  the weight's mean over the disk, so a constant irradiance is returned unchanged for every
  filter constant ``k_f ≥ 1``;
- Gaussian (Jensen, after Pavicic): ``w_p ∝ 1 − (1 − exp(−β d_p² / (2 r²))) / (1 − exp(−β))``
  with ``β = 1.953``. Jensen's constant ``α = 0.918`` does not make its mean over the disc
  one when the sum is divided by ``π r²`` (the mean is 0.531); the weight here is divided by
  its exact mean, ``1 − (1 − (2/β)(1 − e^{−β/2})) / (1 − e^{−β})``, instead.
"""

import numpy as np

GAUSS_BETA = 1.953
FILTERS = ("none", "cone", "gaussian")

#: A photon (or precomputed point) at ``x_p`` belongs to the surface at ``x`` with normal
#: ``n`` only if ``|(x_p − x)·n| ≤ PLANE_SLOPE · |x_p − x|``: it lies within about 6° of the
#: tangent plane. A sphere of radius R keeps every photon closer than ``0.2 R``; a parallel
#: sheet at distance h (the other side of a room) is taken only 10 h or more away sideways,
#: farther than any estimate that has photons of its own surface looks.
PLANE_SLOPE = 0.1


def on_surface(offset, normal):
    """Whether points at ``offset`` from x lie on x's own surface (see ``PLANE_SLOPE``).

    Parameters
    ----------
    offset : ndarray of shape (m, k, 3)
        ``x_p − x`` for k candidates of each of m points.
    normal : ndarray of shape (m, 3)

    Returns
    -------
    ndarray of shape (m, k) bool
    """
    height = np.abs(np.einsum("mkj,mj->mk", offset, normal))
    return height * height <= PLANE_SLOPE**2 * np.einsum("mkj,mkj->mk", offset, offset)


def filter_weights(dist2, r2, kind="none", cone_k=1.0):
    """Per-photon filter weights, normalised so a uniform photon density is unbiased.

    Parameters
    ----------
    dist2 : ndarray of shape (m, k)
        Squared distances of the photons to the estimate's point (``inf`` for padding).
    r2 : ndarray of shape (m,)
        Squared radius of the disk.
    kind : {"none", "cone", "gaussian"}
    cone_k : float
        The cone filter constant ``k_f ≥ 1``.

    Returns
    -------
    ndarray of shape (m, k)
    """
    if kind == "none":
        return np.ones_like(dist2)
    if kind == "cone":
        d = np.sqrt(dist2)
        r = np.sqrt(r2)[:, None]
        return np.maximum(0.0, 1.0 - d / (cone_k * r)) / (1.0 - 2.0 / (3.0 * cone_k))
    if kind == "gaussian":
        b = GAUSS_BETA
        e = 1.0 - np.exp(-b * dist2 / (2.0 * r2[:, None]))
        w = 1.0 - e / (1.0 - np.exp(-b))
        mean = 1.0 - (1.0 - (2.0 / b) * (1.0 - np.exp(-b / 2))) / (1.0 - np.exp(-b))
        return np.maximum(w, 0.0) / mean
    raise ValueError(f"unknown filter {kind!r}; use one of {', '.join(FILTERS)}")


def irradiance_estimate(photon_map, position, normal, k=50, max_radius=np.inf, filter="none", cone_k=1.0,
                        surface=None, unbiased=False):
    """Irradiance ``E = Σ_p w_p Φ_p / (π r²)`` from the k nearest photons.

    Jensen's sum takes all k photons, the k-th on the disc's rim among them. The disc is
    drawn to reach that photon, so it always holds it: on a uniform density the sum is
    ``k / (k − 1)`` times the irradiance (+2 % at k = 50). ``unbiased`` leaves the k-th photon
    out when the search found k (the k-nearest-neighbour density ``(k − 1) / (π r²)``, whose
    mean is the density); a disc of ``max_radius`` holding fewer is unbiased as it is.

    Parameters
    ----------
    photon_map : photonlab.photonmap.PhotonMap
    position : ndarray of shape (m, 3)
    normal : ndarray of shape (m, 3)
        Unit surface normals, on the side the estimate is for.
    k : int
    max_radius : float
    filter : {"none", "cone", "gaussian"}
    cone_k : float
    surface : ndarray of shape (m,) int, optional
        The object each point lies on; with a map that knows its photons' objects, only
        photons of the same object and on the point's tangent plane count.
    unbiased : bool
        Leave the k-th photon out of a full search's sum (see above).

    Returns
    -------
    irradiance : ndarray of shape (m, 3)
    radius : ndarray of shape (m,)
        The ``r`` of each estimate.
    """
    m = len(position)
    if len(photon_map) == 0 or m == 0:
        return np.zeros((m, 3)), np.full(m, max_radius if np.isfinite(max_radius) else 0.0)
    e = np.zeros((m, 3))
    radius = np.zeros(m)
    # Chunks keep the (chunk, k, 3) gathers of photon data in the cache: 2**16 photons per
    # chunk measured 1.4x faster than 2**21 on the Box's caustics (2**15 to 2**17 alike).
    step = max(1, (1 << 16) // k)
    for s in range(0, m, step):
        e[s:s + step], radius[s:s + step] = _estimate_chunk(
            photon_map, position[s:s + step], normal[s:s + step], k, max_radius, filter, cone_k,
            None if surface is None else surface[s:s + step], unbiased)
    return e, radius


def _estimate_chunk(photon_map, position, normal, k, max_radius, filter, cone_k, surface=None, unbiased=False):
    dist2, index = photon_map.nearest(position, k, max_radius, exact=False)
    found = index >= 0
    full = found[:, -1]
    far = np.where(found, dist2, -np.inf).max(axis=1)
    r2 = np.where(full | ~np.isfinite(max_radius), far, max_radius**2)
    r2 = np.where(r2 > 0, r2, np.inf)
    # Only the photons found enter the sum: the (point, photon) pairs, one row each (the
    # caustics map's discs hold about half of their k photons in the Box). Row by row, in
    # order, so that each point's photons are summed in the order they were found.
    # (take() gathers rows two to three times faster than fancy indexing.)
    pair = np.flatnonzero(found)
    point, slot = np.divmod(pair, found.shape[1])
    # The photons' 24-byte records, gathered once for the four fields read below.
    photons = photon_map.take(index.take(pair))
    n = normal.take(point, axis=0)
    # Photons from behind the surface lit its other side.
    use = np.einsum("ij,ij->i", photons.direction, n) < 0
    if photons.normal is not None:
        # A scene's photons know the surface they landed on: only those on the point's own
        # surface count, with its normal and on its tangent plane.
        use &= np.einsum("ij,ij->i", photons.normal, n) > 0.9
        use &= on_surface((photons.position - position.take(point, axis=0))[:, None, :], n)[:, 0]
    if surface is not None and photons.surface is not None:
        use &= photons.surface == surface.take(point)
    if unbiased and k > 1:
        # The photon the disc was drawn to reach: the last of a full search (nearest first).
        use &= ~(full[point] & (slot == k - 1))
    w = filter_weights(dist2.take(pair)[:, None], r2.take(point), filter, cone_k)[:, 0] * use
    weighted = w[:, None] * photons.power
    flux = np.column_stack([np.bincount(point, weights=weighted[:, c], minlength=len(position)) for c in range(3)])
    with np.errstate(invalid="ignore", divide="ignore"):
        e = flux / (np.pi * r2[:, None])
    e = np.where(np.isfinite(e), e, 0.0)
    return e, np.sqrt(np.where(np.isfinite(r2), r2, 0.0))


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
    e, _ = irradiance_estimate(photon_map, position, normal, k, max_radius, filter, cone_k)
    return diffuse / np.pi * e
