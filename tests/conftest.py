"""Shared test scenes, built as JSON trees so the tests also exercise the scene loader."""

import numpy as np
import pytest

from photonlab.scenes import parse_scene


def quad(v0, v1, v2, v3, material, name=None):
    q = {"vertices": [list(map(float, v)) for v in (v0, v1, v2, v3)], "material": material}
    if name:
        q["name"] = name
    return q


def closed_box(albedo, light, size=1.0):
    """A closed cube [0, size]³ whose six walls have the given RGB albedo."""
    s = size
    c = [[0, 0, 0], [s, 0, 0], [s, s, 0], [0, s, 0], [0, 0, s], [s, 0, s], [s, s, s], [0, s, s]]
    faces = [(0, 1, 2, 3), (4, 5, 6, 7), (0, 1, 5, 4), (3, 2, 6, 7), (0, 3, 7, 4), (1, 2, 6, 5)]
    return parse_scene({
        "name": "closed_box",
        "materials": {"wall": {"type": "diffuse", "reflectance": list(map(float, albedo))}},
        "quads": [quad(*(c[i] for i in f), "wall") for f in faces],
        "lights": [light],
    })


def plane_with_point_light(height, flux, half_size=1000.0, albedo=0.5):
    """A large diffuse square at y = 0 and a point light ``height`` above its centre."""
    h = half_size
    return parse_scene({
        "name": "plane",
        "materials": {"floor": {"type": "diffuse", "reflectance": [albedo] * 3}},
        "quads": [quad([-h, 0, -h], [-h, 0, h], [h, 0, h], [h, 0, -h], "floor")],
        "lights": [{"type": "point", "position": [0.0, float(height), 0.0], "flux": list(map(float, flux))}],
    })


@pytest.fixture
def rng():
    return np.random.default_rng(12345)


#: Modules whose tests share an expensive module-level fixture (a render, every figure's
#: draft, an installed grader) or fixed resources (the hostile tests' folder, port and uid
#: range): under pytest-xdist all their tests run on one worker, so the fixture is made once.
SHARED_FIXTURE_MODULES = {
    "test_dask", "test_exercises", "test_figures", "test_hostile",
    "test_lesson_stubs", "test_scenes_procedural", "test_slides", "test_viewer", "test_viewer_html",
}


#: Modules whose module-level fixture is parametrised by scene, one expensive render per
#: scene: each scene's tests form their own group, so that the two workers render the
#: scenes side by side instead of one worker rendering both. Tests without the parameter
#: go with the scene they name.
PER_SCENE_MODULES = {"test_against_path_tracing": ("images", "box")}


def pytest_collection_modifyitems(config, items):
    for item in items:
        module = item.path.stem
        if module in PER_SCENE_MODULES:
            fixture, default = PER_SCENE_MODULES[module]
            params = getattr(getattr(item, "callspec", None), "params", {})
            # No brackets in the name: xdist reads a group after the last "@" only when no "]"
            # follows it.
            item.add_marker(pytest.mark.xdist_group(f"{module}-{params.get(fixture, default)}"))
        elif module in SHARED_FIXTURE_MODULES:
            item.add_marker(pytest.mark.xdist_group(module))
