"""The 3D photon viewer: screenshots that show the scene and the photons, paths, errors."""

import json
import subprocess
import sys
from importlib import resources
from pathlib import Path

import numpy as np
import pytest

pv = pytest.importorskip("pyvista")

from photonlab import viewer  # noqa: E402
from photonlab.errors import PhotonlabError  # noqa: E402
from photonlab.io import load_photon_maps, save_photon_maps  # noqa: E402
from photonlab.tracer import PhotonMaps, StoredPhotons, trace_photons  # noqa: E402

SIZE = (320, 240)


@pytest.fixture(scope="module")
def box_maps():
    return trace_photons("box", 4000, 1500, rng=0, record_paths=10)


@pytest.fixture(scope="module")
def box_npz(tmp_path_factory, box_maps):
    path = tmp_path_factory.mktemp("viewer") / "box.npz"
    save_photon_maps(path, box_maps, scene_source="box")
    return path


@pytest.fixture(scope="module")
def box_npz_no_paths(tmp_path_factory, box_maps):
    path = tmp_path_factory.mktemp("viewer") / "box_nopaths.npz"
    maps = PhotonMaps(box_maps.global_map, box_maps.caustic_map, box_maps.scene_name, 0, {})
    save_photon_maps(path, maps, scene_source="box")
    return path


def render(scene, maps, **kwargs):
    plotter = viewer.photon_plotter(scene, maps, window_size=SIZE, **kwargs)
    try:
        return np.asarray(plotter.screenshot(None, return_img=True))[..., :3].astype(int)
    finally:
        plotter.close()


def distinct_colors(img):
    return len(np.unique(img.reshape(-1, 3), axis=0))


def test_screenshot_is_written_and_not_blank(box_npz, tmp_path):
    out = tmp_path / "sub" / "view.png"
    viewer.show_photons(box_npz, screenshot=out, window_size=SIZE)
    assert out.exists()
    import matplotlib.image

    img = np.round(255 * matplotlib.image.imread(out)[..., :3]).astype(int)
    assert img.shape[:2] == (SIZE[1], SIZE[0])
    assert distinct_colors(img) > 500


def test_photons_change_the_picture_substantially(box_maps):
    empty = PhotonMaps(StoredPhotons.empty(), StoredPhotons.empty(), "box")
    with_photons = render("box", box_maps)
    without = render("box", empty)
    changed = np.abs(with_photons - without).max(axis=2) > 30
    # 5500 photons of a few pixels each cover a good part of the box's walls and floor.
    assert changed.mean() > 0.05


def test_caustic_photons_are_drawn_in_their_own_hue(box_maps):
    only_caustic = PhotonMaps(StoredPhotons.empty(), box_maps.caustic_map, "box")
    empty = PhotonMaps(StoredPhotons.empty(), StoredPhotons.empty(), "box")
    img, base = render("box", only_caustic), render("box", empty)
    changed = np.abs(img - base).max(axis=2) > 30
    assert changed.sum() > 100
    # The default tint is cyan: the changed pixels are bluer than they are red.
    r, b = img[changed][:, 0], img[changed][:, 2]
    assert np.median(b - r) > 40


def test_paths_are_drawn(box_npz):
    maps, source = load_photon_maps(box_npz)
    plotter = viewer.photon_plotter(source, maps, paths=True, window_size=SIZE)
    try:
        assert "global_paths" in plotter.actors and "caustic_paths" in plotter.actors
        lines = plotter.actors["global_paths"].mapper.dataset
        assert lines.n_lines == len(maps.paths["global"]["start"])
    finally:
        plotter.close()


def test_paths_option_on_file_without_paths_warns(box_npz_no_paths, tmp_path):
    out = tmp_path / "nopaths.png"
    with pytest.warns(UserWarning, match="--paths K"):
        viewer.show_photons(box_npz_no_paths, screenshot=out, paths=True, window_size=SIZE)
    assert out.exists()


def test_cli_show_writes_screenshot(box_npz, tmp_path, capsys):
    from photonlab.cli import main

    out = tmp_path / "cli.png"
    assert main(["show", str(box_npz), "--screenshot", str(out), "--paths", "--width", "200",
                 "--height", "150", "--max-photons", "1000"]) == 0
    assert out.exists()


def test_subsample_is_fixed_and_bounded():
    a, b = viewer._subsample(10_000, 300), viewer._subsample(10_000, 300)
    assert len(a) == 300 and np.array_equal(a, b) and len(np.unique(a)) == 300
    assert np.array_equal(viewer._subsample(50, 300), np.arange(50))


def test_photon_colors_are_normalised_and_robust_to_outliers():
    power = np.full((1000, 3), 1e-6)
    power[:, 0] = 2e-6
    power[0] = 1.0  # one outlier must not make every other photon black
    rgb = viewer.photon_colors(power)
    assert rgb.dtype == np.uint8 and rgb.shape == (1000, 3)
    assert rgb[1:, 0].min() == 255 and rgb[1:, 1].max() < 255
    assert viewer.photon_colors(np.zeros((3, 3))).max() == 0
    assert viewer.photon_colors(np.zeros((0, 3))).shape == (0, 3)


def test_missing_and_invalid_files_raise(tmp_path):
    with pytest.raises(PhotonlabError):
        viewer.show_photons(tmp_path / "missing.npz", screenshot=tmp_path / "x.png")
    bad = tmp_path / "bad.npz"
    bad.write_text("not a photon map")
    with pytest.raises(PhotonlabError):
        viewer.show_photons(bad, screenshot=tmp_path / "x.png")


def test_scene_that_cannot_be_loaded_raises(box_maps, tmp_path):
    path = tmp_path / "lost.npz"
    save_photon_maps(path, box_maps, scene_source="no_such_scene.json")
    with pytest.raises(PhotonlabError, match="cannot load the scene"):
        viewer.show_photons(path, screenshot=tmp_path / "x.png")


def test_relative_scene_file_is_found_next_to_the_npz(box_maps, tmp_path, monkeypatch):
    data = resources.files("photonlab.scenes").joinpath("data", "box.json").read_text()
    folder = tmp_path / "run"
    folder.mkdir()
    (folder / "myscene.json").write_text(json.dumps(json.loads(data)))
    save_photon_maps(folder / "maps.npz", box_maps, scene_source="myscene.json")
    monkeypatch.chdir(tmp_path)
    viewer.show_photons(folder / "maps.npz", screenshot=tmp_path / "rel.png", window_size=SIZE)
    assert (tmp_path / "rel.png").exists()


def test_no_display_and_no_screenshot_raises(box_npz, monkeypatch):
    monkeypatch.setattr(viewer, "_has_display", lambda: False)
    with pytest.raises(PhotonlabError, match="--screenshot out.png"):
        viewer.show_photons(box_npz)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="DISPLAY matters on Linux only")
def test_has_display_follows_the_environment(monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    assert not viewer._has_display()
    monkeypatch.setenv("DISPLAY", ":0")
    assert viewer._has_display()


def test_scene_without_camera_and_other_lights(tmp_path):
    from conftest import closed_box

    scene = closed_box([0.7, 0.5, 0.3], {"type": "point", "position": [0.5, 0.8, 0.5], "flux": [1.0, 1.0, 1.0]})
    maps = trace_photons(scene, 2000, 0, rng=1)
    img = render(scene, maps)
    assert distinct_colors(img) > 200


def test_importing_photonlab_does_not_import_pyvista():
    code = "import sys, photonlab, photonlab.viewer, photonlab.cli; print('pyvista' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         cwd=Path(__file__).resolve().parents[1])
    assert out.stdout.strip() == "False"


def test_unwritable_screenshot_raises(box_npz, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    with pytest.raises(PhotonlabError, match="cannot write the screenshot"):
        viewer.show_photons(box_npz, screenshot=blocker / "x.png", window_size=SIZE)

