"""The "Little Matterhorn": a fractal mountain in daylight (units: metres).

A diamond-square heightfield (:mod:`.fractal`) over a 12 km square is shaped into one
dominant peak: a radial profile with four faces and four ridges (a rounded pyramid, turned
so that its ridges run roughly NE, SE, SW, NW like the real one's), concave so that the
summit is steep and the foot gentle, on a broad massif in low rolling hills. The fractal
detail grows with the profile, so the rock is rough high up and the valley floors smooth.

The grid is denser near the peak (the coordinate ``u ∈ [−1, 1]`` maps to
``x = S (u + c u³) / (1 + c)``), so most of the ``resolution²·2`` triangles (259 200 by
default) are where the camera looks. Ground covers by altitude and slope, blended smoothly
(:func:`cover_weights`): snow on high, not too steep slopes, grey-brown rock, green-brown
meadow low down with patches of dark forest.

Lit by the sun of a summer afternoon at Zermatt (:mod:`.solar`: date, time, latitude,
longitude, UTC offset are options) and the clear sky of Preetham's model (:mod:`.sky`).
Scene axes: +y up, +x east, −z north.
"""

from __future__ import annotations

import math

import numpy as np

from . import daylight_scene, fractal, solar
from .options import check_options, daylight_options, integer, number

NAME = "matterhorn"
DEFAULTS = {"resolution": 360, "seed": 4478, "height": 2200.0, "time": "15:00", "date": "2026-08-15",
            "latitude": 45.98, "longitude": 7.66, "utc_offset": 2.0, "turbidity": 2.0, "sky": True}

HALF_SIZE = 6000.0   # m, half the side of the square of terrain
CAMERA_XZ = (2500.0, 4200.0)          # m
CAMERA_HEIGHT = 200.0                # m above the ground there
CAMERA_TARGET = (-300.0, 0.42, 0.0)  # x, y as a fraction of the peak's height, z
WARP = 1.5            # grid density: spacing at the centre is 1/(1 + 3·WARP) of that at the edge

#: The four ground covers; each triangle's reflectance is a smooth blend of them.
COVERS = {
    "snow": np.array([0.86, 0.88, 0.92]),
    "rock": np.array([0.24, 0.21, 0.18]),
    "meadow": np.array([0.13, 0.17, 0.07]),
    "forest": np.array([0.05, 0.08, 0.035]),
}
#: Distinct reflectances the blend is quantized to (one material each): enough that
#: neighbouring triangles differ by less than the eye resolves.
PALETTE_SIZE = 96
#: Standard deviation (grid cells) of the blur of the covers' weights over the grid.
GRID_BLUR = 1.5


def options(given):
    o = check_options(NAME, given, DEFAULTS)
    return {
        "resolution": integer(NAME, "resolution", o["resolution"], 8, 2048),
        "seed": integer(NAME, "seed", o["seed"], 0),
        "height": number(NAME, "height", o["height"], 100.0, 9000.0),
        **daylight_options(NAME, o),
    }


class Terrain:
    """The heightfield as a function of (x, z), so the camera can be placed above it."""

    #: The peak: summit (x, z), radius of its foot (m), rotation of its four faces (degrees).
    PEAK = (0.0, 0.0, 3000.0, 40.0)
    #: Lesser summits around it: (x, z, height as a fraction of the peak's, radius).
    NEIGHBOURS = ((-4300.0, -2600.0, 0.42, 2600.0), (3900.0, -3400.0, 0.36, 2400.0),
                  (-4800.0, 2600.0, 0.22, 2000.0), (4600.0, 1200.0, 0.25, 2200.0),
                  (300.0, -5200.0, 0.3, 2500.0))

    def __init__(self, seed, height):
        rng = np.random.default_rng(seed)
        self.detail = fractal.diamond_square(9, 0.64, rng)        # 513² over the whole square
        self.hills = fractal.fbm((128, 128), 0.9, rng, cutoff=6)  # broad, smooth undulation
        self.patches = fractal.fbm((256, 256), 0.8, rng, cutoff=24)  # where the forest grows (periodic)
        self.height = height

    @staticmethod
    def _sample(field, x, z):
        from scipy.ndimage import map_coordinates

        n = field.shape[0] - 1
        r = (np.asarray(z) / HALF_SIZE + 1) / 2 * n
        c = (np.asarray(x) / HALF_SIZE + 1) / 2 * n
        return map_coordinates(field, [r, c], order=1, mode="nearest")

    def forest_density(self, x, z):
        """A periodic fBm field repeating every 4 km, high where forest grows."""
        from scipy.ndimage import map_coordinates

        n = self.patches.shape[0]
        return map_coordinates(self.patches, [np.asarray(z) / 4000.0 * n, np.asarray(x) / 4000.0 * n],
                               order=1, mode="grid-wrap")

    @staticmethod
    def pyramid(x, z, cx, cz, radius, angle_deg, squareness=0.6, power=1.8):
        """A rounded four-faced pyramid in [0, 1]: 1 at (cx, cz), 0 beyond ``radius``."""
        a = math.radians(angle_deg)
        dx, dz = x - cx, z - cz
        xr, zr = dx * math.cos(a) - dz * math.sin(a), dx * math.sin(a) + dz * math.cos(a)
        r = ((1 - squareness) * np.hypot(xr, zr) + squareness * 1.2 * np.maximum(np.abs(xr), np.abs(zr))) / radius
        return np.clip(1 - r, 0, 1) ** power

    def profile(self, x, z):
        """The main peak's shape in [0, 1]."""
        cx, cz, radius, angle = self.PEAK
        return self.pyramid(x, z, cx, cz, radius, angle)

    def __call__(self, x, z):
        p = self.profile(x, z)
        d = self._sample(self.detail, x, z)
        hills = self._sample(self.hills, x, z)
        ranges = np.zeros_like(p)
        for cx, cz, frac, radius in self.NEIGHBOURS:
            ranges = np.maximum(ranges, frac * self.pyramid(x, z, cx, cz, radius, 10.0 + cx / 100, 0.3, 1.6))
        # A rim of ranges along the square's edge closes the valley, so that the horizon
        # is a ridge line against the sky wherever the camera looks.
        edge = np.clip((np.maximum(np.abs(x), np.abs(z)) / HALF_SIZE - 0.62) / 0.38, 0, 1)
        ranges = np.maximum(ranges, 0.4 * edge * edge * (3 - 2 * edge) * (0.8 + 0.4 * hills))
        mountain = np.maximum(p, ranges)
        # Ridged detail (sharp crests) on the mountains, plain fBm in the valleys.
        ridged = 0.5 - np.abs(d)
        m = np.clip(mountain / 0.4, 0, 1)
        rough = (0.04 + 0.26 * m) * ((1 - m) * d + m * ridged)
        return self.height * (mountain + rough + 0.04 * hills)


def _grid_axis(n):
    u = np.linspace(-1, 1, n + 1)
    return HALF_SIZE * (u + WARP * u ** 3) / (1 + WARP)


def _compact(vertices, faces):
    used = np.unique(faces)
    remap = np.full(len(vertices), -1, dtype=np.int64)
    remap[used] = np.arange(len(used))
    return vertices[used], remap[faces]


def _smoothstep(a, b, x):
    t = np.clip((x - a) / (b - a), 0.0, 1.0)
    return t * t * (3 - 2 * t)


def cover_weights(terrain, vertices, faces, height, grid=None):
    """Smooth weights of snow, rock, meadow and forest per triangle (they sum to 1).

    Altitude and slope decide, each through a smooth step, never a threshold: snow above
    a wandering snow line where the slope holds it (less on steep faces), meadow and forest
    below a wandering tree line on gentle slopes, forest where a fractal density field is
    high, bare rock everywhere else. Neighbouring triangles get nearly the same blend, so
    the ground covers fade into each other instead of forming per-triangle blocks.

    Parameters
    ----------
    terrain : Terrain
    vertices : ndarray of shape (V, 3)
    faces : ndarray of shape (F, 3) int
    height : float
        The peak's height (m); altitudes are fractions of it.
    grid : (int, int), optional
        The vertices are a grid of this shape (row-major): the weights are then blurred
        over about two grid cells before they are averaged per triangle, so that one
        steep triangle or one spike of the density field does not stand out as a block.

    Returns
    -------
    dict of str to ndarray of shape (F,)
    """
    # Weights at the vertices (with area-weighted vertex normals), averaged per triangle:
    # two triangles that share an edge share two of their three vertices' blends.
    tri = vertices[faces]
    face_n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    vn = np.zeros_like(vertices)
    for k in range(3):
        np.add.at(vn, faces[:, k], face_n)
    up = np.abs(vn[:, 1]) / np.maximum(np.linalg.norm(vn, axis=1), 1e-30)
    y = vertices[:, 1] / height
    cx, cz = vertices[:, 0], vertices[:, 2]
    # The snow line and the tree line wander with a fractal so they are not contour lines;
    # the tree line climbs gentle slopes and falls on steep ones.
    # The tree line rises and falls by a few hundred metres over kilometres (the hills'
    # field, smooth) and frays over tens of metres (the fine fractal).
    wobble = terrain._sample(terrain.detail.T, cx, cz)
    sway = terrain._sample(terrain.hills.T, cx, cz)
    snow = _smoothstep(0.44, 0.56, y + 0.06 * wobble + 0.08 * (up - 0.6))
    snow *= _smoothstep(0.30, 0.62, up)
    vegetation = 1 - _smoothstep(0.2, 0.28, y + 0.05 * wobble + 0.12 * sway - 0.1 * (up - 0.8))
    vegetation *= _smoothstep(0.5, 0.85, up)
    forest = vegetation * _smoothstep(0.0, 0.25, terrain.forest_density(cx, cz)) * _smoothstep(0.01, 0.05, y)
    meadow = vegetation - forest
    rest = 1 - snow
    at_vertex = {"snow": snow, "rock": rest * (1 - vegetation), "meadow": rest * meadow, "forest": rest * forest}
    if grid is not None:
        from scipy.ndimage import gaussian_filter

        at_vertex = {k: gaussian_filter(w.reshape(grid), GRID_BLUR, mode="nearest").ravel()
                     for k, w in at_vertex.items()}
    return {k: w[faces].mean(axis=1) for k, w in at_vertex.items()}


def quantize_colors(colors, k, seed):
    """``k`` representative colours (k-means) and each row's label.

    The scene format gives each mesh one material; a palette of ``k`` reflectances keeps a
    smooth blend to a few dozen materials.

    Parameters
    ----------
    colors : ndarray of shape (n, 3)
    k : int
    seed : int

    Returns
    -------
    centroids : ndarray of shape (k, 3)
    label : ndarray of shape (n,) int
    """
    from scipy.cluster.vq import kmeans2

    centroids, label = kmeans2(colors, _kmeans_pp(colors, k, seed), minit="matrix", iter=12)
    return centroids, label


def _kmeans_pp(colors, k, seed):
    """k-means++ seeding (Arthur and Vassilvitskii): each next centre is a colour drawn with
    probability proportional to its squared distance from the nearest centre so far.

    The same centres as ``kmeans2(colors, k, minit="++", seed=seed)`` (SciPy 1.17), which
    made the Matterhorn before. That one measures every colour against every centre so far
    at each step (k² n distances, 7 s for 250 000 colours and 96 centres); this keeps each
    colour's nearest distance and measures it against the newest centre only (k n), and
    draws from the same legacy ``RandomState(seed)``, so that the scene stays what it was.
    """
    from scipy.spatial.distance import cdist

    rs = np.random.RandomState(seed)
    init = np.empty((k, colors.shape[1]))
    init[0] = colors[rs.randint(len(colors))]
    d2 = cdist(init[:1], colors, metric="sqeuclidean")[0]
    for i in range(1, k):
        cumulative = (d2 / d2.sum()).cumsum()
        init[i] = colors[int(np.searchsorted(cumulative, rs.uniform()))]
        if i + 1 < k:
            np.minimum(d2, cdist(init[i:i + 1], colors, metric="sqeuclidean")[0], out=d2)
    return init


def build(resolution, seed, height, time, date, latitude, longitude, utc_offset, turbidity, sky):
    terrain = Terrain(seed, height)
    ax = _grid_axis(resolution)
    # Vertex (i, j) at x = ax[j], z = ax[i]; grid_faces walks i then j.
    zz, xx = np.meshgrid(ax, ax, indexing="ij")
    yy = terrain(xx, zz)
    vertices = np.stack([xx, yy, zz], axis=-1).reshape(-1, 3)
    faces = fractal.grid_faces(resolution, resolution)

    weights = cover_weights(terrain, vertices, faces, height, grid=zz.shape)
    albedo = sum(w[:, None] * COVERS[k] for k, w in weights.items())
    # Rock is not one grey: strata of lighter and darker stone, from a fractal field.
    strata = terrain._sample(terrain.detail, vertices[faces[:, 0], 0] * 0.37 + 900.0,
                             vertices[faces[:, 0], 2] * 0.37 - 400.0)
    albedo *= (1.0 + 0.25 * weights["rock"] * strata)[:, None]
    palette, label = quantize_colors(albedo, PALETTE_SIZE, seed)

    meshes, materials = [], {}
    for k, colour in enumerate(palette):
        sel = label == k
        if sel.any():
            name = f"ground{k:02d}"
            materials[name] = {"type": "diffuse", "reflectance": [round(float(c), 4) for c in colour]}
            v, f = _compact(vertices, faces[sel])
            meshes.append({"name": name, "object": "terrain", "material": name, "vertices": v, "faces": f})

    day = solar.daylight(date, time, latitude, longitude, utc_offset, turbidity, scene=NAME)
    # Camera: south-east of the peak, a little above the valley floor, looking up at the
    # summit so that the far terrain's edge (the horizon) is in the frame.
    cam_xz = np.array(CAMERA_XZ)
    ground = float(terrain(cam_xz[:1], cam_xz[1:])[0])
    position = np.array([cam_xz[0], ground + CAMERA_HEIGHT, cam_xz[1]])
    target = np.array([CAMERA_TARGET[0], CAMERA_TARGET[1] * height, CAMERA_TARGET[2]])
    direction = target - position
    direction /= np.linalg.norm(direction)
    options = {"resolution": resolution, "seed": seed, "height": height, "time": time, "date": date.isoformat(),
               "latitude": latitude, "longitude": longitude, "utc_offset": utc_offset, "turbidity": turbidity,
               "sky": sky}
    source = ("generated by photonlab.scenes.procedural.matterhorn: a diamond-square heightfield shaped into a "
              "four-faced peak")
    return daylight_scene(NAME, source, options, day, position, direction, 55.0, materials, meshes=meshes)
