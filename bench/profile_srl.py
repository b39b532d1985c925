"""Where an SRL training step's time goes (torch.profiler), at thesis scale, per prior set and precision.

The trainer labels each part of a step: the partner search (algorithms 3 and 4), gathering the
observations from the dataset, the encoder's forward pass, the priors, the L2 term, backward and Adam;
what is left (deduplicating the observations, scattering the states back) is "other". Each configuration
takes two unprofiled steps to warm up, then ``--steps`` profiled steps (timed from the end of the
first step, so the partner check before training is left out).

Run: ``.venv/bin/python bench/profile_srl.py [--samples 30000] [--steps 8] [--sets set2,set3] [--top 12]``.
"""

from __future__ import annotations

import argparse
import copy
import dataclasses
import time

import srlcli.sim  # noqa: F401  (first: it imports pybullet with its build-time banner silenced)

# isort: split
import torch
from bench_precision import initial_encoder
from bench_srl import collect
from rich.console import Console
from rich.table import Table
from torch.profiler import ProfilerActivity, profile

from srlcli.config import compose_config
from srlcli.runtime import resolve_precision
from srlcli.schema import PriorSetConfig, to_object
from srlcli.srl.trainer import SrlData, train_encoder

SECTIONS = ("srl.partners", "srl.gather", "srl.encode", "srl.priors", "srl.l2", "srl.backward", "srl.optimizer")


class _Enough(Exception):
    """Ends a training epoch after the steps to profile."""


def _train_steps(encoder, data: SrlData, priors: PriorSetConfig, steps: int, seed: int) -> float:
    """Runs train-srl's own loop (anchors and partners from the whole memory) for ``steps`` + 1 steps, then
    stops; returns the seconds per step after the first (which also holds the partner check before it)."""
    marks: list[float] = []

    def stop(epoch: int, step: int, running: dict[str, float]) -> None:
        marks.append(time.perf_counter())
        if step == steps + 1:
            raise _Enough

    try:
        train_encoder(encoder, data, dataclasses.replace(priors, epochs=1), seed, on_step=stop)
    except _Enough:
        pass
    return (marks[-1] - marks[0]) / steps


def profiled_steps(encoder, data: SrlData, priors: PriorSetConfig, steps: int, seed: int):
    """Profiles ``steps`` training steps; returns (ms per step of each section and the whole, top ops)."""
    _train_steps(encoder, data, priors, 2, seed)  # warm-up
    with profile(activities=[ProfilerActivity.CPU]) as prof:
        whole = _train_steps(encoder, data, priors, steps, seed + 1) * 1000
    events = {e.key: e for e in prof.key_averages()}
    counts = {name: events[name].count if name in events else 0 for name in SECTIONS}
    # per step: each section's time over the steps it ran in (the partner check adds partner searches)
    per_step = {name: events[name].cpu_time_total / 1000 / events[name].count if counts[name] else 0.0
                for name in SECTIONS}
    per_step["other"] = max(0.0, whole - sum(per_step.values()))
    per_step["whole step"] = whole
    ops = sorted((e for e in prof.key_averages() if e.key.startswith("aten::")), key=lambda e: -e.self_cpu_time_total)
    return per_step, ops


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=30000)
    parser.add_argument("--steps", type=int, default=8)
    parser.add_argument("--sets", default="set2,set3")
    parser.add_argument("--encoder", default="early_fusion")
    parser.add_argument("--top", type=int, default=10)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    console = Console(width=150)
    data = SrlData.from_arrays(collect(args.samples, args.seed), torch.device("cpu"))
    auto = resolve_precision("auto", torch.device("cpu"))
    kinds = [("fp32", None)] + ([("bf16", torch.bfloat16)] if auto.name == "bf16" else [])
    initial = initial_encoder(args.encoder, args.seed)
    results, tops = {}, {}
    for name in args.sets.split(","):
        priors = to_object(compose_config("train_srl", [f"priors={name}"]).priors, PriorSetConfig)
        for kind, dtype in kinds:
            encoder = copy.deepcopy(initial).set_precision(dtype)
            results[name, kind], tops[name, kind] = profiled_steps(encoder, data, priors, args.steps, args.seed)
    table = Table(title=f"SRL step breakdown, ms per step ({args.encoder}, {args.samples} samples, batch 256, "
                        f"{args.steps} profiled steps, torch threads {torch.get_num_threads()})")
    table.add_column("part")
    for key in results:
        table.add_column(" ".join(key), justify="right")
    for part in (*SECTIONS, "other", "whole step"):
        table.add_row(part.removeprefix("srl."), *(f"{results[k][part]:.1f}" for k in results))
    console.print(table)
    for key, ops in tops.items():
        total = sum(e.self_cpu_time_total for e in ops)
        console.print(f"top ops, {' '.join(key)}: " + ", ".join(
            f"{e.key.removeprefix('aten::')} {100 * e.self_cpu_time_total / total:.0f}%" for e in ops[: args.top]))
    if ("set2", kinds[-1][0]) in results and ("set3", kinds[-1][0]) in results:
        kind = kinds[-1][0]
        ratio = results["set2", kind]["whole step"] / results["set3", kind]["whole step"]
        console.print(f"set2 / set3 time per step ({kind}): {ratio:.2f}x")


if __name__ == "__main__":
    main()
