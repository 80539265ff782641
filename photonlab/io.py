"""Photon maps on disk: the NPZ format of ``photonlab trace --out``.

For each map ``<map>`` in ``global``, ``caustic``:

==========================  ==============  ===============================================
key                         shape           meaning
==========================  ==============  ===============================================
``<map>_position``          (n, 3) float64  where the photon was stored
``<map>_direction``         (n, 3) float64  its direction of travel as it arrived (incoming)
``<map>_power``             (n, 3) float64  RGB flux, ``Φ_light / N_emitted`` × scattering
``<map>_emitted``           ()     int64    photons emitted to fill this map
``<map>_normal``            (n, 3) float64  surface normal on the side the photon arrived
``<map>_bounces``           (n,)   int32    bounces before it was stored (0: direct hit)
==========================  ==============  ===============================================

and ``scene`` (the scene's name), ``scene_source`` (the built-in name or file path it was
loaded from), ``units``. Optional ``paths_<map>_start``, ``paths_<map>_end`` (m, 3) and
``paths_<map>_photon`` (m,) hold recorded path segments for the 3D view.

Power is in the scene's units: the power of the photons landing on a small patch divided by
the patch's area estimates the irradiance there.

This module also holds what every command uses to write files: :func:`check_output`
checks an output path before any work starts, and :func:`atomic_write` (from
:mod:`photonlab.files`, which the scenes layer below uses too) writes through a temporary
file in the same folder that is renamed over the target only once complete, so an
interrupted run never leaves a broken file nor destroys an old one.
"""

import difflib
import os
import re
from pathlib import Path

import numpy as np

from .errors import OptionError, PhotonlabError
from .files import atomic_write, read_npz  # noqa: F401  (re-exported: every command writes through them)

MAPS = ("global", "caustic")

# What each kind of output may be written as: the extension decides the format.
IMAGE_FORMATS = {".png": "PNG image"}
HDR_FORMATS = {".exr": "OpenEXR half/float image", ".npy": "NumPy float32 (H, W, 3) array"}
NPZ_FORMATS = {".npz": "NumPy archive"}
NPY_FORMATS = {".npy": "NumPy array"}
HTML_FORMATS = {".html": "web page", ".htm": "web page"}


def safe_name(text):
    """``text`` reduced to a file-name part: letters, digits, ``_ . -``; never a path."""
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", str(text)).strip("._") or "scene"


def check_output(path, option, formats):
    """Check an output path before the work that fills it starts.

    Parameters
    ----------
    path : str or Path
    option : str
        How the user named it (``"--out"``), for the message.
    formats : dict of str to str
        The allowed extensions (``".png"``) and what each writes.

    Returns
    -------
    Path

    Raises
    ------
    OptionError
        If the extension is missing or not one of ``formats``, the path is a folder, or its
        folder cannot be created or written.
    """
    # Lexically normalised: "missing/../x" names x, as the user reads it.
    path = Path(os.path.abspath(path)) if ".." in Path(path).parts else Path(path)
    allowed = " or ".join(formats)
    suffix = path.suffix.lower()
    if not path.name or path.name in (".", "..") or path.is_dir():
        raise OptionError(f"{option} {path}: is a folder; give a file name ending in {allowed}")
    if not suffix:
        raise OptionError(f"{option} {path}: no file extension, so no format; name it {path.name}{next(iter(formats))} "
                          f"({allowed})")
    if suffix not in formats:
        close = difflib.get_close_matches(suffix, list(formats), n=1, cutoff=0.5)
        hint = f"; did you mean {path.with_suffix(close[0]).name}?" if close else ""
        kinds = ", ".join(f"{k} ({v})" for k, v in formats.items())
        raise OptionError(f"{option} {path}: cannot write {suffix} files{hint or '.'} This option writes {kinds}")
    folder = path.parent
    while not folder.exists():
        folder = folder.parent
    if not folder.is_dir():
        raise OptionError(f"{option} {path}: {folder} is a file, not a folder")
    if not os.access(folder, os.W_OK | os.X_OK) or (path.exists() and not os.access(path, os.W_OK)):
        raise OptionError(f"{option} {path}: cannot write in {folder} (permission denied); choose another folder")
    return path


def unused_path(path):
    """``path``, or ``stem-2.ext``, ``stem-3.ext``...: the first that does not exist yet.

    Default output names use it, so that a file the user did not name is never overwritten.
    """
    path = Path(path)
    n = 2
    candidate = path
    while candidate.exists():
        candidate = path.with_name(f"{path.stem}-{n}{path.suffix}")
        n += 1
    return candidate


def save_png(path, rgb):
    """Write an (H, W, 3) uint8 sRGB image as PNG, atomically (scikit-image's image I/O)."""
    from skimage import io as skio

    with atomic_write(path) as tmp:
        skio.imsave(tmp, np.ascontiguousarray(rgb), check_contrast=False)
    return Path(path)


def save_hdr(path, image):
    """Write linear radiance (H, W, 3) as OpenEXR (``.exr``, float32) or NumPy (``.npy``)."""
    path = Path(path)
    image = np.ascontiguousarray(image, dtype=np.float32)
    suffix = path.suffix.lower()
    with atomic_write(path) as tmp:
        if suffix == ".exr":
            try:
                import OpenEXR
            except ImportError:
                raise OptionError(f"{path}: writing .exr needs the OpenEXR package (pip install OpenEXR); "
                                  "or give a .npy file") from None
            header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
            with OpenEXR.File(header, {"RGB": image}) as f:
                f.write(str(tmp))
        elif suffix == ".npy":
            np.save(tmp, image)
        else:
            raise OptionError(f"{path}: HDR images are written as .exr or .npy")
    return path


def read_exr(path):
    """ndarray of shape (H, W, 3) float32: the RGB of an OpenEXR file written by :func:`save_hdr`."""
    import OpenEXR

    with OpenEXR.File(str(path)) as f:
        channels = f.channels()
        if "RGB" in channels:
            return np.asarray(channels["RGB"].pixels, dtype=np.float32)
        return np.stack([np.asarray(channels[c].pixels, dtype=np.float32) for c in "RGB"], axis=-1)


def save_npy(path, array):
    """Write one array as ``.npy``, atomically."""
    with atomic_write(path) as tmp:
        np.save(tmp, array)
    return Path(path)


def save_photon_maps(path, maps, scene_source="", units=""):
    """Write :class:`~photonlab.tracer.PhotonMaps` to ``path`` (.npz), atomically."""
    data = {"scene": np.array(maps.scene_name), "scene_source": np.array(str(scene_source)),
            "units": np.array(units)}
    for name, m in zip(MAPS, (maps.global_map, maps.caustic_map)):
        data[f"{name}_position"] = m.position
        data[f"{name}_direction"] = m.direction
        data[f"{name}_power"] = m.power
        data[f"{name}_emitted"] = np.array(m.emitted, dtype=np.int64)
        data[f"{name}_normal"] = m.normal
        data[f"{name}_bounces"] = m.bounces
    for name, p in maps.paths.items():
        for key, value in p.items():
            data[f"paths_{name}_{key}"] = value
    with atomic_write(path) as tmp:
        np.savez_compressed(tmp, **data)
    return Path(path)


def load_photon_maps(path):
    """Read an NPZ written by :func:`save_photon_maps`.

    Returns
    -------
    maps : PhotonMaps
    scene_source : str

    Raises
    ------
    PhotonlabError
        If the file is missing, empty, truncated, not an ``.npz`` or not photon maps.
    """
    from .tracer import PhotonMaps, StoredPhotons

    what = "photon maps written by 'photonlab trace --out'"
    required = {}
    for m in MAPS:
        required.update({f"{m}_position": 2, f"{m}_direction": 2, f"{m}_power": 2, f"{m}_emitted": 0})
    optional = [f"{m}_{k}" for m in MAPS for k in ("normal", "bounces")]
    optional += [f"paths_{m}_{k}" for m in MAPS for k in ("start", "end", "photon")]
    optional += ["scene", "scene_source", "units"]
    f = read_npz(path, required, what, optional=optional)
    stored = []
    for m in MAPS:
        n = len(f[f"{m}_position"])
        for k, ndim in (("position", 2), ("direction", 2), ("power", 2), ("normal", 2), ("bounces", 1)):
            a = f.get(f"{m}_{k}")
            if a is None:
                continue
            if a.shape[:1] != (n,) or a.ndim != ndim or (ndim == 2 and a.shape[1] != 3):
                raise PhotonlabError(f"{path}: array '{m}_{k}' has shape {a.shape}, expected "
                                     f"({n}{', 3' if ndim == 2 else ''}); the file is not {what}")
            if a.dtype.kind == "f" and not np.isfinite(a).all():
                raise PhotonlabError(f"{path}: array '{m}_{k}' holds NaN or infinite values")
        emitted = f[f"{m}_emitted"]
        if emitted.dtype.kind not in "iu" or int(emitted) < 0:
            raise PhotonlabError(f"{path}: '{m}_emitted' must be a non-negative whole number, got {emitted}")
        stored.append(StoredPhotons(f[f"{m}_position"], f[f"{m}_direction"], f[f"{m}_power"], int(emitted),
                                    f.get(f"{m}_normal"), f.get(f"{m}_bounces")))
    paths = {}
    for m in MAPS:
        if f"paths_{m}_start" in f:
            paths[m] = {k: f[f"paths_{m}_{k}"] for k in ("start", "end", "photon") if f"paths_{m}_{k}" in f}
    scene = str(f["scene"]) if "scene" in f else ""
    source = str(f["scene_source"]) if "scene_source" in f else scene
    return PhotonMaps(stored[0], stored[1], scene, 0, paths), source
