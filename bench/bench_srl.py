"""SRL training steps/s per prior set on the same data and encoder, and each set's ratio to set 3.

The conditional sets (1, 2) must find partners (algorithms 3, 4) on every step; the bar is that this costs
at most 1.3x the continuous set 3's time per step. Each set trains one epoch on the same dataset from the
same initial weights, ``--repeats`` times, interleaved; the best epoch time counts (the partner probe
before training is not timed).

Run: ``.venv/bin/python bench/bench_srl.py [--samples 8000] [--encoder late_fusion] [--repeats 3]``. The dataset is
collected in memory once (random OU exploration of the small square). Exits 0 unless
something raises; the bar is informative (PASS / MISS).
"""

from __future__ import annotations

import argparse
import copy
import time

import srlcli.sim  # noqa: F401  (first: it imports pybullet with its build-time banner silenced)

# isort: split
import numpy as np
import torch
from omegaconf import OmegaConf
from rich.console import Console
from rich.table import Table

from srlcli.config import compose_config
from srlcli.data.exploration import explore
from srlcli.noise import OrnsteinUhlenbeckNoise
from srlcli.runtime import resolve_precision
from srlcli.schema import CollectConfig, PriorSetConfig, to_object
from srlcli.sim.env import NavigationEnv
from srlcli.srl.encoders import ObservationSpec, build_encoder
from srlcli.srl.trainer import PriorLoss, SrlData, train_encoder

BAR = 1.3  # conditional set time per step / set 3 time per step
SETS = ("set1", "set2", "set3", "set4", "no_conditions")


def collect(samples: int, seed: int, env_name: str = "small_square") -> dict[str, np.ndarray]:
    """``samples`` of random OU exploration in ``env_name``, in memory (shared with bench_recurrent.py)."""
    c = to_object(compose_config("collect", [f"env={env_name}", f"samples={samples}", f"seed={seed}"]),
                  CollectConfig)
    env = NavigationEnv(c.env, c.robot)
    try:
        noise = OrnsteinUhlenbeckNoise(2, c.noise.theta, c.noise.sigma, np.random.default_rng(seed))
        return explore(env, samples, noise, seed)
    finally:
        env.close()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=8000)
    parser.add_argument("--encoder", default=None, help="an encoder config (default: train-srl's default)")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    console = Console(width=150)

    arrays = collect(args.samples, args.seed)
    data = SrlData.from_arrays(arrays, torch.device("cpu"))
    overrides = [f"encoder={args.encoder}"] if args.encoder else []
    enc_cfg = OmegaConf.to_container(compose_config("train_srl", overrides).encoder)
    options = {k: v for k, v in enc_cfg.items() if k not in ("name", "arch")}
    torch.manual_seed(args.seed)
    precision = resolve_precision("auto", torch.device("cpu"))  # as train-srl trains by default
    initial = build_encoder(enc_cfg["arch"], ObservationSpec((24, 32, 3), 40, 3.5), **options)
    initial.set_precision(precision.dtype)
    priors = {name: to_object(compose_config("train_srl", [f"priors={name}", "priors.epochs=1"]).priors,
                              PriorSetConfig) for name in SETS}
    best: dict[str, float] = {}
    steps: dict[str, int] = {}
    yields: dict[str, dict[str, float]] = {}
    console.print(f"dataset: {args.samples} samples of small_square (OU exploration, seed {args.seed}); "
                  f"encoder {enc_cfg['name']} in {precision.name}; batch {priors['set3'].batch_size}; torch threads "
                  f"{torch.get_num_threads()}; best of {args.repeats}")
    for _ in range(args.repeats):
        for name in SETS:
            log = train_encoder(copy.deepcopy(initial), data, priors[name], seed=args.seed)[0]
            per_step = log.seconds / log.steps
            best[name] = min(best.get(name, float("inf")), per_step)
            steps[name], yields[name] = log.steps, log.partner_yield

    search_ms = {}  # the partner search alone, per step: what the conditions cost before any encoding
    for name in SETS:
        loss = PriorLoss(priors[name], data, np.random.default_rng(args.seed))
        batches = [np.random.default_rng([args.seed, i]).choice(data.memory.candidates, priors[name].batch_size,
                                                                 replace=False) for i in range(20)]
        start = time.perf_counter()
        for anchors in batches:
            loss.partners(anchors)
        search_ms[name] = (time.perf_counter() - start) / len(batches) * 1000

    table = Table(title="SRL training throughput, same data and initial encoder")
    for column in ("prior set", "steps", "steps/s", "ms/step", "vs set3 (time)", "partner search ms/step",
                   "partner yield"):
        table.add_column(column, justify="right" if column != "prior set" else "left")
    for name in SETS:
        ratio = best[name] / best["set3"]
        yield_text = ", ".join(f"{c} {y:.0%}" for c, y in yields[name].items()) or "-"
        table.add_row(name, str(steps[name]), f"{1 / best[name]:.2f}", f"{1000 * best[name]:.0f}", f"{ratio:.2f}x",
                      f"{search_ms[name]:.1f}", yield_text)
    console.print(table)
    for name in ("set1", "set2"):
        ratio = best[name] / best["set3"]
        console.print(f"{name}/set3 time per step = {ratio:.2f}x (bar: <= {BAR}x) {'PASS' if ratio <= BAR else 'MISS'}")


if __name__ == "__main__":
    main()
