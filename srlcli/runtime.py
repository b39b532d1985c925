"""The one seeding helper and the one device helper."""

from __future__ import annotations

import random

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
