"""The default photon-mapped images against converged path tracing of the same scenes.

The references in ``tests/data`` are brute-force path traced at 4096 samples per pixel
(``python tests/data/make_references.py``); per 8 × 8 block their noise is about 1 %. The
photon-mapped image is the default quality at 64 × 64. It must agree:

- in the mean radiance of the whole image, within 3 %;
- in every 8 × 8 block within 10 %, leaving out the blocks that see the light (directly
  or in a mirror or through glass), where pixel coverage of a source hundreds of times
  brighter than the rest decides the value;
- in the caustic under the glass sphere: where it is and how bright.
"""

import functools
from pathlib import Path

import numpy as np
import pytest

from photonlab.render.renderer import render, settings_for

DATA = Path(__file__).parent / "data"


def block_means(img):
    return img.reshape(8, 8, 8, 8, 3).mean(axis=(1, 3)).sum(axis=-1)


@functools.lru_cache(maxsize=None)
def _photon_mapped(name):
    """(scene, render result) of a lecture scene at 64², default settings, seed 1: rendered once
    for every test of this module. One worker process: the two scenes render side by side on
    the suite's two xdist workers, and the image does not depend on the number of workers."""
    from photonlab.scenes import load_scene

    scene = load_scene(name)
    return scene, render(scene, settings_for("default", width=64, height=64, seed=1, workers=1))


@pytest.fixture(scope="module", params=["cornell", "box"])
def images(request):
    name = request.param
    ref = np.load(DATA / f"{name}_path_64.npz")
    pm = _photon_mapped(name)[1].image
    return name, pm, ref["image"], ref["light"]


def test_mean_radiance_within_3_percent(images):
    name, pm, pt, _ = images
    ratio = pm.mean() / pt.mean()
    assert abs(ratio - 1) < 0.03, f"{name}: photon map / path tracing = {ratio:.4f}"


def test_every_block_within_10_percent(images):
    name, pm, pt, light = images
    a, b = block_means(pm), block_means(pt)
    sees_light = light.reshape(8, 8, 8, 8).any(axis=(1, 3))
    rel = np.abs(a / b - 1)
    rel[sees_light] = 0
    worst = np.unravel_index(rel.argmax(), rel.shape)
    assert rel.max() < 0.10, f"{name}: block {worst} differs by {rel.max():.1%}"
    assert (~sees_light).sum() >= 48


def project(camera, point, size=64):
    f = camera.direction / np.linalg.norm(camera.direction)
    right = np.cross(f, camera.up)
    right /= np.linalg.norm(right)
    up = np.cross(right, f)
    d = point - camera.position
    x = (d @ right) / (d @ f) / np.tan(np.radians(camera.fov_x_deg) / 2)
    y = (d @ up) / (d @ f) / np.tan(np.radians(camera.fov_y_deg) / 2)
    return (1 - y) / 2 * size, (x + 1) / 2 * size  # row, column


def test_caustic_under_the_glass_sphere():
    scene, pm = _photon_mapped("box")
    ref = np.load(DATA / "box_path_64.npz")["image"]
    glass = scene.sphere_center[1]
    # The caustic lies on the floor around the point below the glass ball (offset a little
    # away from the light, which is higher and further back).
    row, col = project(scene.camera, glass * np.array([1, 0, 1]))
    r0, c0 = int(row) - 6, int(col) - 8
    win = (slice(r0, r0 + 12), slice(c0, c0 + 16))
    caustic = pm.terms["caustics"][win].sum(axis=-1)
    assert caustic.max() > 5 * np.median(pm.terms["caustics"].sum(axis=-1)), "no caustic under the glass ball"
    # Where: the brightest caustic pixel of the photon map is the brightest floor pixel of
    # the path-traced image, to within two pixels.
    lum_pt = ref[win].sum(axis=-1)
    p_pm = np.array(np.unravel_index(caustic.argmax(), caustic.shape))
    p_pt = np.array(np.unravel_index(lum_pt.argmax(), lum_pt.shape))
    assert np.abs(p_pm - p_pt).max() <= 2, (p_pm, p_pt)
    # How bright: the window's total radiance within 10 %.
    total_pm, total_pt = pm.image[win].sum(), ref[win].sum()
    assert abs(total_pm / total_pt - 1) < 0.10, total_pm / total_pt


@pytest.mark.slow
def test_the_figures_cornell_box_at_256_is_within_the_issue_bounds():
    """Issue 14: the default Cornell box at 256² (the figures' indirect light) within 1 % of
    converged path tracing in mean and 4 % in every 8 × 8 block (the blocks that see the
    light left out): no blotches, no banding. ``python -m photonlab.figures.accuracy``
    prints the same numbers. About 5 minutes of CPU."""
    from photonlab.figures.accuracy import BLOCK_BOUND, MEAN_BOUND, check

    r = check(seed=1)
    assert abs(r["mean_error"]) < MEAN_BOUND, r["mean_error"]
    assert r["worst"] < BLOCK_BOUND, (r["worst"], r["worst_block"], r["ref_noise_there"])
