"""The scene format: the built-in scenes carry the reference data, and malformed files get
one clear error naming the field."""

import json
from importlib import resources

import numpy as np
import pytest

from photonlab.errors import SceneError
from photonlab.scenes import load_scene, parse_scene


def builtin_json(name):
    return json.loads(resources.files("photonlab.scenes").joinpath("data", f"{name}.json").read_text())


def test_builtin_scenes_carry_the_reference_data():
    for name in ("cornell", "box"):
        data = builtin_json(name)
        scene = load_scene(name)
        n_quads = len(data["quads"])
        # Every quad is two triangles, plus the light's own quad (material "light").
        assert len(scene.triangles) == 2 * (n_quads + 1)
        q = np.array(data["quads"][0]["vertices"])
        assert np.allclose(scene.triangles[0], q[[0, 1, 2]]) and np.allclose(scene.triangles[1], q[[0, 2, 3]])
        light = scene.lights[0]
        assert np.allclose(light.radiance, data["light"]["radiance"])
        assert np.isclose(light.area, 130 * 105)
        assert np.allclose(light.normal, [0, -1, 0])
        assert np.isclose(scene.camera.fov_y_deg, 39.3077, atol=1e-3)
    box = load_scene("box")
    assert np.allclose(box.sphere_center, [[390, 100, 370], [170, 100, 190]])
    assert list(box.materials.ior[box.sphere_material]) == [0.0, 1.5]


def test_a_scene_file_works_like_a_builtin_name(tmp_path):
    path = tmp_path / "copy.json"
    path.write_text(json.dumps(builtin_json("box")))
    a, b = load_scene(str(path)), load_scene("box")
    assert np.array_equal(a.triangles, b.triangles)


def minimal():
    return {
        "materials": {"white": {"type": "diffuse", "reflectance": [0.5, 0.5, 0.5]}},
        "quads": [{"vertices": [[0, 0, 0], [1, 0, 0], [1, 0, 1], [0, 0, 1]], "material": "white"}],
        "lights": [{"type": "point", "position": [0.5, 1, 0.5], "flux": [1, 1, 1]}],
    }


@pytest.mark.parametrize("edit,where", [
    (lambda d: d["materials"]["white"].update(reflectance=[0.5, 0.5]), "materials.white.reflectance"),
    (lambda d: d["materials"]["white"].update(reflectance=[0.5, 2.0, 0.5]), "materials.white.reflectance[1]"),
    (lambda d: d["materials"]["white"].update(type="velvet"), "materials.white.type"),
    (lambda d: d["quads"][0].update(material="black"), "quads[0].material"),
    (lambda d: d["quads"][0].update(vertices=[[0, 0, 0], [1, 0, 0]]), "quads[0].vertices"),
    (lambda d: d["quads"][0].update(vertices=[[0, 0, 0], [1, 0, 0], [1, "x", 1], [0, 0, 1]]), "quads[0].vertices"),
    (lambda d: d["lights"][0].pop("flux"), "lights[0].flux"),
    (lambda d: d["lights"][0].update(flux=[1, float("nan"), 1]), "lights[0].flux[1]"),
    (lambda d: d["lights"][0].update(type="laser"), "lights[0].type"),
    (lambda d: d.update(lights=[]), "lights"),
    (lambda d: d.pop("materials"), "materials"),
    (lambda d: d.update(spheres=[{"center": [0, 0, 0], "radius": -1, "material": "white"}]), "spheres[0].radius"),
    (lambda d: d.update(camera={"position": [0, 0, 0], "direction": [0, 0, 0], "fov_deg": 40}), "camera.direction"),
    (lambda d: d.update(meshes=[{"material": "white", "vertices": [[0, 0, 0]], "faces": [[0, 1, 2]]}]), "meshes[0].faces"),
    (lambda d: d.update(materials={"m": {"type": "mixture", "diffuse": [0.9] * 3, "specular": [0.9] * 3}}),
     "materials.m"),
])
def test_malformed_scene_names_the_field(edit, where):
    data = minimal()
    edit(data)
    with pytest.raises(SceneError) as info:
        parse_scene(data, origin="test.json")
    assert f"test.json: {where}" in str(info.value), str(info.value)


def test_bad_files_and_names(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"materials": {')
    with pytest.raises(SceneError, match="not valid JSON at line 1"):
        load_scene(str(bad))
    with pytest.raises(SceneError, match="unknown scene 'nope'"):
        load_scene("nope")


def test_cli_reports_a_malformed_scene_without_traceback(tmp_path, capsys):
    from photonlab.cli import main

    data = minimal()
    data["quads"][0]["material"] = "black"
    path = tmp_path / "broken.json"
    path.write_text(json.dumps(data))
    assert main(["trace", str(path), "--global", "10", "--caustic", "0", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "quads[0].material" in err and "Traceback" not in err
