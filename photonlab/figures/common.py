"""What the figure modules share: quality presets, timing, matplotlib set-up, projection.

Every figure is a pure function ``make_<name>(out_path, quality="final") -> dict``, its
parameters the same for all (their docstrings do not repeat them):

out_path : str or Path
    The PNG to write; a figure of several files writes the others beside it
    (:func:`sibling`).
quality : {"draft", "final"}
    The preset of :data:`PRESETS`: the lecture's photon counts and sizes, or fewer and
    smaller for a quick draft.

It returns what it measured: ``photons`` (how many it traced or drew) and ``seconds`` (its
wall time), and what else its docstring's Returns lists. The helpers here keep those
functions short and alike.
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
    "draft": dict(size=112, render_quality="draft", n_global=20_000, n_caustic=5_000, dpi=80,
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


#: The smallest text of a diagram, in points at the size the deck shows it. Diagrams are
#: designed at their slide size (13.33 × 7.5 in page): a 14 pt label stays 14 pt when
#: projected in the deck.
MIN_FONT_PT = 14.0


def raise_small_text(fig, floor=MIN_FONT_PT):
    """Set every text of ``fig`` smaller than ``floor`` points to ``floor`` (tick labels,
    legends and annotations included)."""
    from matplotlib.text import Text

    fig.canvas.draw()  # creates the tick labels
    for ax in fig.axes:
        ax.tick_params(labelsize=max(floor, 10.0))
    for t in fig.findobj(Text):
        if t.get_fontsize() < floor:
            t.set_fontsize(floor)


def save_figure(fig, out_path, quality, dpi=None, floor=MIN_FONT_PT, facecolor="white"):
    """Write a diagram at the quality's resolution (or ``dpi``), no text under ``floor`` pt.

    The PNG records, in its text chunks, the figure's width in inches
    (``photonlab:width_in``) and its smallest font in points (``photonlab:min_font_pt``):
    the deck knows how wide it shows the figure, so ``min_font_pt × shown width / width_in``
    is the smallest text size on the slide (:func:`photonlab.figures.deck_pdf.slide_font_sizes`).
    """
    from ..io import atomic_write

    # Written and shrunk under a temporary name, then renamed: an interrupted run never
    # leaves a half-written figure in place of the committed one.
    raise_small_text(fig, floor)
    with atomic_write(out_path) as tmp:
        fig.savefig(tmp, dpi=dpi or preset(quality)["dpi"], facecolor=facecolor)
        info = {"photonlab:width_in": f"{fig.get_figwidth():.4f}",
                "photonlab:min_font_pt": f"{min_font_size(fig):.2f}"}
        fit_png(tmp, info=info)


def min_font_size(fig):
    """The smallest font size (points) of the visible, non-empty text of a drawn figure."""
    from matplotlib.text import Text

    sizes = [t.get_fontsize() for t in fig.findobj(Text)
             if t.get_visible() and t.get_text().strip() and _on_canvas(t, fig)]
    return min(sizes) if sizes else float("inf")


def _on_canvas(text, fig):
    # Tick labels outside an axis' view limits are kept but not drawn.
    try:
        box = text.get_window_extent(fig.canvas.get_renderer())
    except (RuntimeError, ValueError):
        return True
    w, h = fig.canvas.get_width_height()
    return box.x1 > 0 and box.y1 > 0 and box.x0 < w and box.y0 < h and box.width > 0


def png_text(path):
    """The text chunks of a PNG (``{}`` if it has none)."""
    from PIL import Image

    with Image.open(path) as img:
        return dict(getattr(img, "text", {}) or {})


#: Committed PNGs stay below this size (the repository keeps every version of them).
MAX_PNG_BYTES = 900_000


def fit_png(path, max_bytes=MAX_PNG_BYTES, info=None):
    """Re-save a PNG that is too large with an adaptive 256-colour palette.

    Dense point clouds and noisy renders compress badly as true colour; a dithered
    palette image of them looks the same and is a third of the size. Files already small
    enough are left alone (but get the text chunks ``info``, if given).
    """
    from PIL import Image
    from PIL.PngImagePlugin import PngInfo

    path = Path(path)
    small = path.stat().st_size <= max_bytes
    if small and not info:
        return
    meta = PngInfo()
    for k, v in (info or {}).items():
        meta.add_text(k, v)
    with Image.open(path) as img:
        rgb = img.convert("RGB")
    if not small:
        rgb = rgb.quantize(colors=256, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.FLOYDSTEINBERG)
    rgb.save(path, optimize=True, pnginfo=meta)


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
