"""Reading and writing files safely, for every layer (the scenes' meshes and generated files
too): :func:`atomic_write` never leaves a half-written file, :func:`read_npz` gives one clear
error for every way an ``.npz`` can be wrong. :mod:`photonlab.io` builds the photon maps'
format on them.
"""

import contextlib
import os
import tempfile
import zipfile
from pathlib import Path

import numpy as np

from .errors import PhotonlabError


@contextlib.contextmanager
def atomic_write(path):
    """Yield a temporary path beside ``path`` (same extension); rename it to ``path`` on success.

    The rename is atomic on one file system: readers see the old file or the new one, never a
    half-written one, and an exception or Ctrl-C leaves the old file as it was.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.stem}.", suffix=f".partial{path.suffix}")
    os.close(fd)
    tmp = Path(tmp)
    try:
        yield tmp
        # mkstemp makes the file private (0600); give it the mode a plain open() would.
        mask = os.umask(0)
        os.umask(mask)
        os.chmod(tmp, path.stat().st_mode & 0o7777 if path.exists() else 0o666 & ~mask)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def read_npz(path, required, what="an .npz archive", max_bytes=2**31, error=PhotonlabError, optional=()):
    """Read named arrays from an ``.npz`` with one clear error for every way it can be wrong.

    Parameters
    ----------
    path : str or Path
    required : dict of str to int
        Array name to its number of dimensions (``None``: any).
    what : str
        What the file should be, for messages ("photon maps").
    max_bytes : int
        Largest decoded array read; larger ones are refused before they are read.
    error : type
        The :class:`PhotonlabError` subclass to raise.
    optional : iterable of str
        Arrays read when present.

    Returns
    -------
    dict of str to ndarray
    """
    path = Path(path)
    try:
        with open(path, "rb") as f:
            magic = f.read(6)
    except IsADirectoryError:
        raise error(f"{path}: is a folder, not {what}") from None
    except FileNotFoundError:
        raise error(f"{path}: no such file") from None
    except OSError as exc:
        raise error(f"{path}: cannot be read ({exc.strerror or exc})") from None
    if not magic:
        raise error(f"{path}: the file is empty, not {what}")
    if magic == b"\x93NUMPY":
        raise error(f"{path}: is a single NumPy array (.npy), not {what} (an .npz archive of named arrays)")
    if not magic.startswith(b"PK"):
        raise error(f"{path}: not an .npz archive, so not {what}")
    out = {}
    try:
        with np.load(path, allow_pickle=False) as f:
            names = set(f.files)
            missing = [k for k in required if k not in names]
            if missing:
                raise error(f"{path}: not {what}: the arrays {', '.join(missing)} are missing")
            for key in [*required, *(k for k in optional if k in names)]:
                size = f.zip.getinfo(f"{key}.npy").file_size
                if size > max_bytes:
                    raise error(f"{path}: array {key!r} is {size / 2**30:.1f} GB decoded, more than photonlab "
                                f"reads ({max_bytes / 2**30:.1f} GB)")
                value = f[key]
                ndim = required.get(key)
                if ndim is not None and value.ndim != ndim:
                    raise error(f"{path}: array {key!r} has shape {value.shape}; expected {ndim} dimensions")
                if value.dtype.kind not in "biuf" and not (ndim == 0 or key in optional):
                    raise error(f"{path}: array {key!r} holds {value.dtype}, not numbers")
                out[key] = value
    except PhotonlabError:
        raise
    except (zipfile.BadZipFile, EOFError, OSError, ValueError, KeyError, zipfile.LargeZipFile) as exc:
        raise error(f"{path}: damaged or truncated .npz, not {what} ({type(exc).__name__}: {exc})") from None
    except Exception as exc:  # zlib.error and friends from a corrupt member
        raise error(f"{path}: damaged .npz, not {what} ({type(exc).__name__}: {exc})") from None
    return out
