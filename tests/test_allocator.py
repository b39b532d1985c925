"""srl keeps freed memory in the process where the C library is glibc (srlcli.runtime.keep_freed_memory): a
freed big block stays mapped instead of going back to the kernel, unless the user chose the allocator's
settings. That no number changes: tests/test_train_srl.py::test_same_seed_gives_same_losses_and_states."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from srlcli.runtime import ALLOCATOR_SETTINGS, keep_freed_memory

# A fresh interpreter: the allocator's settings are the process's, and the test's own process may have its own.
# It reads the resident size from /proc (Linux, where glibc is the C library).
PROBE = """
import numpy as np
from srlcli.runtime import ALLOCATOR_SETTINGS, keep_freed_memory

def resident_mib():
    return int(open("/proc/self/statm").read().split()[1]) * 4096 / 2**20

kept = keep_freed_memory()
block = np.ones(64 * 2**20 // 8)  # 64 MiB, above glibc's default mmap threshold: a mapping of its own
before = resident_mib()
del block
print(kept, round(before - resident_mib()))
"""


def _probe(**env: str) -> tuple[str, int]:
    clean = {k: v for k, v in os.environ.items() if k not in ALLOCATOR_SETTINGS}
    out = subprocess.run([sys.executable, "-c", PROBE], env={**clean, **env}, capture_output=True, text=True,
                         check=True).stdout.split()
    return out[0], int(out[1])


@pytest.mark.slow  # two fresh interpreters importing torch
def test_a_freed_big_block_stays_in_the_process_unless_the_user_chose_the_allocator(monkeypatch):
    kept, returned = _probe()
    assert kept == "True" and returned == 0  # the 64 MiB stay resident, for the next step to take again
    kept, returned = _probe(SRL_ALLOCATOR="system")
    assert kept == "False" and returned >= 60  # glibc's defaults: unmapped at once
    for name in ALLOCATOR_SETTINGS:
        monkeypatch.delenv(name, raising=False)
    for name in ALLOCATOR_SETTINGS:  # the user's own settings, each alone, are left as they are
        monkeypatch.setenv(name, "system" if name == "SRL_ALLOCATOR" else "131072")
        assert keep_freed_memory() is False
        monkeypatch.delenv(name)
