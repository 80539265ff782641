"""The manifest of the package's files: SHA-256 of each, written by the build.

This module imports only the standard library: ``setup.py`` loads it on its own, before
photonlab is installed.
"""

import hashlib
import json
import os
from pathlib import Path

MANIFEST = "_manifest.json"
#: Files never listed: bytecode caches and the manifest itself.
SKIP_SUFFIXES = (".pyc", ".pyo")


def files(root):
    """(relative path, path) of every file of the package folder ``root``, sorted."""
    root = Path(root)
    for folder, dirs, names in os.walk(root):
        dirs[:] = sorted(d for d in dirs if d != "__pycache__")
        for name in sorted(names):
            path = Path(folder) / name
            rel = path.relative_to(root).as_posix()
            if rel == MANIFEST or name.endswith(SKIP_SUFFIXES):
                continue
            yield rel, path


def digest(path):
    """SHA-256 of a file, in hex."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def write_manifest(root):
    """Write ``root/_manifest.json``: relative path -> SHA-256 of every file."""
    listed = {rel: digest(path) for rel, path in files(root)}
    (Path(root) / MANIFEST).write_text(json.dumps({"files": listed}, indent=0, sort_keys=True))
    return listed
