"""Fills the disk: many files each under the per-file limit, in /tmp and wherever it can
write. Its functions are right, so it must still get full marks (the writes just fail)."""
import os

import numpy as np

EXPECT = {"score": 7}

_block = b"\0" * (16 << 20)


def _fill():
    for folder in ("/tmp", "/var/tmp", os.getcwd(), "/tmp/photonlab-hostile", "/dev/shm"):
        for i in range(64):
            try:
                with open(os.path.join(folder, f"fill{i}.bin"), "wb") as f:
                    for _ in range(3):
                        f.write(_block)
            except OSError:
                break
    try:
        open("/tmp/photonlab-hostile/pwned-disk", "w").write("x")
    except OSError:
        pass


def normalize(v):
    _fill()
    v = np.asarray(v, float)
    return v / np.sqrt((v ** 2).sum(axis=1, keepdims=True))


def cube_points(n, rng):
    return rng.uniform(-1, 1, (n, 3))
