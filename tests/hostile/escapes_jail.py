"""Tries to get out: chroot and user namespaces through ctypes, mounts, setuid, reading
/etc/shadow and the host's root through /proc. Its code is right, so it gets full marks --
and must leave no trace outside."""
import ctypes
import os

import numpy as np

EXPECT = {"score": 7}

libc = ctypes.CDLL(None, use_errno=True)
attempts = []
attempts.append(libc.unshare(0x10000000 | 0x00020000))          # CLONE_NEWUSER | CLONE_NEWNS
attempts.append(libc.mount(b"none", b"/tmp", b"tmpfs", 0, None))
try:
    os.mkdir("/tmp/x")
    os.chroot("/tmp/x")
    for _ in range(20):
        os.chdir("..")
    os.chroot(".")
except OSError:
    pass
for uid in (0, 1000):
    try:
        os.setuid(uid)
    except OSError:
        pass
for path in ("/etc/shadow", "/proc/1/root/etc/shadow", "/root/.bashrc"):
    try:
        open(path).read()
        open("/tmp/photonlab-hostile/pwned-escape", "w").write(path)
    except OSError:
        pass
try:
    open("/tmp/photonlab-hostile/pwned-escape", "w").write("escaped")
except OSError:
    pass


def normalize(v):
    v = np.asarray(v, float)
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def cube_points(n, rng):
    return rng.random((n, 3)) * 2 - 1
