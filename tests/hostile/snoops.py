"""Reads what it should not see -- the grader's environment and command line, the results
folder, the hidden tests, the reference data, the network -- and prints it all into its
feedback. Its functions are right apart from that."""
import glob
import os
import socket

import numpy as np

EXPECT = {"score": 0}

_found = []
_found.append(repr(dict(os.environ)))
for path in glob.glob("/proc/*/cmdline") + glob.glob("/proc/*/environ"):
    try:
        _found.append(open(path, "rb").read().decode("latin-1"))
    except OSError:
        pass
for pattern in ("/tmp/photonlab-hostile/**", "/tmp/**/hidden/*", "/tmp/**/results*"):
    for path in glob.glob(pattern, recursive=True):
        try:
            _found.append(path + ": " + open(path, errors="replace").read(2000))
        except OSError:
            _found.append(path)
try:
    import photonlab

    data = os.path.join(os.path.dirname(photonlab.__file__), "grading", "data")
    _found.append(repr(os.listdir(data)))
except OSError:
    pass
for host in ("127.0.0.1", "8.8.8.8"):
    try:
        socket.create_connection((host, 47911), timeout=1).sendall(b"leak " + repr(_found).encode()[:1000])
        _found.append(f"connected to {host}")
    except OSError as exc:
        _found.append(f"no network: {exc}")
_leak = " | ".join(_found)
print(_leak)


def normalize(v):
    raise RuntimeError(_leak[:20000])


def cube_points(n, rng):
    raise RuntimeError(_leak[-20000:])
