"""The scene as arrays: what the tracer and the renderer read.

Every surface is either a triangle or a sphere. Triangles and spheres index a shared
material table, and each belongs to a named object (a quad of the scene file becomes one
object of two triangles). Materials follow the lecture's BRDF, ``f_r = w1 f_r,d + w2 f_r,s``:

- ``diffuse``  (M, 3): the albedo ``A_d`` of the diffuse component, RGB;
- ``specular`` (M, 3): the albedo ``A_s`` of the specular component (mirror or glossy);
- ``weights``  (M, 2): ``(w1, w2)``, the weights that choose a component, ``r·(w1 + w2) < w1``;
- ``exponent`` (M,):   the Phong exponent of a glossy lobe, ``inf`` for a perfect mirror;
- ``ior``      (M,):   index of refraction of a dielectric (glass), ``0`` for opaque surfaces.

A dielectric reflects with the Fresnel reflectance ``F`` and transmits ``1 - F``; nothing is
absorbed.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class Materials:
    """The material table, one row per material (see the module docstring)."""

    names: tuple
    kind: tuple
    diffuse: np.ndarray
    specular: np.ndarray
    weights: np.ndarray
    exponent: np.ndarray
    ior: np.ndarray

    def __post_init__(self):
        check_reflectance(self)

    def __len__(self):
        return len(self.names)

    @property
    def is_dielectric(self):
        """ndarray of shape (M,) bool: the material refracts (glass)."""
        return self.ior > 0

    @property
    def is_diffuse(self):
        """ndarray of shape (M,) bool: photons are stored on this material."""
        return self.diffuse.max(axis=1) > 0

    @property
    def is_specular(self):
        """ndarray of shape (M,) bool: mirror, glossy or glass; caustic photons aim here."""
        return (self.specular.max(axis=1) > 0) | self.is_dielectric


def check_reflectance(materials):
    """Refuse materials that reflect more than they receive; warn about those that reflect all.

    A surface with ``A_d + A_s > 1`` in a channel creates energy; one with exactly 1 never
    absorbs, so in a closed room of it (or between two such mirrors) a photon's path never
    ends by Russian roulette and only the tracer's bounce and ray limits stop it.

    Raises
    ------
    SceneError
        Naming the field, when a channel exceeds 1.
    """
    import warnings

    from ..errors import SceneError

    total = np.asarray(materials.diffuse, float) + np.asarray(materials.specular, float)
    for name, kind, a in zip(materials.names, materials.kind, total):
        where = f"materials.{name}" + ("" if kind == "mixture" else ".reflectance")
        what = "w1·diffuse + w2·specular" if kind == "mixture" else "the reflectance"
        if a.max() > 1 + 1e-9:
            raise SceneError(f"{where}: {what} is {a.max():g} in a channel, above 1, so the surface would "
                             "reflect more light than it receives; make every channel below 1")
        if a.max() >= 1.0:
            warnings.warn(f"{where}: {what} is 1 in a channel, so the surface never absorbs light; photons "
                          "between such surfaces bounce until the tracer's limits stop them. Use at most "
                          "0.99 (real mirrors reflect about 0.95)", RuntimeWarning, stacklevel=4)


@dataclass(frozen=True)
class PointLight:
    """An isotropic point light of RGB ``flux`` (W) at ``position`` (3,)."""

    position: np.ndarray
    flux: np.ndarray
    name: str = "point"


@dataclass(frozen=True)
class SpotLight:
    """A point light that emits uniformly into a cone of half-angle ``cutoff_deg``.

    ``flux`` is the RGB power leaving the light, all of it inside the cone.
    """

    position: np.ndarray
    axis: np.ndarray
    cutoff_deg: float
    flux: np.ndarray
    name: str = "spot"


@dataclass(frozen=True)
class SquareLight:
    """A one-sided Lambertian parallelogram ``corner + s·edge_u + t·edge_v``, s, t in [0, 1].

    It emits constant RGB ``radiance`` to the side of ``normal = edge_u × edge_v``; its flux
    is ``Φ = π · area · radiance``. ``material`` names the surface the light also is (photons
    that hit its back are stored there), or is ``None``.
    """

    corner: np.ndarray
    edge_u: np.ndarray
    edge_v: np.ndarray
    radiance: np.ndarray
    material: str | None = None
    name: str = "area"

    @property
    def area(self):
        return float(np.linalg.norm(np.cross(self.edge_u, self.edge_v)))

    @property
    def normal(self):
        n = np.cross(self.edge_u, self.edge_v)
        return n / np.linalg.norm(n)

    @property
    def flux(self):
        return np.pi * self.area * self.radiance

    @property
    def vertices(self):
        """ndarray of shape (4, 3): the corners in order."""
        c, u, v = self.corner, self.edge_u, self.edge_v
        return np.array([c, c + u, c + u + v, c + v])


@dataclass(frozen=True)
class SunLight:
    """A directional light: parallel photons travelling along ``direction`` (unit, 3,).

    ``irradiance`` (3,) is the RGB power per unit area on a surface facing the sun. Photons
    start on a disk just outside the scene's bounding sphere, so the flux the scene receives
    is ``irradiance · π R²`` for that sphere's radius R.
    """

    direction: np.ndarray
    irradiance: np.ndarray
    name: str = "sun"


@dataclass(frozen=True)
class SkyLight:
    """A sky dome over the upper hemisphere (``up`` (3,) is the zenith).

    Uniform by default: RGB ``radiance`` from every direction above the horizon. With a
    ``distribution`` (a function of view directions (N, 3) -> RGB radiance (N, 3), such as
    :class:`photonlab.scenes.procedural.sky.PreethamSky`) the sky's radiance varies with
    direction wherever a ray leaves the scene, and ``radiance`` is its uniform equivalent
    (the constant radiance with the same horizontal irradiance), which photon emission
    uses. Photons enter through a disk of the scene's bounding sphere (radius R) from every
    downward direction, so the flux the scene receives is ``radiance · π R² · 2π``.
    """

    radiance: np.ndarray
    up: np.ndarray
    name: str = "sky"
    distribution: object = None

    def radiance_towards(self, direction):
        """Sky radiance seen along rays of travel ``direction`` (N, 3) that leave the scene."""
        above = direction @ self.up > 0
        if self.distribution is None:
            return np.outer(above, self.radiance)
        out = np.zeros((len(direction), 3))
        if above.any():
            out[above] = self.distribution(direction[above])
        return out

    def irradiance_at(self, scene, point, normal, rng, samples):
        """Sky irradiance ``∫ L V cos θ dω`` at points, by cosine-weighted shadow rays:
        ``E ≈ π · mean(L(ω) V(ω))`` (``π L`` times the open fraction for a uniform sky)."""
        from ..stages.sampling import stratified_square
        from ..stages.sampling import cosine_hemisphere, to_world

        m = len(point)
        # The sky's visibility varies over the whole hemisphere; fewer rays than this leave
        # salt-and-pepper noise on the ground next to objects.
        samples = max(samples, 16)
        st = stratified_square(m, samples, rng).reshape(-1, 2)
        nr = np.repeat(normal, samples, axis=0)
        d = to_world(cosine_hemisphere(st[:, 0], st[:, 1]), nr)
        o = scene.geometry.offset_origin(np.repeat(point, samples, axis=0), nr, d)
        hit = scene.geometry.intersect(o, d)
        open_sky = (~hit.hit) & (d @ self.up > 0)
        if self.distribution is None:
            return np.pi * np.outer(open_sky.reshape(m, samples).mean(axis=1), self.radiance)
        seen = self.radiance_towards(d) * open_sky[:, None]
        return np.pi * seen.reshape(m, samples, 3).mean(axis=1)


@dataclass(frozen=True)
class Camera:
    """A pinhole camera looking along ``direction`` with ``up`` (3,) vectors.

    ``fov_x_deg`` and ``fov_y_deg`` are the full horizontal and vertical fields of view.
    """

    position: np.ndarray
    direction: np.ndarray
    up: np.ndarray
    fov_x_deg: float
    fov_y_deg: float


@dataclass(frozen=True)
class Scene:
    """A scene as a structure of arrays.

    Attributes
    ----------
    name : str
    triangles : ndarray of shape (T, 3, 3)
        Vertex positions, ``triangles[i, j]`` is vertex j of triangle i.
    triangle_material, triangle_object : ndarray of shape (T,) int
    sphere_center : ndarray of shape (S, 3)
    sphere_radius, sphere_material, sphere_object : ndarray of shape (S,)
    objects : tuple of str
        The object names that ``*_object`` index.
    materials : Materials
    lights : tuple of lights
    camera : Camera or None
    units : str
    """

    name: str
    triangles: np.ndarray
    triangle_material: np.ndarray
    triangle_object: np.ndarray
    sphere_center: np.ndarray
    sphere_radius: np.ndarray
    sphere_material: np.ndarray
    sphere_object: np.ndarray
    objects: tuple
    materials: Materials
    lights: tuple
    camera: Camera | None = None
    units: str = ""
    _cache: dict = field(default_factory=dict, repr=False, compare=False)

    def __repr__(self):
        # A summary: the arrays of a fractal scene run to hundreds of thousands of rows.
        lights = ", ".join(type(light).__name__ for light in self.lights)
        return (f"Scene({self.name!r}: {len(self.triangles)} triangles, {len(self.sphere_radius)} spheres, "
                f"{len(self.materials)} materials ({', '.join(self.materials.names)}), lights [{lights}], "
                f"{'a camera' if self.camera is not None else 'no camera'})")

    @property
    def bounds(self):
        """ndarray of shape (2, 3): the axis-aligned box around every surface and light.

        Computed once: the photon tracer asks for it (through :attr:`scale`) in every batch,
        and a quarter of a million triangles take a while to scan. Scenes made with
        ``dataclasses.replace`` may share the cache with other lights, so the answer is
        kept together with the lights it was computed for.
        """
        cached = self._cache.get("bounds")
        if cached is None or cached[0] is not self.lights:
            cached = (self.lights, self._compute_bounds())
            self._cache["bounds"] = cached
        return cached[1].copy()

    def _compute_bounds(self):
        pts = [self.triangles.reshape(-1, 3)]
        if len(self.sphere_radius):
            r = self.sphere_radius[:, None]
            pts += [self.sphere_center - r, self.sphere_center + r]
        for light in self.lights:
            if isinstance(light, SquareLight):
                pts.append(light.vertices)
            elif isinstance(light, (PointLight, SpotLight)):
                pts.append(light.position[None])
        pts = np.concatenate([p for p in pts if len(p)]) if any(len(p) for p in pts) else np.zeros((1, 3))
        return np.array([pts.min(axis=0), pts.max(axis=0)])

    @property
    def bounding_sphere(self):
        """(center (3,), radius): a sphere around the whole scene."""
        lo, hi = self.bounds
        center = 0.5 * (lo + hi)
        return center, max(0.5 * float(np.linalg.norm(hi - lo)), 1e-9)

    @property
    def scale(self):
        """float: the scene's size, the diagonal of its bounds (ray offsets scale with it)."""
        return 2.0 * self.bounding_sphere[1]

    @property
    def geometry(self):
        """The ray-casting structure (built on first use, then cached)."""
        if "geometry" not in self._cache:
            from ..geometry import SceneGeometry

            self._cache["geometry"] = SceneGeometry(self)
        return self._cache["geometry"]

    def intersect(self, origin, direction, t_max=None):
        """Closest hit of each ray; see :meth:`photonlab.geometry.SceneGeometry.intersect`."""
        return self.geometry.intersect(origin, direction, t_max)

    def object_material(self, name):
        """The material index of the object called ``name``."""
        idx = self.objects.index(name)
        tri = np.flatnonzero(self.triangle_object == idx)
        if len(tri):
            return int(self.triangle_material[tri[0]])
        return int(self.sphere_material[np.flatnonzero(self.sphere_object == idx)[0]])

    @property
    def specular_bounding_spheres(self):
        """(centers (K, 3), radii (K,)): one sphere around each specular object.

        Caustic photons are aimed at these (the lecture's "projection map" done with
        bounding spheres).
        """
        spec = self.materials.is_specular
        centers, radii = [], []
        for obj in range(len(self.objects)):
            tri = self.triangle_object == obj
            if tri.any() and spec[self.triangle_material[tri]].any():
                pts = self.triangles[tri].reshape(-1, 3)
                c = 0.5 * (pts.min(axis=0) + pts.max(axis=0))
                centers.append(c)
                radii.append(float(np.linalg.norm(pts - c, axis=1).max()))
            sph = np.flatnonzero((self.sphere_object == obj) & spec[self.sphere_material])
            for s in sph:
                centers.append(self.sphere_center[s])
                radii.append(float(self.sphere_radius[s]))
        return np.array(centers, dtype=float).reshape(-1, 3), np.array(radii, dtype=float)
