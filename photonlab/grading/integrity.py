"""Is the installed grader the one that was installed? Checksums of the package's files.

``pip install`` writes ``photonlab/_manifest.json`` (see ``setup.py``): the SHA-256 of every
file of the package as built. Before grading, :func:`verify` hashes the installed files
again and refuses to grade if any differs, is missing, or was added where code is imported
from (a ``.py`` or ``.pth`` dropped into the package). The sandbox already keeps a
submission from writing there (a read-only jail, another uid); this is the second lock, and
it also catches an installation changed by hand or by an earlier, broken grader.

A source checkout (or an editable install) has no manifest: its files change as you work
on them, and :func:`verify` says that it did not check.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

from ..errors import PhotonlabError

from .manifest import MANIFEST, digest, files as _files

PACKAGE = Path(__file__).resolve().parents[1]


class IntegrityError(PhotonlabError):
    """The installed grader differs from what was installed: an instructor-facing error."""


_verified = None


def verify(root=PACKAGE):
    """Check the installed package against its manifest.

    Returns
    -------
    str
        What was checked (for the grader's output): ``"verified N files (sha256 …)"``, or
        ``"not checked (a source checkout has no manifest)"``.

    Raises
    ------
    IntegrityError
        If a listed file is missing or differs, or an unlisted ``.py``/``.pth`` file is there.
    """
    global _verified
    if _verified is not None and root == PACKAGE:
        return _verified
    path = Path(root) / MANIFEST
    if not path.is_file():
        return "not checked (a source checkout or editable install has no manifest)"
    try:
        listed = json.loads(path.read_text())["files"]
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise IntegrityError(f"the grader's manifest {path} is unreadable ({exc}); reinstall photonlab") from None
    present = dict(_files(Path(root)))
    problems = []
    for rel, want in sorted(listed.items()):
        if rel not in present:
            problems.append(f"missing {rel}")
        elif digest(present[rel]) != want:
            problems.append(f"changed {rel}")
    problems += [f"added {rel}" for rel in sorted(present) if rel not in listed and rel.endswith((".py", ".pth"))]
    if problems:
        shown = "; ".join(problems[:5]) + (f"; and {len(problems) - 5} more" if len(problems) > 5 else "")
        raise IntegrityError(f"the installed grader at {root} is not as installed ({shown}). Do not trust grades "
                             "from it: reinstall photonlab (pip install --force-reinstall) and regrade")
    whole = hashlib.sha256(path.read_bytes()).hexdigest()[:16]
    result = f"verified {len(listed)} files (manifest sha256 {whole})"
    if root == PACKAGE:
        _verified = result
    return result


def check_not_writable(uid, root=PACKAGE):
    """Raise IntegrityError if the sandbox ``uid`` could write to the package (as root only)."""
    for folder, dirs, files in os.walk(root):
        for name in [*dirs, *files, "."]:
            st = os.lstat(Path(folder) / name)
            if st.st_uid == uid or st.st_mode & 0o002:
                raise IntegrityError(f"{Path(folder) / name} is writable by the sandbox uid {uid}: install "
                                     "photonlab as root, with files not writable by others")
        dirs[:] = [d for d in dirs if d != "__pycache__"]
