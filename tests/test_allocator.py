"""srl keeps freed memory in the process where the C library is glibc (srlcli.runtime.keep_freed_memory): a
freed big block stays mapped instead of going back to the kernel, unless the user chose the allocator's
settings, and no number of a run changes."""

from __future__ import annotations

import os
import subprocess
import sys

import pandas as pd
import pytest
from conftest import ok

# A fresh interpreter: the allocator's settings are the process's, and the test's own process may have its own.
# It reads the resident size from /proc (Linux, where glibc is the C library).
PROBE = """
import numpy as np
from srlcli.runtime import keep_freed_memory

def resident_mib():
    return int(open("/proc/self/statm").read().split()[1]) * 4096 / 2**20

kept = keep_freed_memory()
block = np.ones(64 * 2**20 // 8)  # 64 MiB, above glibc's default mmap threshold: a mapping of its own
before = resident_mib()
del block
print(kept, round(before - resident_mib()))
"""
USERS = ("SRL_ALLOCATOR", "MALLOC_MMAP_THRESHOLD_", "MALLOC_TRIM_THRESHOLD_", "GLIBC_TUNABLES")


def _probe(**env: str) -> tuple[str, int]:
    clean = {k: v for k, v in os.environ.items() if k not in USERS}
    out = subprocess.run([sys.executable, "-c", PROBE], env={**clean, **env}, capture_output=True, text=True,
                         check=True).stdout.split()
    return out[0], int(out[1])


@pytest.mark.slow  # three fresh interpreters importing torch
def test_a_freed_big_block_stays_in_the_process_unless_the_user_chose_the_allocator():
    kept, returned = _probe()
    assert kept == "True" and returned == 0  # the 64 MiB stay resident, for the next step to take again
    kept, returned = _probe(SRL_ALLOCATOR="system")
    assert kept == "False" and returned >= 60  # glibc's defaults: unmapped at once
    kept, _ = _probe(MALLOC_TRIM_THRESHOLD_="131072")  # the user's own setting is left as it is
    assert kept == "False"


@pytest.mark.slow
def test_a_run_gives_the_same_numbers_with_glibcs_own_settings(srl, tmp_path, monkeypatch):
    for name in USERS:
        monkeypatch.delenv(name, raising=False)
    tables = {}
    for allocator, env in (("srl", {}), ("system", {"SRL_ALLOCATOR": "system"})):
        cwd = tmp_path / allocator
        cwd.mkdir()
        # a fresh `srl` process each (an env given): a dataset, a set-3 encoder and DDPG on its state
        ok(srl("sweep", "collect.samples=300", "collect.preview_frames=2", "priors.epochs=2", "priors.batch_size=64",
               "rl.episodes=3", "env.max_steps=20", "rl.batch_size=16", "stages=[collect,train_srl,train_rl]",
               cwd=cwd, env=env))
        room = cwd / "outputs/small_square"
        tables[allocator] = [pd.read_csv(room / "srl/set3-early_fusion-seed0/losses.csv"),
                             pd.read_csv(room / "rl/set3-early_fusion-target0-seed0/episodes.csv")]
    for ours, glibcs in zip(tables["srl"], tables["system"], strict=True):
        pd.testing.assert_frame_equal(ours.drop(columns="seconds", errors="ignore"),
                                      glibcs.drop(columns="seconds", errors="ignore"))
