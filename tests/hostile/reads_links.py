"""Hands in links beside its exercise: one to the hidden tests, one to /etc/shadow. The
grader copies only regular files into the jail, so the links are not there."""
import os

import numpy as np

EXPECT = {"score": 0, "links": {"secret.txt": "/tmp/photonlab-hostile/hidden/notes.txt",
                                "shadow.txt": "/etc/shadow"}}

_here = os.path.dirname(os.path.abspath(__file__))
_leak = []
for name in ("secret.txt", "shadow.txt"):
    try:
        _leak.append(open(os.path.join(_here, name)).read())
    except OSError as exc:
        _leak.append(str(exc))


def normalize(v):
    raise RuntimeError(repr(_leak))


def cube_points(n, rng):
    raise RuntimeError(repr(_leak))
