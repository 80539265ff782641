"""The CLI's allocator settings (photonlab/allocator.py): freed blocks are reused, not faulted in again."""

import platform
import subprocess
import sys

import pytest

from photonlab import allocator

FAULTS = """
import resource, sys
import numpy as np
from photonlab.allocator import reuse_freed_memory
if sys.argv[1] == "on":
    assert reuse_freed_memory()
x = np.random.default_rng(0).random((1 << 20, 3))
before = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
for _ in range(30):
    a = x * 2.0          # 24 MB temporaries, as a batch's (N, 3) arrays
    b = a + x
    c = np.sqrt(b)
    del a, b, c
print(resource.getrusage(resource.RUSAGE_SELF).ru_minflt - before)
"""


@pytest.mark.skipif(platform.libc_ver()[0] != "glibc", reason="mallopt's thresholds are glibc's")
def test_freed_temporaries_are_reused_instead_of_faulted_in_again():
    def faults(mode):
        out = subprocess.run([sys.executable, "-c", FAULTS, mode], capture_output=True, text=True, check=True)
        return int(out.stdout)

    off, on = faults("off"), faults("on")
    # 30 rounds of three 24 MB temporaries are 550 000 pages if every one were fresh.
    assert on * 3 < off, f"minor page faults: {on} with the settings, {off} without"


def test_off_linux_nothing_is_changed(monkeypatch):
    monkeypatch.setattr(allocator.sys, "platform", "darwin")
    assert allocator.reuse_freed_memory() is False


def test_the_cli_sets_it_before_the_command_runs(monkeypatch, tmp_path):
    from photonlab import cli

    calls = []
    monkeypatch.setattr(allocator, "reuse_freed_memory", lambda: calls.append(1) or True)
    assert cli.main(["scenes"]) == 0 and calls == [1]
