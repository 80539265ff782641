"""Reading scene files: JSON in, a validated :class:`~photonlab.scenes.model.Scene` out.

Every check names the field that is wrong (``materials.red.reflectance``), what was expected
and what was found, so a malformed file gives one clear :class:`SceneError`, never a
traceback. The format is documented in ``docs/scene-format.md``.
"""

from __future__ import annotations

import json
import math
from importlib import resources
from pathlib import Path

import numpy as np

from ..errors import SceneError
from .model import Camera, Materials, PointLight, Scene, SkyLight, SpotLight, SquareLight, SunLight

_DATA = "data"


def builtin_scenes():
    """list of str: the names of the scenes shipped with photonlab."""
    files = resources.files(__package__).joinpath(_DATA).iterdir()
    return sorted(Path(str(f)).stem for f in files if str(f).endswith(".json"))


def load_scene(scene, **options):
    """Load a scene by built-in name or from a JSON file.

    Parameters
    ----------
    scene : str, path or Scene
        A built-in name (``"cornell"``, ``"box"``), a path to a ``.json`` scene file, or a
        :class:`Scene`, returned as it is.
    **options
        Passed to scene generators that take options (for example ``time="15:00"``).

    Returns
    -------
    Scene

    Raises
    ------
    SceneError
        If the name is unknown, the file cannot be read, or its content is malformed.
    """
    if isinstance(scene, Scene):
        return scene
    text = str(scene)
    if text in builtin_scenes():
        source = resources.files(__package__).joinpath(_DATA, text + ".json")
        return parse_scene(json.loads(source.read_text()), origin=f"built-in scene {text!r}")
    path = Path(text)
    if not path.exists():
        from . import generators

        if text in generators.GENERATED:
            return generators.GENERATED[text](**options)
        names = ", ".join(builtin_scenes() + sorted(generators.GENERATED))
        raise SceneError(
            f"unknown scene {text!r}: it is neither a built-in scene ({names}) nor an "
            "existing file. Give a built-in name or the path to a scene .json file."
        )
    try:
        data = json.loads(path.read_text())
    except json.JSONDecodeError as exc:
        raise SceneError(
            f"scene file {text}: not valid JSON at line {exc.lineno}, column {exc.colno}: "
            f"{exc.msg}. Fix the JSON syntax there."
        ) from None
    except OSError as exc:
        raise SceneError(f"scene file {text}: cannot be read ({exc.strerror}).") from None
    return parse_scene(data, origin=f"scene file {text}", base=path.parent)


class _Reader:
    """Typed access to the JSON tree, with errors that name the field."""

    def __init__(self, origin):
        self.origin = origin

    def fail(self, where, message):
        raise SceneError(f"{self.origin}: {where}: {message}")

    def get(self, obj, key, where, default=...):
        if not isinstance(obj, dict):
            self.fail(where, f"expected an object with the field {key!r}, got {_show(obj)}")
        if key not in obj:
            if default is ...:
                self.fail(f"{where}.{key}" if where else key, "this required field is missing")
            return default
        return obj[key]

    def number(self, value, where, low=-math.inf, high=math.inf, low_open=False):
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            self.fail(where, f"expected a finite number, got {_show(value)}")
        if value < low or value > high or (low_open and value == low):
            rng = f"({low}, {high}]" if low_open else f"[{low}, {high}]"
            self.fail(where, f"expected a number in {rng}, got {value}")
        return float(value)

    def vector(self, value, where, n=3, low=-math.inf, high=math.inf):
        if not isinstance(value, (list, tuple)) or len(value) != n:
            self.fail(where, f"expected a list of {n} numbers, got {_show(value)}")
        return np.array([self.number(v, f"{where}[{i}]", low, high) for i, v in enumerate(value)])

    def points(self, value, where, n=None):
        if isinstance(value, np.ndarray) and value.ndim == 2 and value.shape[1] == 3 \
                and (n is None or len(value) == n) and np.issubdtype(value.dtype, np.number):
            # Scenes built in memory pass arrays straight through.
            arr = value.astype(float)
            if not np.isfinite(arr).all():
                self.fail(where, "contains a value that is not a finite number")
            return arr
        if not isinstance(value, (list, tuple)) or (n is not None and len(value) != n):
            count = f"{n} " if n is not None else ""
            self.fail(where, f"expected a list of {count}[x, y, z] points, got {_show(value)}")
        try:
            arr = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            arr = None
        if arr is None or arr.ndim != 2 or arr.shape[1] != 3:
            for i, p in enumerate(value):
                self.vector(p, f"{where}[{i}]")
            self.fail(where, f"expected a list of [x, y, z] points, got {_show(value)}")
        if not np.isfinite(arr).all():
            self.fail(where, "contains a value that is not a finite number")
        return arr

    def unit(self, value, where):
        v = self.vector(value, where)
        norm = np.linalg.norm(v)
        if norm == 0:
            self.fail(where, "the direction is the zero vector; give a non-zero direction")
        return v / norm

    def text(self, value, where):
        if not isinstance(value, str) or not value:
            self.fail(where, f"expected a non-empty string, got {_show(value)}")
        return value


def _show(value):
    text = json.dumps(value) if not isinstance(value, np.ndarray) else repr(value)
    return text if len(text) < 60 else text[:57] + "..."


_MATERIAL_TYPES = ("diffuse", "mirror", "glossy", "dielectric", "glass", "mixture")


def _material(r, name, spec):
    where = f"materials.{name}"
    kind = r.text(r.get(spec, "type", where), f"{where}.type")
    zero = np.zeros(3)
    inf = math.inf
    if kind == "diffuse":
        rho = r.vector(r.get(spec, "reflectance", where), f"{where}.reflectance", 3, 0, 1)
        return kind, rho, zero, (1.0, 0.0), inf, 0.0
    if kind in ("mirror", "glossy"):
        rho = r.vector(r.get(spec, "reflectance", where), f"{where}.reflectance", 3, 0, 1)
        exp = inf
        if kind == "glossy":
            exp = r.number(r.get(spec, "exponent", where), f"{where}.exponent", 0, 1e6)
        return kind, zero, rho, (0.0, 1.0), exp, 0.0
    if kind in ("dielectric", "glass"):
        ior = r.number(r.get(spec, "ior", where, 1.5), f"{where}.ior", 1.0, 10.0, low_open=True)
        return "dielectric", zero, zero, (0.0, 0.0), inf, ior
    if kind == "mixture":
        d = r.vector(r.get(spec, "diffuse", where), f"{where}.diffuse", 3, 0, 1)
        s = r.vector(r.get(spec, "specular", where), f"{where}.specular", 3, 0, 1)
        w = r.vector(r.get(spec, "weights", where, [1.0, 1.0]), f"{where}.weights", 2, 0, math.inf)
        if w.sum() <= 0:
            r.fail(f"{where}.weights", "at least one weight must be positive")
        exp = r.get(spec, "exponent", where, None)
        exp = inf if exp is None else r.number(exp, f"{where}.exponent", 0, 1e6)
        # f_r = w1 f_r,d + w2 f_r,s: each component's albedo is its weight times its colour.
        a_d, a_s = w[0] * d, w[1] * s
        if (a_d + a_s).max() > 1 + 1e-9:
            r.fail(
                where,
                "w1·diffuse + w2·specular exceeds 1 in a channel, so the surface would reflect "
                "more light than it receives; lower the weights or the colours",
            )
        return kind, a_d, a_s, tuple(w), exp, 0.0
    r.fail(f"{where}.type", f"unknown material type {kind!r}; use one of {', '.join(_MATERIAL_TYPES)}")


_LIGHT_TYPES = ("area", "square", "point", "spot", "sun", "directional", "sky")


def _light(r, spec, where, materials):
    kind = r.text(r.get(spec, "type", where), f"{where}.type")
    # The reference files describe the light in words ("area (one-sided, ...)"): the first
    # word is the type.
    kind = kind.split()[0].strip("(,").lower()
    name = spec.get("name", kind) if isinstance(spec, dict) else kind
    if kind in ("area", "square"):
        quad = r.points(r.get(spec, "quad", where), f"{where}.quad", 4)
        radiance = r.vector(r.get(spec, "radiance", where), f"{where}.radiance", 3, 0)
        corner, edge_u, edge_v = quad[0], quad[1] - quad[0], quad[3] - quad[0]
        if np.linalg.norm(np.cross(edge_u, edge_v)) == 0:
            r.fail(f"{where}.quad", "the quad has zero area")
        material = spec.get("material", "light" if "light" in materials else None)
        if material is not None and material not in materials:
            r.fail(f"{where}.material", f"no material called {material!r} in materials")
        return SquareLight(corner, edge_u, edge_v, radiance, material, name)
    if kind == "point":
        pos = r.vector(r.get(spec, "position", where), f"{where}.position")
        return PointLight(pos, r.vector(r.get(spec, "flux", where), f"{where}.flux", 3, 0), name)
    if kind == "spot":
        pos = r.vector(r.get(spec, "position", where), f"{where}.position")
        axis = r.unit(r.get(spec, "direction", where), f"{where}.direction")
        cutoff = r.number(r.get(spec, "cutoff_deg", where), f"{where}.cutoff_deg", 0, 180, low_open=True)
        return SpotLight(pos, axis, cutoff, r.vector(r.get(spec, "flux", where), f"{where}.flux", 3, 0), name)
    if kind in ("sun", "directional"):
        d = r.unit(r.get(spec, "direction", where), f"{where}.direction")
        e = r.vector(r.get(spec, "irradiance", where), f"{where}.irradiance", 3, 0)
        return SunLight(d, e, name)
    if kind == "sky":
        up = r.unit(r.get(spec, "up", where, [0.0, 1.0, 0.0]), f"{where}.up")
        return SkyLight(r.vector(r.get(spec, "radiance", where), f"{where}.radiance", 3, 0), up, name)
    r.fail(f"{where}.type", f"unknown light type {kind!r}; use one of {', '.join(_LIGHT_TYPES)}")


def _camera(r, spec):
    where = "camera"
    pos = r.vector(r.get(spec, "position", where), f"{where}.position")
    direction = r.unit(r.get(spec, "direction", where), f"{where}.direction")
    up = r.unit(r.get(spec, "up", where, [0.0, 1.0, 0.0]), f"{where}.up")
    if np.linalg.norm(np.cross(direction, up)) < 1e-9:
        r.fail(f"{where}.up", "up is parallel to the viewing direction; give another up vector")
    if "fov_deg" in spec:
        fx = fy = r.number(spec["fov_deg"], f"{where}.fov_deg", 0, 179, low_open=True)
    else:
        f = r.number(r.get(spec, "focal_length_m", where), f"{where}.focal_length_m", 0, math.inf, True)
        w = r.number(r.get(spec, "film_width_m", where), f"{where}.film_width_m", 0, math.inf, True)
        h = r.number(r.get(spec, "film_height_m", where, w), f"{where}.film_height_m", 0, math.inf, True)
        fx, fy = (math.degrees(2 * math.atan(0.5 * s / f)) for s in (w, h))
    return Camera(pos, direction, up, fx, fy)


def _mesh_arrays(r, spec, where, base):
    if "file" in spec:
        path = Path(r.text(spec["file"], f"{where}.file"))
        path = path if path.is_absolute() or base is None else base / path
        try:
            with np.load(path) as f:
                vertices, faces = f["vertices"], f["faces"]
        except (OSError, KeyError, ValueError) as exc:
            r.fail(f"{where}.file", f"cannot read mesh {path} ({exc}); it must be an .npz with "
                   "arrays 'vertices' (V, 3) and 'faces' (F, 3)")
    else:
        vertices = r.points(r.get(spec, "vertices", where), f"{where}.vertices")
        faces = r.get(spec, "faces", where)
    faces = np.asarray(faces)
    if faces.ndim != 2 or faces.shape[1] != 3 or not np.issubdtype(faces.dtype, np.integer):
        r.fail(f"{where}.faces", "expected a list of [i, j, k] integer vertex indices")
    vertices = np.asarray(vertices, dtype=float)
    if vertices.ndim != 2 or vertices.shape[1] != 3 or not np.isfinite(vertices).all():
        r.fail(f"{where}.vertices", "expected finite [x, y, z] vertex positions")
    if len(faces) and (faces.min() < 0 or faces.max() >= len(vertices)):
        r.fail(f"{where}.faces", f"a vertex index is outside 0..{len(vertices) - 1}")
    return vertices[faces]


def parse_scene(data, origin="scene", base=None):
    """Validate a scene's JSON tree and build its :class:`Scene`.

    Parameters
    ----------
    data : dict
        The parsed JSON.
    origin : str
        How to name the scene in error messages.
    base : Path, optional
        The folder that relative mesh file paths are read from.
    """
    r = _Reader(origin)
    if not isinstance(data, dict):
        r.fail("top level", f"expected a JSON object, got {_show(data)}")
    name = r.text(data.get("name", "scene"), "name")

    mat_specs = r.get(data, "materials", "")
    if not isinstance(mat_specs, dict) or not mat_specs:
        r.fail("materials", "expected an object mapping material names to materials")
    rows = [_material(r, key, spec) for key, spec in mat_specs.items()]
    names = tuple(mat_specs)
    materials = Materials(
        names=names,
        kind=tuple(row[0] for row in rows),
        diffuse=np.array([row[1] for row in rows], dtype=float),
        specular=np.array([row[2] for row in rows], dtype=float),
        weights=np.array([row[3] for row in rows], dtype=float),
        exponent=np.array([row[4] for row in rows], dtype=float),
        ior=np.array([row[5] for row in rows], dtype=float),
    )
    mat_index = {n: i for i, n in enumerate(names)}

    def material_of(spec, where):
        m = r.text(r.get(spec, "material", where), f"{where}.material")
        if m not in mat_index:
            r.fail(f"{where}.material", f"no material called {m!r}; defined: {', '.join(names)}")
        return mat_index[m]

    objects, tris, tri_mat, tri_obj = [], [], [], []

    def add_object(where, spec, default_name):
        obj_name = spec.get("name", default_name) if isinstance(spec, dict) else default_name
        objects.append(str(obj_name))
        return len(objects) - 1

    def add_triangles(t, mat, obj):
        tris.append(t)
        tri_mat.append(np.full(len(t), mat))
        tri_obj.append(np.full(len(t), obj))

    for key in ("quads", "triangles", "meshes", "spheres"):
        if key in data and not isinstance(data[key], list):
            r.fail(key, f"expected a list, got {_show(data[key])}")

    for i, spec in enumerate(data.get("quads", [])):
        where = f"quads[{i}]"
        v = r.points(r.get(spec, "vertices", where), f"{where}.vertices", 4)
        mat = material_of(spec, where)
        # The documented split: (v0, v1, v2) and (v0, v2, v3).
        add_triangles(np.array([[v[0], v[1], v[2]], [v[0], v[2], v[3]]]), mat, add_object(where, spec, where))
    for i, spec in enumerate(data.get("triangles", [])):
        where = f"triangles[{i}]"
        v = r.points(r.get(spec, "vertices", where), f"{where}.vertices", 3)
        add_triangles(v[None], material_of(spec, where), add_object(where, spec, where))
    for i, spec in enumerate(data.get("meshes", [])):
        where = f"meshes[{i}]"
        mat = material_of(spec, where)
        add_triangles(_mesh_arrays(r, spec, where, base), mat, add_object(where, spec, where))

    centers, radii, sph_mat, sph_obj = [], [], [], []
    for i, spec in enumerate(data.get("spheres", [])):
        where = f"spheres[{i}]"
        centers.append(r.vector(r.get(spec, "center", where), f"{where}.center"))
        radii.append(r.number(r.get(spec, "radius", where), f"{where}.radius", 0, math.inf, low_open=True))
        sph_mat.append(material_of(spec, where))
        sph_obj.append(add_object(where, spec, where))

    light_specs = data.get("lights")
    if light_specs is None:
        light_specs = [r.get(data, "light", "")] if "light" in data else []
    elif not isinstance(light_specs, list):
        r.fail("lights", "expected a list of lights")
    if not light_specs:
        r.fail("lights", "the scene has no light; add a 'light' object or a 'lights' list")
    single = "lights" not in data
    lights = []
    for i, spec in enumerate(light_specs):
        where = "light" if single else f"lights[{i}]"
        light = _light(r, spec, where, mat_index)
        lights.append(light)
        if isinstance(light, SquareLight) and light.material is not None:
            q = light.vertices
            add_triangles(np.array([[q[0], q[1], q[2]], [q[0], q[2], q[3]]]), mat_index[light.material],
                          add_object(where, {"name": light.name}, f"light{i}"))

    camera = _camera(r, data["camera"]) if "camera" in data else None
    triangles = np.concatenate(tris) if tris else np.zeros((0, 3, 3))
    return Scene(
        name=name,
        triangles=triangles,
        triangle_material=np.concatenate(tri_mat) if tris else np.zeros(0, int),
        triangle_object=np.concatenate(tri_obj) if tris else np.zeros(0, int),
        sphere_center=np.array(centers, dtype=float).reshape(-1, 3),
        sphere_radius=np.array(radii, dtype=float),
        sphere_material=np.array(sph_mat, dtype=int),
        sphere_object=np.array(sph_obj, dtype=int),
        objects=tuple(objects),
        materials=materials,
        lights=tuple(lights),
        camera=camera,
        units=str(data.get("units", "")),
    )
