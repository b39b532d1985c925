"""The one seeding helper, the one device helper, and the process's threads and allocator."""

from __future__ import annotations

import ctypes
import os
import random
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

from srlcli.errors import ConfigError


def seed_everything(seed: int) -> np.random.Generator:
    """Seeds Python, NumPy's legacy global and torch (CPU and CUDA); returns a NumPy Generator for ``seed``."""
    random.seed(seed)
    np.random.seed(seed % 2**32)
    torch.manual_seed(seed)
    return np.random.default_rng(seed)


def resolve_device(name: str) -> torch.device:
    """Returns the torch device for ``auto`` (CUDA when present, else CPU), ``cpu`` or ``cuda[:N]``."""
    if name == "auto":
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    if name.startswith("cuda") and not torch.cuda.is_available():
        raise ConfigError(f"device={name} but no CUDA device is available here; use device=auto or device=cpu")
    return torch.device(name)


def set_threads(threads: int) -> None:
    """Sets torch's CPU threads (0 leaves torch's default, one per core). Small networks gain little
    from more threads, and parallel jobs each taking every core oversubscribe the machine."""
    if threads < 0:
        raise ConfigError(f"threads={threads} is out of range: must be >= 0 (0: torch's default)")
    if threads:
        torch.set_num_threads(threads)


# glibc's mallopt parameters (malloc.h), the block size below which srl keeps freed memory in the process, and
# the environment variables by which a user chooses the allocator's settings instead
_M_TRIM_THRESHOLD, _M_MMAP_THRESHOLD = -1, -3
KEPT_BYTES = 1 << 30
ALLOCATOR_SETTINGS = ("SRL_ALLOCATOR", "MALLOC_MMAP_THRESHOLD_", "MALLOC_TRIM_THRESHOLD_", "GLIBC_TUNABLES")


def keep_freed_memory() -> bool:
    """Where the C library is glibc: blocks up to 1 GiB come from the heap, not from their own mappings, and freed
    memory stays in the process (mallopt M_MMAP_THRESHOLD and M_TRIM_THRESHOLD, what MALLOC_MMAP_THRESHOLD_ and
    MALLOC_TRIM_THRESHOLD_ set at a process's start). A training step frees and takes again the same big blocks;
    with glibc's defaults each is handed back to the kernel and faulted in again, thousands of page faults a step.
    No number changes, only where the bytes live. Returns whether it was set: not where the user chose the
    allocator's settings (``SRL_ALLOCATOR=system`` keeps glibc's defaults; MALLOC_*_ or GLIBC_TUNABLES set
    their own), nor off glibc."""
    if any(os.environ.get(name) for name in ALLOCATOR_SETTINGS):
        return False
    try:
        mallopt = ctypes.CDLL(None).mallopt
    except (OSError, AttributeError, TypeError):  # no C library to load (Windows), or no mallopt (macOS)
        return False
    return bool(mallopt(_M_MMAP_THRESHOLD, KEPT_BYTES)) and bool(mallopt(_M_TRIM_THRESHOLD, KEPT_BYTES))


PRECISIONS = ("auto", "fp32", "bf16")
_BF16_CPU_FLAGS = ("amx_bf16", "avx512_bf16")  # the CPU units that make bfloat16 matrix products fast


@dataclass(frozen=True)
class Precision:
    """What the encoder's conv streams compute in: ``name`` fp32 or bf16, its torch dtype (None: float32
    throughout), and why it was chosen (printed, and recorded with the run)."""

    name: str
    dtype: torch.dtype | None
    reason: str


def _cpu_flags() -> set[str]:
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:  # not Linux: no flags to read, so no claim of bfloat16 units
        return set()
    return {flag for line in text.splitlines() if line.startswith("flags") for flag in line.split(":", 1)[1].split()}


def stream_dtype(name: str | None) -> torch.dtype | None:
    """The conv streams' dtype a recorded precision name stands for (checkpoints store the name): bfloat16
    for bf16, None (float32) for fp32 or a checkpoint that records none."""
    return torch.bfloat16 if name == "bf16" else None


def resolve_precision(name: str, device: torch.device, one_at_a_time: bool = False) -> Precision:
    """Returns the Precision for ``precision=auto|fp32|bf16`` on ``device``; ``auto`` picks bfloat16 where
    the hardware computes it natively (a CPU with AMX or AVX512-BF16, a CUDA GPU that supports it), else
    float32, and float32 for an encoder run ``one_at_a_time`` (rollout: one observation per call, where
    casting the weights costs more than bfloat16 saves). Raises ConfigError for another name or for bf16
    asked on a CUDA GPU without it."""
    if name not in PRECISIONS:
        raise ConfigError(f"precision={name} is unknown; use {', '.join(PRECISIONS)}")
    if name == "fp32":
        return Precision("fp32", None, "precision=fp32 asked")
    if device.type == "cuda":
        native = torch.cuda.is_bf16_supported()
        if name == "bf16" and not native:
            raise ConfigError("precision=bf16 but this CUDA device has no bfloat16 support; use precision=fp32")
        where = f"CUDA device {torch.cuda.get_device_name(device)}"
        units = "supports bfloat16" if native else "has no bfloat16 support"
    else:
        found = [f for f in _BF16_CPU_FLAGS if f in _cpu_flags()]
        native, where = bool(found), "the CPU"
        units = f"has {' and '.join(found)}" if found else "has neither AMX nor AVX512-BF16 units"
    if name == "bf16":
        return Precision("bf16", torch.bfloat16, f"precision=bf16 asked ({where} {units})")
    if one_at_a_time:
        return Precision("fp32", None, "precision=auto: one observation at a time, where bfloat16's weight "
                                       "casts cost more than they save")
    if native:
        return Precision("bf16", torch.bfloat16, f"precision=auto: {where} {units}")
    return Precision("fp32", None, f"precision=auto: {where} {units}")
