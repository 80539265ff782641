"""``photonlab show FILE.npz --html OUT.html``: an interactive page that works offline,
opened in a real headless browser (Chromium). Skipped where no Chromium is installed;
.ci/run installs one."""

import os
import re
import shutil
import subprocess

import numpy as np
import pytest

from photonlab.cli import main
from photonlab.io import save_photon_maps
from photonlab.tracer import trace_photons

BROWSER = next((shutil.which(b) for b in ("chromium", "chromium-browser", "google-chrome", "chrome")
                if shutil.which(b)), None)


@pytest.fixture(scope="module")
def page(tmp_path_factory):
    folder = tmp_path_factory.mktemp("html")
    maps = trace_photons("box", 4000, 1000, rng=3, record_paths=10)
    npz = folder / "box.npz"
    save_photon_maps(npz, maps, scene_source="box")
    out = folder / "box.html"
    assert main(["show", str(npz), "--html", str(out), "--paths"]) == 0
    return out


def test_page_is_one_self_contained_file(page):
    doc = page.read_text(encoding="utf-8")
    # Offline: nothing is loaded from elsewhere (no external scripts, styles, images, fetches).
    assert not re.search(r"""(src|href)\s*=\s*["']?(https?:|//)""", doc)
    assert "fetch(" not in doc and "import(" not in doc and "XMLHttpRequest" not in doc
    assert "global map: 4000 photons" not in doc  # labels are built by the script from the data
    assert '"count": 4000' in doc and '"count": 1000' in doc


def _chromium(args, tmp_path, timeout=60):
    cmd = [BROWSER, "--headless", "--no-sandbox", "--disable-gpu-sandbox", "--use-angle=swiftshader",
           "--enable-unsafe-swiftshader", "--no-first-run", "--disable-extensions",
           f"--user-data-dir={tmp_path / 'profile'}", "--window-size=640,480", "--virtual-time-budget=8000", *args]
    env = dict(os.environ)
    env.pop("DISPLAY", None)
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=env)


needs_browser = pytest.mark.skipif(BROWSER is None, reason="no Chromium installed (apt-get install chromium)")


@needs_browser
def test_page_draws_every_photon_in_a_browser(page, tmp_path):
    dom = _chromium(["--dump-dom", page.as_uri()], tmp_path).stdout
    body = re.search(r"<body[^>]*>", dom).group(0)
    assert 'data-ready="1"' in body, (body, dom[-2000:])
    assert "data-error" not in body
    assert 'data-drawn="5000"' in body
    assert "global map: 4000 photons" in dom and "caustic map: 1000 photons" in dom


@needs_browser
def test_view_turns_and_shows_the_scene(page, tmp_path):
    from skimage import io as skio
    from skimage.metrics import structural_similarity

    shots = {}
    for name, fragment in (("front", ""), ("turned", "#yaw=60&pitch=20")):
        png = tmp_path / f"{name}.png"
        _chromium([f"--screenshot={png}", page.as_uri() + fragment], tmp_path)
        assert png.exists(), f"Chromium wrote no screenshot for {name}"
        shots[name] = skio.imread(png)[..., :3].astype(float) / 255
    front = shots["front"]
    # Not blank: the red and the green wall of the Box, left and right, and bright photons.
    h, w, _ = front.shape
    left, right = front[h // 3: 2 * h // 3, w // 6: w // 4], front[h // 3: 2 * h // 3, -w // 4: -w // 6]
    assert left[..., 0].mean() > left[..., 1].mean() + 0.1, "red wall on the left"
    assert right[..., 1].mean() > right[..., 0].mean() + 0.05, "green wall on the right"
    assert front.std() > 0.1
    # Turning the view changes the picture substantially (SSIM well below 1).
    ssim = structural_similarity(front, shots["turned"], channel_axis=2, data_range=1.0)
    assert ssim < 0.8, ssim


def test_html_needs_a_photon_map_file(tmp_path, capsys):
    (tmp_path / "x.npz").write_bytes(b"")
    assert main(["show", str(tmp_path / "x.npz"), "--html", str(tmp_path / "x.html")]) == 2
    assert "empty" in capsys.readouterr().err
    assert not (tmp_path / "x.html").exists()
    assert main(["show", str(tmp_path / "x.npz"), "--html", str(tmp_path / "x.png")]) == 2


def test_notebook_uses_pyvistas_jupyter_backend(page, monkeypatch):
    """In a Jupyter kernel 'show' draws into the notebook with pyvista's backend, no window."""
    pytest.importorskip("pyvista")
    import photonlab.viewer as viewer

    seen = {}

    class FakePlotter:
        def show(self, **kw):
            seen.update(kw)
            return "view"

    monkeypatch.setattr(viewer, "in_notebook", lambda: True)
    monkeypatch.setattr(viewer, "photon_plotter", lambda *a, **kw: (seen.update(off_screen=kw["off_screen"]),
                                                                   FakePlotter())[1])
    monkeypatch.setattr(viewer, "display_problem", lambda: "no display")
    npz = page.with_suffix(".npz")
    assert viewer.show_photons(npz) == "view"
    assert seen["off_screen"] is True and seen["jupyter_backend"] in ("trame", "static")
    assert viewer.show_photons(npz, jupyter_backend="static") == "view" and seen["jupyter_backend"] == "static"


def test_stale_display_is_detected(monkeypatch):
    import photonlab.viewer as viewer

    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.setenv("DISPLAY", ":97")  # no X server has socket X97 here
    if os.path.exists("/tmp/.X11-unix/X97"):
        pytest.skip("a display :97 exists")
    assert "no X server answers" in viewer.display_problem()
    monkeypatch.setenv("DISPLAY", "nonsense")
    assert "not a display name" in viewer.display_problem()
    monkeypatch.delenv("DISPLAY")
    assert "not set" in viewer.display_problem()


def test_show_with_a_stale_display_fails_clearly(page, monkeypatch, capsys):
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.setenv("DISPLAY", ":97")
    if os.path.exists("/tmp/.X11-unix/X97"):
        pytest.skip("a display :97 exists")
    assert main(["show", str(page.with_suffix(".npz"))]) == 2
    err = capsys.readouterr().err
    assert "DISPLAY=:97" in err and "--screenshot" in err and "--html" in err


def test_sphere_tessellation_is_closed():
    from photonlab.viewer_html import sphere_triangles

    t = sphere_triangles(np.zeros(3), 2.0, 16, 8)
    assert t.shape == (2 * 16 * 8, 3, 3)
    assert np.allclose(np.linalg.norm(t, axis=2), 2.0)


def test_show_in_a_real_jupyter_kernel(page, tmp_path, monkeypatch):
    """'show_photons' in a notebook cell draws into the notebook (pyvista's static backend
    here, trame where installed), in a real kernel run by nbclient."""
    nbclient = pytest.importorskip("nbclient")
    nbformat = pytest.importorskip("nbformat")
    kernelspec = pytest.importorskip("ipykernel.kernelspec")
    import base64
    import io as _io

    from skimage import io as skio

    # A kernel spec of this very Python, so the test needs no Jupyter set-up of the machine.
    kernelspec.write_kernel_spec(path=str(tmp_path / "kernels" / "photonlab-test"))
    monkeypatch.setenv("JUPYTER_PATH", str(tmp_path))
    npz = page.with_suffix(".npz")
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell(
        f"import photonlab\nphotonlab.show_photons({str(npz)!r}, window_size=(400, 300), jupyter_backend='static')")]
    nbclient.NotebookClient(nb, timeout=180, kernel_name="photonlab-test",
                            resources={"metadata": {"path": str(tmp_path)}}).execute()
    images = [o["data"]["image/png"] for o in nb.cells[0].outputs if "image/png" in o.get("data", {})]
    assert images, nb.cells[0].outputs
    img = skio.imread(_io.BytesIO(base64.b64decode(images[0])))
    assert img.shape[:2] == (300, 400) and img.std() > 10


@pytest.mark.skipif(shutil.which("Xvfb") is None, reason="no Xvfb installed")
def test_a_live_display_is_not_called_stale(monkeypatch, tmp_path):
    import time

    import photonlab.viewer as viewer

    number = next(n for n in range(71, 99) if not os.path.exists(f"/tmp/.X11-unix/X{n}"))
    server = subprocess.Popen(["Xvfb", f":{number}", "-screen", "0", "640x480x24", "-nolisten", "tcp"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
        monkeypatch.setenv("DISPLAY", f":{number}")
        for _ in range(50):  # Xvfb takes a moment to listen
            if viewer.display_problem() is None:
                break
            time.sleep(0.1)
        assert viewer.display_problem() is None
    finally:
        server.terminate()
        server.wait(timeout=10)
    assert "no X server answers" in viewer.display_problem()
