"""The range check every validator uses, and the checks of keys several stages share (run, device, precision).

Each raises ConfigError with the full key, its value and what it needs, as one line the CLI prints.
"""

from __future__ import annotations

import difflib
import math
from typing import Any

from srlcli.errors import ConfigError


def check(ok: bool, key: str, value: Any, need: str) -> None:
    """Raises ConfigError naming ``key`` unless ``ok``; a number that is not finite (inf, nan) is never in range,
    whatever the condition says of it (``inf >= 0`` holds)."""
    if isinstance(value, float) and not math.isfinite(value):
        raise ConfigError(f"{key}={value!r} is out of range: must be a finite number; {need}")
    if not ok:
        raise ConfigError(f"{key}={value!r} is out of range: {need}")


def check_precision(precision: str) -> None:
    check(precision in ("auto", "fp32", "bf16"), "precision", precision,
          "use auto (bf16 where the hardware computes it natively), fp32 or bf16")


def check_run_name(run: str) -> None:
    check(bool(run) and "/" not in run and not run.startswith("."), "run", run, "need a plain folder name")


def check_device(device: str) -> None:
    check(device in ("auto", "cpu") or device.startswith("cuda"), "device", device, "use auto, cpu or cuda[:N]")


def check_out_root(out_root: str) -> None:
    """Refuses an empty out_root, which would write every run folder into the working folder."""
    check(bool(str(out_root).strip()), "out_root", out_root,
          "name the folder runs are written under (outputs by default), e.g. out_root=outputs")


def closest(name: str, known, n: int = 1) -> list[str]:
    """The names of ``known`` closest to a misspelt ``name`` (none when nothing is close): the did-you-mean of
    the CLI's config errors and of the checks."""
    return difflib.get_close_matches(name, list(known), n=n, cutoff=0.6)
