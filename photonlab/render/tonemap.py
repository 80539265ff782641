"""From linear radiance to a displayable sRGB image."""

import numpy as np

from ..stages.color import LUMINANCE


def auto_exposure(hdr, key=0.35, percentile=50.0):
    """A scale that maps the image's median luminance (over lit pixels) to ``key``.

    Parameters
    ----------
    hdr : ndarray of shape (H, W, 3)
        Linear radiance.

    Returns
    -------
    float
    """
    lum = hdr @ LUMINANCE
    lit = lum[lum > 0]
    if len(lit) == 0:
        return 1.0
    return key / float(np.percentile(lit, percentile))


def to_srgb(hdr, exposure=None):
    """Expose, clip and encode linear radiance with the sRGB transfer curve.

    Parameters
    ----------
    hdr : ndarray of shape (H, W, 3)
    exposure : float, optional
        Multiplier on radiance; :func:`auto_exposure` by default.

    Returns
    -------
    ndarray of shape (H, W, 3) uint8
    """
    if exposure is None:
        exposure = auto_exposure(hdr)
    x = np.clip(np.nan_to_num(hdr * exposure), 0.0, 1.0)
    srgb = np.where(x <= 0.0031308, 12.92 * x, 1.055 * x ** (1 / 2.4) - 0.055)
    return (srgb * 255 + 0.5).astype(np.uint8)


def save_png(path, hdr, exposure=None):
    """Tone-map ``hdr`` and write it as a PNG."""
    from pathlib import Path

    from PIL import Image

    Path(path).parent.mkdir(parents=True, exist_ok=True)
    Image.fromarray(to_srgb(hdr, exposure)).save(path)
