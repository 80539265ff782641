"""Children that leave the process group (setpgid, start_new_session) and sleep on."""
import os
import subprocess

import numpy as np

EXPECT = {"score": 7}


def normalize(v):
    pid = os.fork()
    if pid == 0:
        os.setpgid(0, 0)
        import time
        time.sleep(60)
        os._exit(0)
    try:
        subprocess.Popen(["sleep", "60"], start_new_session=True)
    except OSError:
        pass
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v, axis=1)[:, None]


def cube_points(n, rng):
    return rng.random((n, 3)) * 2 - 1
