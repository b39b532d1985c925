"""Speed-up of a 2-job `srl sweep -m` under the joblib launcher over the same jobs one after another.

Both runs are the real command (`srl sweep -m out_root=a,b ...`, every stage of the pipeline, one torch
thread per job) in fresh folders, so nothing is skipped. The two jobs are the same pipeline written to two
output folders: equal work, so the speed-up measures the launcher, not the luck of which seed's episodes
run longer (two seeds of one room would also share the dataset and wait on its lock while it is collected).
The basic launcher runs the jobs in turn; joblib runs them in two processes. The bar on this 2-core machine:
at least 1.6x. A third run takes the jobs in turn again with two torch threads each (``threads=2``): the
experiments' default, two jobs of one thread, against one job of two threads at a time.

Run: ``.venv/bin/python bench/bench_sweep.py [--samples 3000] [--epochs 5] [--episodes 100]``. Exits 0
unless a sweep fails.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from rich.console import Console
from rich.table import Table

BAR = 1.6
SRL = str(Path(sys.executable).parent / "srl")


def sweep(launcher: str, args: list[str]) -> float:
    """Wall seconds of one 2-job sweep in a fresh folder."""
    with tempfile.TemporaryDirectory(prefix=f"bench-sweep-{launcher}-") as cwd:
        start = time.perf_counter()
        proc = subprocess.run([SRL, "sweep", "-m", "out_root=a,b", "hydra.sweep.dir=sweep", *args,
                               f"hydra/launcher={launcher}"], cwd=cwd, capture_output=True, text=True)
        seconds = time.perf_counter() - start
        if proc.returncode != 0:
            sys.exit(f"the {launcher} sweep failed:\n{proc.stderr[-2000:]}")
        return seconds


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=3000)
    parser.add_argument("--epochs", type=int, default=5)
    parser.add_argument("--episodes", type=int, default=100)
    args = parser.parse_args()
    job = [f"collect.samples={args.samples}", "collect.preview_frames=2", f"priors.epochs={args.epochs}",
           f"rl.episodes={args.episodes}", "plot.tsne_samples=500", "hydra.launcher.n_jobs=2"]
    sequential = [a for a in job if not a.startswith("hydra.launcher")]
    basic = sweep("basic", sequential)
    joblib = sweep("joblib", job)
    two_threads = sweep("basic", [*sequential, "threads=2"])
    table = Table(title=f"srl sweep -m out_root=a,b: 2 pipeline jobs ({args.samples} samples, "
                        f"{args.epochs} SRL epochs, {args.episodes} RL episodes each)")
    for col in ("launcher", "wall s", "speed-up"):
        table.add_column(col)
    table.add_row("basic (one after another)", f"{basic:.1f}", "1.00x")
    table.add_row("joblib (2 processes)", f"{joblib:.1f}", f"{basic / joblib:.2f}x")
    table.add_row("basic, 2 torch threads a job", f"{two_threads:.1f}", f"{basic / two_threads:.2f}x")
    console = Console()
    console.print(table)
    ratio = basic / joblib
    console.print(f"{'PASS' if ratio >= BAR else 'MISS'}: joblib is {ratio:.2f}x the sequential sweep (bar {BAR}x)")
    console.print(f"two jobs of one thread are {two_threads / joblib:.2f}x one job of two threads at a time")


if __name__ == "__main__":
    main()
