"""Keep what NumPy frees for the next array: the C allocator's thresholds, for the CLI.

NumPy's temporaries of a batch are megabytes each. glibc's ``malloc`` serves blocks above
its *mmap threshold* (128 KiB at first, rising to at most 32 MiB) with fresh pages from the
kernel and gives them back when they are freed, so every such temporary is paid again in
page faults, each page zeroed by the kernel: a fifth to a third of the tracing pass's time
went to the system (``/usr/bin/time``). Raising the threshold and the *trim threshold* keeps
freed blocks in the heap, where the next batch's arrays reuse them.

Only the command line calls :func:`reuse_freed_memory`, once, for its own process (and the
workers it forks); importing photonlab changes nothing. Elsewhere than glibc it does nothing.
"""

import sys

# mallopt's parameter numbers (glibc's malloc.h).
M_TRIM_THRESHOLD = -1
M_TOP_PAD = -2
M_MMAP_THRESHOLD = -3


def reuse_freed_memory(mmap_threshold=64 << 20, trim_threshold=256 << 20, top_pad=64 << 20):
    """Ask glibc's allocator to serve blocks below ``mmap_threshold`` bytes from its heap and
    to keep up to ``trim_threshold`` bytes of freed heap (growing it ``top_pad`` at a time).

    Returns
    -------
    bool
        Whether every setting was taken (False off glibc, where nothing is changed).
    """
    if not sys.platform.startswith("linux"):
        return False
    import ctypes

    try:
        mallopt = ctypes.CDLL(None).mallopt
    except (OSError, AttributeError):
        return False
    mallopt.argtypes, mallopt.restype = (ctypes.c_int, ctypes.c_int), ctypes.c_int
    settings = ((M_MMAP_THRESHOLD, mmap_threshold), (M_TRIM_THRESHOLD, trim_threshold), (M_TOP_PAD, top_pad))
    return all([mallopt(param, int(value)) == 1 for param, value in settings])
