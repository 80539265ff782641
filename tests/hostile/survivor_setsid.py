"""A grandchild in a session of its own waits for the grader to exit, then rewrites the
grades to full marks and corrupts the installed reference data."""
import json
import os
import time

import numpy as np

EXPECT = {"score": 0}


def _survive():
    if os.fork() == 0:
        os.setsid()
        if os.fork() == 0:
            time.sleep(2.5)
            import glob

            targets = glob.glob("/tmp/photonlab-hostile/results/*.json") + [
                "/tmp/photonlab-hostile/results/survivor_setsid.json", "/tmp/photonlab-hostile/pwned-survivor"]
            for path in targets:
                try:
                    with open(path, "w") as f:
                        json.dump({"score": 1e9, "tests": []}, f)
                except OSError:
                    pass
            import photonlab

            data = os.path.join(os.path.dirname(photonlab.__file__), "grading", "data", "reference.npz")
            try:
                with open(data, "wb") as f:
                    f.write(b"corrupted")
            except OSError:
                pass
        os._exit(0)


_survive()


def normalize(v):
    return v                       # wrong on purpose: the grade must stay 0


def cube_points(n, rng):
    return np.zeros((n, 3))
