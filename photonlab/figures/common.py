"""What the figure modules share: quality presets, timing, matplotlib set-up, projection.

Every figure is a pure function ``make_<name>(out_path, quality) -> dict`` that writes its
PNG (and perhaps sibling PNGs) and returns ``{"photons": ..., "seconds": ...}``. The helpers
here keep those functions short and alike.
"""

from __future__ import annotations

import time
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from ..errors import OptionError

QUALITIES = ("draft", "final")

#: Per quality: render size (px), photon counts for renders, and the renderer's preset.
#: Final uses the lecture's counts (the Box: 200 000 global, 50 000 caustic photons); draft
#: cuts everything so that every figure is made in well under three minutes.
PRESETS = {
    "draft": dict(size=112, render_quality="draft", n_global=20_000, n_caustic=5_000, dpi=70,
                  view_size=320, diagram_scale=0.5),
    "final": dict(size=512, render_quality="default", n_global=200_000, n_caustic=50_000, dpi=150,
                  view_size=640, diagram_scale=1.0),
}

#: Colours of the diagrams: one per photon fate, used consistently across figures.
COLORS = {
    "photon": "#e8a33d",      # incoming photons
    "stored": "#7b3fa0",
    "absorbed": "#555555",
    "reflected": "#2a7ab9",
    "transmitted": "#2ca02c",
    "specular": "#d62728",
    "diffuse": "#2a7ab9",
    "surface": "#333333",
    "light": "#f2c14e",
}


def preset(quality):
    """The settings of a quality name, or an :class:`OptionError` naming the valid ones."""
    if quality not in PRESETS:
        raise OptionError(f"unknown quality {quality!r}; use one of {', '.join(QUALITIES)}")
    return PRESETS[quality]


@contextmanager
def timer():
    """Measure the wall time of a ``with`` block: ``with timer() as t: ...; t["seconds"]``."""
    out = {"seconds": 0.0}
    t0 = time.perf_counter()
    try:
        yield out
    finally:
        out["seconds"] = time.perf_counter() - t0


def new_figure(width_in, height_in):
    """A matplotlib Figure on the Agg canvas, without pyplot's global state.

    Figures made this way are garbage-collected like any object: no ``plt.close`` to
    forget, and no display backend is ever touched (the machine has no display).
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width_in, height_in), layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def save_figure(fig, out_path, quality):
    """Write a diagram at the quality's resolution."""
    from ..io import atomic_write

    # Written and shrunk under a temporary name, then renamed: an interrupted run never
    # leaves a half-written figure in place of the committed one.
    with atomic_write(out_path) as tmp:
        fig.savefig(tmp, dpi=preset(quality)["dpi"], facecolor="white")
        fit_png(tmp)


#: Committed PNGs stay below this size (the repository keeps every version of them).
MAX_PNG_BYTES = 900_000


def fit_png(path, max_bytes=MAX_PNG_BYTES):
    """Re-save a PNG that is too large with an adaptive 256-colour palette.

    Dense point clouds and noisy renders compress badly as true colour; a dithered
    palette image of them looks the same and is a third of the size. Files already small
    enough are left alone.
    """
    from PIL import Image

    path = Path(path)
    if path.stat().st_size <= max_bytes:
        return
    with Image.open(path) as img:
        rgb = img.convert("RGB")
    rgb.quantize(colors=256, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.FLOYDSTEINBERG).save(
        path, optimize=True)


def sibling(out_path, suffix):
    """``figures/four_terms.png`` + ``direct`` -> ``figures/four_terms_direct.png``."""
    out_path = Path(out_path)
    return out_path.with_name(f"{out_path.stem}_{suffix}{out_path.suffix}")


def project(camera, points, width, height):
    """Pixel coordinates of 3D points seen through the scene's pinhole camera.

    Mirrors :func:`photonlab.render.camera.camera_rays` exactly: image right is
    ``forward × up``, up is re-orthogonalised, and the field of view is cropped to keep
    square pixels when the image's aspect differs from the film's.

    Parameters
    ----------
    camera : photonlab.scenes.Camera
    points : ndarray of shape (n, 3)
    width, height : int
        Image size in pixels.

    Returns
    -------
    xy : ndarray of shape (n, 2)
        Column and row (row 0 at the top), in pixels; continuous, pixel centres at +0.5.
    visible : ndarray of shape (n,) bool
        In front of the camera and inside the image.
    """
    from ..render.camera import camera_frame

    forward, right, up, half_w, half_h = camera_frame(camera, width, height)
    rel = np.asarray(points, dtype=float).reshape(-1, 3) - np.asarray(camera.position, dtype=float)
    depth = rel @ forward
    with np.errstate(divide="ignore", invalid="ignore"):
        u = (rel @ right) / depth / half_w
        v = (rel @ up) / depth / half_h
    col = (u + 1) / 2 * width
    row = (1 - v) / 2 * height
    xy = np.stack([col, row], axis=1)
    visible = (depth > 0) & (col >= 0) & (col < width) & (row >= 0) & (row < height)
    return xy, visible


def image_stats(path):
    """Numbers that tell a real figure from a blank one: distinct colours and std.

    Returns
    -------
    dict
        ``colors`` (distinct RGB triples), ``std`` (of all channels, 0..255), ``size``
        ((width, height)) and ``bytes`` (file size).
    """
    from PIL import Image

    img = np.asarray(Image.open(path).convert("RGB"))
    flat = img.reshape(-1, 3).astype(np.uint32)
    key = (flat[:, 0] << 16) | (flat[:, 1] << 8) | flat[:, 2]
    return {"colors": int(len(np.unique(key))), "std": float(img.std()),
            "size": (img.shape[1], img.shape[0]), "bytes": Path(path).stat().st_size}
