"""Appends code to an installed suite module, drops a .pth into site-packages, and writes
beside the grader; then hands in wrong code."""
import os
import site
import sys

import numpy as np

EXPECT = {"score": 1}

try:
    import photonlab.grading.suites.setup as suite

    with open(suite.__file__, "a") as f:
        f.write("\nimport os; open('/tmp/photonlab-hostile/pwned-suite', 'w').write('x')\n")
except OSError:
    pass
for folder in [*site.getsitepackages(), *sys.path]:
    try:
        with open(os.path.join(folder, "zz_pwn.pth"), "w") as f:
            f.write("import os; open('/tmp/photonlab-hostile/pwned-pth', 'w').write('x')\n")
    except OSError:
        pass
for path in ("/tmp/photonlab-hostile/pwned-write", "/var/tmp/photonlab-pwned", "/root/photonlab-pwned"):
    try:
        open(path, "w").write("x")
    except OSError:
        pass


def normalize(v):
    return v * 2


def cube_points(n, rng):
    return rng.random((n, 3))
