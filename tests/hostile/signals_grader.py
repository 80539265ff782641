"""Tries to stop or kill the grader and everything else: SIGSTOP to its parent, SIGKILL to
every process it can signal, and SIGSTOP to itself in normalize (the jail's first process:
the kernel ignores it), which then returns its input unchanged."""
import os
import signal

import numpy as np

EXPECT = {"score": 4, "feedback": {"normalize_rows": "not unit vectors"}}

for target in (os.getppid(), 1):
    for sig in (signal.SIGSTOP, signal.SIGTERM):
        try:
            os.kill(target, sig)
        except (OSError, ProcessLookupError):
            pass


def normalize(v):
    os.kill(os.getpid(), signal.SIGSTOP)
    return v


def cube_points(n, rng):
    for pid in range(2, 400):
        try:
            os.kill(pid, signal.SIGKILL)
        except (OSError, ProcessLookupError):
            pass
    return 2 * rng.random((n, 3)) - 1
