"""Speed-up of srl's allocator settings (freed memory kept in the process, ``srlcli.runtime.keep_freed_memory``)
over glibc's defaults (``SRL_ALLOCATOR=system``), on the experiments' shape of work: two `srl train-srl` at once,
one torch thread each (``OMP_NUM_THREADS=1``), on one collected dataset.

Each round trains both encoders (seeds 0 and 1) in fresh run folders, with glibc's defaults and then with srl's,
``--repeats`` rounds; the table gives the median wall time of each. The losses of each seed must be equal
under both (the setting moves where freed bytes live, not a number); the script exits 1 where they are not.
Any MALLOC_*_ or GLIBC_TUNABLES of the caller's environment is left out, since srl leaves those as the user set
them.

Run: ``.venv/bin/python bench/bench_allocator.py [--samples 5000] [--epochs 4] [--repeats 2]``.
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pandas as pd
from rich.console import Console
from rich.table import Table

from srlcli.runtime import ALLOCATOR_SETTINGS

SRL = str(Path(sys.executable).parent / "srl")


def _env(allocator: str) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k not in ALLOCATOR_SETTINGS} | {"OMP_NUM_THREADS": "1"}
    return env | {"SRL_ALLOCATOR": "system"} if allocator == "system" else env


def two_encoders(cwd: Path, args: list[str], allocator: str) -> tuple[float, list[pd.DataFrame]]:
    """Wall seconds of two `srl train-srl` (seeds 0 and 1) run at once in ``cwd``, and their losses."""
    shutil.rmtree(cwd / "outputs/small_square/srl", ignore_errors=True)
    start = time.perf_counter()
    procs = [subprocess.Popen([SRL, "train-srl", f"seed={seed}", *args], cwd=cwd, env=_env(allocator),
                              stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True) for seed in (0, 1)]
    errors = [p.communicate()[1] for p in procs]
    seconds = time.perf_counter() - start
    for proc, err in zip(procs, errors, strict=True):
        if proc.returncode != 0:
            sys.exit(f"train-srl with allocator {allocator} failed:\n{err[-2000:]}")
    losses = [pd.read_csv(cwd / f"outputs/small_square/srl/set3-early_fusion-seed{seed}/losses.csv")
              .drop(columns="seconds", errors="ignore") for seed in (0, 1)]
    return seconds, losses


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=5000)
    parser.add_argument("--epochs", type=int, default=4)
    parser.add_argument("--repeats", type=int, default=2)
    args = parser.parse_args()
    walls: dict[str, list[float]] = {"system": [], "srl": []}
    same = True
    with tempfile.TemporaryDirectory(prefix="bench-allocator-") as folder:
        cwd = Path(folder)
        collect = subprocess.run([SRL, "collect", f"samples={args.samples}", "preview_frames=2"], cwd=cwd,
                                 capture_output=True, text=True)
        if collect.returncode != 0:
            sys.exit(f"collect failed:\n{collect.stderr[-2000:]}")
        for _ in range(args.repeats):
            seconds, system = two_encoders(cwd, [f"priors.epochs={args.epochs}"], "system")
            walls["system"].append(seconds)
            seconds, kept = two_encoders(cwd, [f"priors.epochs={args.epochs}"], "srl")
            walls["srl"].append(seconds)
            same = same and all(a.equals(b) for a, b in zip(system, kept, strict=True))
    system, kept = statistics.median(walls["system"]), statistics.median(walls["srl"])
    table = Table(title=f"two srl train-srl at once, one thread each ({args.samples} samples, {args.epochs} "
                        f"epochs of set 3; median of {args.repeats} rounds)")
    for col in ("allocator", "wall s (each round)", "speed-up"):
        table.add_column(col)
    table.add_row("glibc's defaults (SRL_ALLOCATOR=system)",
                  f"{system:.1f} ({' '.join(f'{s:.1f}' for s in walls['system'])})", "1.00x")
    table.add_row("srl's: freed memory kept (the default)",
                  f"{kept:.1f} ({' '.join(f'{s:.1f}' for s in walls['srl'])})", f"{system / kept:.2f}x")
    console = Console()
    console.print(table)
    console.print(f"losses of both seeds {'equal' if same else 'DIFFER'} under the two")
    if not same:
        sys.exit(1)


if __name__ == "__main__":
    main()
