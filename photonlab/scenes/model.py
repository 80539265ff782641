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
from functools import cached_property

import numpy as np

from ..stages.aiming import aim_at_spheres, aim_parallel, aim_parallel_each
from ..stages.sampling import cosine_hemisphere, stratified_grid, stratified_square, to_world, uniform_cone
from ..stages.sky_sampling import sky_table_pdf, sky_table_sample, tabulate_sky
from .walls import isotropic_density, open_density, open_side, touching_planes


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


class Light:
    """The interface every light shares; the tracer and the renderer call only this.

    A light is data (its fields) and four things the two passes ask of it:

    - :meth:`scene_flux`, the RGB power Φ it sends into the scene (photons are shared
      among lights in proportion to it);
    - :meth:`emit`, photons for the global pass, by the pipeline's emission stage
      (slide "Photon emission");
    - :meth:`emit_aimed`, photons aimed at the specular objects for the caustic pass
      (:mod:`photonlab.stages.aiming`), their power carrying the ``p / q`` correction;
    - :meth:`direct_irradiance`, the first integral of the rendering equation by shadow
      rays (slide "Direct illumination").

    ``scene`` and ``geom`` (the scene's ray caster, :func:`photonlab.geometry.scene_geometry`)
    are handed in by the caller, so the scenes layer imports nothing above it. The rest of
    the interface has defaults for lights that are not surfaces or a sky: no points in the
    scene's bounds, no surface (``material`` None), no radiance seen along rays. A new kind
    of light is one new subclass.
    """

    #: The material of the surface the light also is (its triangles in the scene), or None.
    material = None
    #: A light that rays leaving the scene see (the sky).
    environment = False

    def scene_flux(self, scene):
        """ndarray of shape (3,): the RGB flux Φ (W) the light sends into ``scene``."""
        return np.asarray(self.flux, dtype=float)

    def emit(self, n, rng, stages, scene, geom):
        """``n`` photons of the global pass: origin, direction, power, each (n, 3).

        The power of the photons adds up to :meth:`scene_flux` (``Φ / n`` each, the slide's
        photon power). ``stages`` is the tracer's :class:`~photonlab.pipeline.Pipeline`.
        """
        raise NotImplementedError(f"{type(self).__name__} does not emit photons")

    def emit_aimed(self, n, rng, targets, scene, geom):
        """``n`` caustic photons aimed at ``targets`` = (centers (K, 3), radii (K,)), the
        specular objects' bounding spheres: origin, direction, power (n, 3), the power
        ``p / q · Φ / n`` for the light's own density p and the aiming density q."""
        raise NotImplementedError(f"{type(self).__name__} does not emit caustic photons")

    def direct_irradiance(self, point, normal, visible, n_samples, rng, stages, scene, geom):
        """Irradiance E (m, 3) from this light at shading points (m, 3) with unit normals.

        ``point`` is already off its surface; ``visible(origin (K, 3), direction (K, 3) unit,
        distance (K,)) -> (K,) bool`` casts the shadow rays from the origins it is given.
        ``n_samples`` is the shadow rays per point for lights that are sampled.
        """
        raise NotImplementedError(f"{type(self).__name__} gives no direct light")

    @property
    def extent(self):
        """ndarray of shape (k, 3): points of the light that the scene's bounds hold."""
        return np.zeros((0, 3))

    @property
    def triangles(self):
        """ndarray of shape (k, 3, 3): the light's own surface, if it is one."""
        return np.zeros((0, 3, 3))

    def radiance_seen(self, origin, direction, hit):
        """Radiance (N, 3) emitted towards rays whose first hit is ``hit``: none."""
        return np.zeros((len(direction), 3))

    def radiance_towards(self, direction):
        """Radiance (N, 3) seen along rays that leave the scene along ``direction``: none."""
        return np.zeros((len(direction), 3))


class _PointSource(Light):
    """What point and spot lights share: photons from one position, turned away from the
    walls the light lies on (:mod:`.walls`), and direct light ``I(ω) cos θ_x / r²``."""

    def density(self):
        """(density, key): the light's own density of directions (per steradian), a
        function of unit directions (m, 3), and a name for it in the walls' cache."""
        raise NotImplementedError

    @property
    def extent(self):
        return np.asarray(self.position, dtype=float)[None]

    def _into_open_side(self, origin, direction, power, scene, geom):
        # A light on a wall shines all of its flux into the open side (walls.open_side).
        origin, direction, w = open_side(scene, geom, self.position, direction, *self.density())
        return origin, direction, power * w[:, None]

    def emit_aimed(self, n, rng, targets, scene, geom):
        origin = np.broadcast_to(self.position, (n, 3)).copy()
        direction, q = aim_at_spheres(origin, *targets, rng)
        density = self.density()
        p = density[0](direction)
        if len(touching_planes(scene, geom, self.position)):
            # A light on a wall sends its whole flux into the open side (see open_side).
            p = open_density(scene, geom, self.position, direction, *density)
            origin, _, _ = open_side(scene, geom, self.position, direction, *density)
        return origin, direction, np.outer(p / q, self.scene_flux(scene) / n)

    def direct_irradiance(self, point, normal, visible, n_samples, rng, stages, scene, geom):
        m = len(point)
        d = self.position - point
        dist = np.linalg.norm(d, axis=1)
        w = d / dist[:, None]
        cos_x = np.einsum("ij,ij->i", w, normal)
        # Intensity over flux is the density of the light's directions; a light on a wall
        # shines all of its flux into the open side (walls.open_side).
        intensity = np.outer(open_density(scene, geom, self.position, -w, *self.density()), self.flux)
        ok = cos_x > 0
        g = np.zeros(m)
        if ok.any():
            g[ok] = visible(point[ok], w[ok], dist[ok]) * cos_x[ok] / dist[ok] ** 2
        return intensity * g[:, None]


@dataclass(frozen=True)
class PointLight(_PointSource):
    """An isotropic point light of RGB ``flux`` (W) at ``position`` (3,)."""

    position: np.ndarray
    flux: np.ndarray
    name: str = "point"

    def density(self):
        return isotropic_density, "isotropic"

    def emit(self, n, rng, stages, scene, geom):
        o, d, pw = stages.point_emission(self.position, self.scene_flux(scene), n, rng)
        return self._into_open_side(o, d, pw, scene, geom)


@dataclass(frozen=True)
class SpotLight(_PointSource):
    """A point light that emits uniformly into a cone of half-angle ``cutoff_deg``.

    ``flux`` is the RGB power leaving the light, all of it inside the cone.
    """

    position: np.ndarray
    axis: np.ndarray
    cutoff_deg: float
    flux: np.ndarray
    name: str = "spot"

    def density(self):
        """Uniform in the cone, ``1 / (2π (1 − cos θ_c))`` per steradian."""
        cos_cut = np.cos(np.radians(self.cutoff_deg))
        axis = self.axis

        def density(w):
            return np.where(w @ axis >= cos_cut, 1.0 / (2 * np.pi * (1 - cos_cut)), 0.0)
        return density, ("spot", tuple(np.asarray(axis, float)), float(self.cutoff_deg))

    def emit(self, n, rng, stages, scene, geom):
        o, d, pw = stages.spot_emission(self.position, self.axis, self.cutoff_deg, self.scene_flux(scene), n, rng)
        return self._into_open_side(o, d, pw, scene, geom)


@dataclass(frozen=True)
class SquareLight(Light):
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

    @property
    def extent(self):
        return self.vertices

    @property
    def triangles(self):
        """ndarray of shape (2, 3, 3): the quad as two triangles, if it is a surface."""
        if self.material is None:
            return super().triangles
        q = self.vertices
        return np.array([[q[0], q[1], q[2]], [q[0], q[2], q[3]]])

    def _off_the_quad(self, origin, direction, geom):
        # The quad may also be a surface (its material): start off it, on the side the
        # photon leaves into, or the first cast may find the light itself at t ≈ 0.
        return geom.offset_origin(origin, np.broadcast_to(self.normal, origin.shape), direction)

    def emit(self, n, rng, stages, scene, geom):
        o, d, pw = stages.square_emission(self.corner, self.edge_u, self.edge_v, self.flux, n, rng)
        return self._off_the_quad(o, d, geom), d, pw

    def emit_aimed(self, n, rng, targets, scene, geom):
        st = rng.random((n, 2))
        origin = self.corner + st[:, :1] * self.edge_u + st[:, 1:] * self.edge_v
        direction, q = aim_at_spheres(origin, *targets, rng)
        # The light's own density of directions: cos θ / π (Lambertian).
        p = np.maximum(direction @ self.normal, 0.0) / np.pi
        return self._off_the_quad(origin, direction, geom), direction, np.outer(p / q, self.flux / n)

    def direct_irradiance(self, point, normal, visible, n_samples, rng, stages, scene, geom):
        return stages.direct_irradiance(point, normal, self.corner, self.edge_u, self.edge_v, self.radiance,
                                        visible, n_samples, rng)

    def radiance_seen(self, origin, direction, hit):
        """Radiance ``L_e`` towards the rays whose first hit is this light's front."""
        out = np.zeros((len(direction), 3))
        n = self.normal
        denom = direction @ n
        with np.errstate(divide="ignore", invalid="ignore"):
            t = ((self.corner - origin) @ n) / denom
        p = origin + direction * t[:, None] - self.corner
        eu, ev = self.edge_u, self.edge_v
        s = p @ eu / (eu @ eu)
        r = p @ ev / (ev @ ev)
        # Within a hair of the first hit: the light itself, not a light behind a wall.
        sees = (denom < 0) & (s >= 0) & (s <= 1) & (r >= 0) & (r <= 1) & (t > 0)
        sees &= ~hit.hit | (t <= hit.t * (1 + 1e-6))
        out[sees] += self.radiance
        return out


@dataclass(frozen=True)
class SunLight(Light):
    """A directional light: parallel photons travelling along ``direction`` (unit, 3,).

    ``irradiance`` (3,) is the RGB power per unit area on a surface facing the sun. Photons
    start on a disk just outside the scene's bounding sphere, so the flux the scene receives
    is ``irradiance · π R²`` for that sphere's radius R.
    """

    direction: np.ndarray
    irradiance: np.ndarray
    name: str = "sun"

    def scene_flux(self, scene):
        return self.irradiance * np.pi * scene.bounding_sphere[1] ** 2

    def emit(self, n, rng, stages, scene, geom):
        c, r = scene.bounding_sphere
        return stages.sun_emission(self.direction, self.irradiance, c, r, n, rng)

    def emit_aimed(self, n, rng, targets, scene, geom):
        c, r = scene.bounding_sphere
        origin, w = aim_parallel(self.direction, c, r, *targets, n, rng)
        direction = np.broadcast_to(self.direction, (n, 3)).copy()
        return origin, direction, np.outer(w, self.scene_flux(scene) / n)

    def direct_irradiance(self, point, normal, visible, n_samples, rng, stages, scene, geom):
        """``E cos θ_x`` where the shadow ray towards the sun leaves the scene."""
        m = len(point)
        w = np.broadcast_to(-self.direction, (m, 3))
        cos_x = normal @ -self.direction
        ok = cos_x > 0
        g = np.zeros(m)
        if ok.any():
            far = np.full(int(ok.sum()), 4 * scene.scale)
            g[ok] = visible(point[ok], np.ascontiguousarray(w[ok]), far) * cos_x[ok]
        return g[:, None] * self.irradiance


@dataclass(frozen=True)
class SkyLight(Light):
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

    environment = True

    def scene_flux(self, scene):
        return self.radiance * np.pi * scene.bounding_sphere[1] ** 2 * 2 * np.pi

    def emit(self, n, rng, stages, scene, geom):
        c, r = scene.bounding_sphere
        return stages.sky_emission(self.radiance, self.up, c, r, n, rng)

    def emit_aimed(self, n, rng, targets, scene, geom):
        # The sky through mirrors and glass (L S+ D from the sky, as the Mies house's
        # glass and pool need): directions as the unaimed sky's, uniform over the downward
        # hemisphere, and for each one a start on the specular objects' projected disks.
        uv = rng.random((n, 2))
        direction = to_world(uniform_cone(uv[:, 0], uv[:, 1], 0.0), np.broadcast_to(-self.up, (n, 3)))
        c, r = scene.bounding_sphere
        origin, w = aim_parallel_each(direction, c, r, *targets, rng)
        return origin, direction, np.outer(w, self.scene_flux(scene) / n)

    def radiance_towards(self, direction):
        """Sky radiance seen along rays of travel ``direction`` (N, 3) that leave the scene."""
        above = direction @ self.up > 0
        if self.distribution is None:
            return np.outer(above, self.radiance)
        out = np.zeros((len(direction), 3))
        if above.any():
            out[above] = self.distribution(direction[above])
        return out

    @cached_property
    def sampling_table(self):
        """The :class:`~photonlab.stages.sky_sampling.SkyTable` of a varying sky (built once)."""
        return tabulate_sky(self.distribution, self.up)

    def direct_irradiance(self, point, normal, visible, n_samples, rng, stages, scene, geom):
        """Sky irradiance ``∫ L V cos θ dω`` at points, by shadow rays.

        A uniform sky: cosine-weighted rays, ``E ≈ π · mean(L V)`` (``π L`` times the open
        fraction). A varying sky: half the rays cosine-weighted, half drawn where the sky
        is bright (:mod:`photonlab.stages.sky_sampling`), every ray weighted by the balance
        heuristic of multiple importance sampling (Veach 1997):

            E ≈ Σ_k L(ω_k) V(ω_k) cos θ_k / (n_c cos θ_k / π + n_s p_sky(ω_k))

        over the ``n_c + n_s`` rays of both kinds: bright patches of sky (a low sun's
        glow) are found by the table, the directions the table neglects by the cosine.
        """
        m = len(point)
        # The sky's visibility varies over the whole hemisphere; fewer rays than this leave
        # salt-and-pepper noise on the ground next to objects.
        samples = max(n_samples, 16)
        if self.distribution is None:
            st = stratified_square(m, samples, rng).reshape(-1, 2)
            d = to_world(cosine_hemisphere(st[:, 0], st[:, 1]), np.repeat(normal, samples, axis=0))
            o = np.repeat(point, samples, axis=0)
            open_sky = visible(o, d, np.full(len(d), np.inf)) & (d @ self.up > 0)
            return np.pi * np.outer(open_sky.reshape(m, samples).mean(axis=1), self.radiance)
        n_c = samples // 2
        n_s = samples - n_c
        table = self.sampling_table
        # Each half on a grid of strata of its own (2 × 4 for 8 rays).
        st = stratified_grid(m, n_c, rng).reshape(-1, 2)
        d_c = to_world(cosine_hemisphere(st[:, 0], st[:, 1]), np.repeat(normal, n_c, axis=0))
        # A cosine-weighted ray below the horizon would only find the ground: mirrored up,
        # it looks at the sky (on a wall, every ray then does).
        d_c -= 2 * np.minimum(d_c @ self.up, 0.0)[:, None] * self.up
        st = stratified_grid(m, n_s, rng).reshape(-1, 2)
        d_s, _ = sky_table_sample(table, st[:, 0], st[:, 1])
        d = np.concatenate([d_c.reshape(m, n_c, 3), d_s.reshape(m, n_s, 3)], axis=1).reshape(-1, 3)
        n = np.repeat(normal, samples, axis=0)
        cos = np.einsum("ij,ij->i", d, n)
        lit = (cos > 0) & (d @ self.up > 0)
        o = np.repeat(point, samples, axis=0)
        lit[lit] = visible(o[lit], np.ascontiguousarray(d[lit]), np.full(int(lit.sum()), np.inf))
        d, cos, n = d[lit], cos[lit], n[lit]
        # The folded cosine density: the direction itself and its mirror image below the horizon.
        mirror = cos - 2 * (d @ self.up) * (n @ self.up)
        p_c = (cos + np.maximum(mirror, 0.0)) / np.pi
        f = np.zeros((len(lit), 3))
        f[lit] = self.distribution(d) * (cos / (n_c * p_c + n_s * sky_table_pdf(table, d)))[:, None]
        return f.reshape(m, samples, 3).sum(axis=1)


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
        pts += [light.extent for light in self.lights]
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
