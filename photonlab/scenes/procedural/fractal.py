"""Fractal heightfields and their triangulation: the geometry of the procedural scenes.

Two classic ways to make a fractal surface, both vectorized per *level* of detail (never
per vertex or per triangle):

- :func:`diamond_square`, the midpoint displacement of Fournier, Fussell and Carpenter
  (1982): start from the four corners of a (2^k + 1)² grid, then repeatedly set each square's
  centre (the *diamond* step) and each edge's midpoint (the *square* step) to the mean of
  its neighbours plus a random offset whose size shrinks by ``roughness`` per level;
- :func:`fbm`, fractional Brownian motion by spectral synthesis: white noise filtered to a
  power spectrum ``|k|^-(2H + 2)`` with the FFT. Every scale is there at once, the
  largest hills too (diamond-square's largest scale is its four random corners).

With ``roughness = 2^-H`` both give surfaces of Hurst exponent H (fractal dimension
``3 - H``): H near 1 is smooth and rolling, H near 0 is rough.

:func:`grid_faces` triangulates a (nu + 1) × (nv + 1) vertex grid with index arithmetic, and
:func:`displaced_patch` puts a heightfield on a (bilinear) quad, displaced along its normal.
"""

from __future__ import annotations

import numpy as np


def diamond_square(level, roughness=0.55, rng=None):
    """A (2^level + 1)² heightfield by the diamond-square algorithm.

    Parameters
    ----------
    level : int
        The grid has ``2**level`` cells per side.
    roughness : float
        Factor by which the random offsets shrink per level, ``2^-H`` for Hurst exponent H.
    rng : numpy.random.Generator or int

    Returns
    -------
    ndarray of shape (2^level + 1, 2^level + 1)
        Heights with zero mean and maximum absolute value 1.
    """
    rng = np.random.default_rng(rng)
    n = 2 ** int(level)
    h = np.zeros((n + 1, n + 1))
    h[::n, ::n] = rng.standard_normal((2, 2))
    scale = 1.0
    step = n
    while step > 1:
        half = step // 2
        scale *= roughness
        # Diamond step: the centre of every square is the mean of its four corners.
        c = (h[:-1:step, :-1:step] + h[step::step, :-1:step] + h[:-1:step, step::step] + h[step::step, step::step])
        h[half::step, half::step] = 0.25 * c + scale * rng.standard_normal(c.shape)
        # Square step: every edge midpoint is the mean of its (three or four) neighbours,
        # the two ends of the edge and the centres of the squares on either side.
        for rows, cols in ((np.arange(0, n + 1, step), np.arange(half, n, step)),
                           (np.arange(half, n, step), np.arange(0, n + 1, step))):
            total = np.zeros((len(rows), len(cols)))
            count = np.zeros((len(rows), len(cols)))
            for dr, dc in ((-half, 0), (half, 0), (0, -half), (0, half)):
                r, c_ = rows + dr, cols + dc
                ok = ((r >= 0) & (r <= n))[:, None] & ((c_ >= 0) & (c_ <= n))[None, :]
                total += np.where(ok, h[np.clip(r, 0, n)][:, np.clip(c_, 0, n)], 0.0)
                count += ok
            h[np.ix_(rows, cols)] = total / count + scale * rng.standard_normal(total.shape)
        step = half
    return _normalized(h)


def fbm(shape, hurst=0.8, rng=None, cutoff=None):
    """Fractional Brownian motion on a grid by spectral synthesis (FFT).

    Parameters
    ----------
    shape : (int, int)
    hurst : float
        Hurst exponent H in (0, 1]; the amplitude spectrum falls as ``|k|^-(H + 1)``.
    rng : numpy.random.Generator or int
    cutoff : float, optional
        Drop frequencies above this many cycles per grid (smoother surface).

    Returns
    -------
    ndarray of shape ``shape``
        Heights with zero mean and maximum absolute value 1 (periodic in both directions).
    """
    rng = np.random.default_rng(rng)
    white = np.fft.rfft2(rng.standard_normal(shape))
    ky = np.fft.fftfreq(shape[0])[:, None] * shape[0]
    kx = np.fft.rfftfreq(shape[1])[None, :] * shape[1]
    k = np.hypot(kx, ky)
    k[0, 0] = 1.0
    amp = k ** -(hurst + 1.0)
    amp[0, 0] = 0.0
    if cutoff is not None:
        amp[k > cutoff] = 0.0
    return _normalized(np.fft.irfft2(white * amp, s=shape))


def _normalized(h):
    h = h - h.mean()
    peak = np.abs(h).max()
    return h / peak if peak > 0 else h


def resample(h, shape):
    """Bilinear resampling of a heightfield onto a grid of ``shape`` points spanning it.

    Separable: each output row blends two input rows, then each output column two of those
    columns. (This was ``scipy.ndimage.map_coordinates(order=1)``, the same numbers to the
    last bit or two; importing ``scipy.ndimage`` took 0.4 s of loading the fractal Box.)

    Parameters
    ----------
    h : ndarray of shape (m, n)
    shape : (int, int)

    Returns
    -------
    ndarray of shape ``shape``
        ``h`` at ``shape[0]`` evenly spaced rows and ``shape[1]`` evenly spaced columns
        from its first to its last (its corners stay where they are).
    """
    if h.shape == tuple(shape):
        return h.copy()
    i, fr = _linear_weights(h.shape[0], shape[0])
    j, fc = _linear_weights(h.shape[1], shape[1])
    i1 = np.minimum(i + 1, h.shape[0] - 1)
    j1 = np.minimum(j + 1, h.shape[1] - 1)
    rows = h[i] * (1.0 - fr)[:, None] + h[i1] * fr[:, None]
    return rows[:, j] * (1.0 - fc) + rows[:, j1] * fc


def _linear_weights(n_in, n_out):
    """For ``n_out`` evenly spaced points over ``0 .. n_in - 1``: the sample below each and
    the fraction of the way to the next."""
    x = np.linspace(0, n_in - 1, n_out)
    i = np.minimum(np.floor(x).astype(np.int64), max(n_in - 2, 0))
    return i, x - i


def heightfield(nu, nv, roughness=0.55, rng=None):
    """A diamond-square heightfield sampled on (nu + 1) × (nv + 1) points.

    The fractal is made on the smallest (2^k + 1)² grid with ``2^k >= max(nu, nv)`` and
    resampled, so one seed gives the same surface at every resolution.
    """
    level = max(1, int(np.ceil(np.log2(max(nu, nv, 2)))))
    return resample(diamond_square(level, roughness, rng), (nu + 1, nv + 1))


def fbm_heightfield(nu, nv, hurst=1.0, rng=None, grid=256):
    """An fBm heightfield (:func:`fbm`) sampled on (nu + 1) × (nv + 1) points.

    The surface is made on a ``max(grid, nu, nv)``² periodic grid and resampled, so one
    seed gives the same hills at every resolution up to ``grid`` cells. Only the
    frequencies the mesh can hold are kept, up to ``min(nu, nv) / 2`` cycles (its Nyquist
    limit; finer ones would alias into a per-vertex noise that shades as grain), and at
    most ``grid / 4``: a mesh finer than ``grid / 2`` cells is a smoother triangulation of
    the same surface (smaller facets), not one with more crumples.

    Parameters
    ----------
    nu, nv : int
        Cells of the mesh along its two sides.
    hurst : float
        Hurst exponent H of :func:`fbm`.
    rng : numpy.random.Generator or int
    grid : int
        Points per side of the synthesis grid at least.

    Returns
    -------
    ndarray of shape (nu + 1, nv + 1)
        Heights with maximum absolute value at most 1.
    """
    m = max(int(grid), nu, nv)
    return resample(fbm((m, m), hurst, rng, cutoff=max(1.0, min(nu, nv, m / 2) / 2)), (nu + 1, nv + 1))


def grid_faces(nu, nv):
    """Triangles of a (nu + 1) × (nv + 1) vertex grid (vertex ``(i, j)`` is ``i·(nv + 1) + j``).

    Each cell ``(i, j)`` gives the triangles (a, b, c) and (a, c, d) with ``a = (i, j)``,
    ``b = (i + 1, j)``, ``c = (i + 1, j + 1)``, ``d = (i, j + 1)``: the quad split of the
    scene format, so a flat patch keeps the winding (and normal) of the quad it replaces.

    Returns
    -------
    ndarray of shape (2·nu·nv, 3) int64
    """
    i, j = np.meshgrid(np.arange(nu), np.arange(nv), indexing="ij")
    a = (i * (nv + 1) + j).ravel()
    b, c, d = a + (nv + 1), a + (nv + 2), a + 1
    return np.stack([np.stack([a, b, c], axis=1), np.stack([a, c, d], axis=1)], axis=1).reshape(-1, 3)


def bilinear_grid(quad, nu, nv):
    """Points of the bilinear patch through the quad's corners (4, 3), on a (nu + 1) × (nv + 1) grid.

    ``u`` runs from ``quad[0]`` to ``quad[1]``, ``v`` from ``quad[0]`` to ``quad[3]``.

    Returns
    -------
    points : ndarray of shape (nu + 1, nv + 1, 3)
    u, v : ndarray of shape (nu + 1, nv + 1)
    """
    q = np.asarray(quad, dtype=float)
    u, v = np.meshgrid(np.linspace(0, 1, nu + 1), np.linspace(0, 1, nv + 1), indexing="ij")
    w = [(1 - u) * (1 - v), u * (1 - v), u * v, (1 - u) * v]
    points = sum(wi[..., None] * qi for wi, qi in zip(w, q))
    return points, u, v


def edge_taper(u, v, margin=0.08):
    """1 inside the unit square, falling smoothly to 0 within ``margin`` of its edges."""
    def ramp(x):
        t = np.clip(x / margin, 0.0, 1.0)
        return t * t * (3 - 2 * t)

    return ramp(u) * ramp(1 - u) * ramp(v) * ramp(1 - v)


def displaced_patch(quad, nu, nv, displacement, normal=None):
    """A quad replaced by a grid mesh displaced along the quad's normal.

    Parameters
    ----------
    quad : array of shape (4, 3)
        Corners in the scene format's order.
    nu, nv : int
        Cells along ``quad[0] → quad[1]`` and ``quad[0] → quad[3]``.
    displacement : ndarray of shape (nu + 1, nv + 1)
        Offsets along the normal, in scene units.
    normal : array of shape (3,), optional
        The direction to displace along; the quad's unit normal ``(q2 - q0) × (q3 - q1)``
        by default.

    Returns
    -------
    vertices : ndarray of shape ((nu + 1)(nv + 1), 3)
    faces : ndarray of shape (2·nu·nv, 3) int64
    """
    q = np.asarray(quad, dtype=float)
    if normal is None:
        normal = np.cross(q[2] - q[0], q[3] - q[1])
    normal = np.asarray(normal, dtype=float) / np.linalg.norm(normal)
    points, _, _ = bilinear_grid(q, nu, nv)
    points = points + displacement[..., None] * normal
    return points.reshape(-1, 3), grid_faces(nu, nv)


def box_mesh(lo, hi):
    """A closed axis-aligned box as 8 vertices and 12 outward-facing triangles."""
    lo, hi = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
    corners = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], dtype=float)
    vertices = lo + corners * (hi - lo)
    # Vertex index = 4x + 2y + z; each face as a quad wound counter-clockwise from outside.
    quads = np.array([[0, 1, 3, 2], [4, 6, 7, 5],      # x = lo, x = hi
                      [0, 4, 5, 1], [2, 3, 7, 6],      # y = lo, y = hi
                      [0, 2, 6, 4], [1, 5, 7, 3]])     # z = lo, z = hi
    faces = np.concatenate([quads[:, [0, 1, 2]], quads[:, [0, 2, 3]]])
    return vertices, faces


def merge_meshes(parts):
    """Concatenate (vertices, faces) pairs into one mesh."""
    vertices, faces, offset = [], [], 0
    for v, f in parts:
        vertices.append(np.asarray(v, dtype=float))
        faces.append(np.asarray(f, dtype=np.int64) + offset)
        offset += len(v)
    if not vertices:
        return np.zeros((0, 3)), np.zeros((0, 3), np.int64)
    return np.concatenate(vertices), np.concatenate(faces)


def cylinder_mesh(base, axis_height, radius, segments=16):
    """A closed vertical cylinder (side and caps) from ``base`` (3,) up by ``axis_height``."""
    a = np.linspace(0, 2 * np.pi, segments, endpoint=False)
    ring = np.stack([radius * np.cos(a), np.zeros(segments), radius * np.sin(a)], axis=1)
    base = np.asarray(base, dtype=float)
    top = base + [0.0, axis_height, 0.0]
    vertices = np.concatenate([base + ring, top + ring, [base, top]])
    k = np.arange(segments)
    k1 = (k + 1) % segments
    side = np.concatenate([np.stack([k, k + segments, k1 + segments], 1), np.stack([k, k1 + segments, k1], 1)])
    bottom = np.stack([np.full(segments, 2 * segments), k, k1], 1)
    cap = np.stack([np.full(segments, 2 * segments + 1), k1 + segments, k + segments], 1)
    return vertices, np.concatenate([side, bottom, cap])
