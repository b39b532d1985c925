"""SRL training steps/s in float32 and bfloat16 (precision=fp32 / bf16), for the default and the thesis-width
encoders, and how close bfloat16 stays to float32 on what the priors need.

Each encoder trains set 3 for ``--steps`` steps from the same initial weights and anchors in each precision,
``--repeats`` times interleaved; the best median step time counts. The bar: bfloat16 at least 2x float32's
steps/s for the default encoder. On a CPU without AMX or AVX512-BF16 units it says so and skips bfloat16.
The closeness table compares, on the same weights and batch: the state, its step-to-step difference
s_{t+1} - s_t (what temporal coherence, proportionality and repeatability look at), the prior loss and its
gradient, against float32; and, as the reason the head stays float32, the same difference computed from a
state rounded to bfloat16.

Run: ``.venv/bin/python bench/bench_precision.py [--samples 6000] [--steps 12] [--repeats 2] [--threads 1]``.
"""

from __future__ import annotations

import argparse
import copy
import dataclasses
import time

import srlcli.sim  # noqa: F401  (first: it imports pybullet with its build-time banner silenced)

# isort: split
import numpy as np
import torch
from bench_srl import collect
from omegaconf import OmegaConf
from rich.console import Console
from rich.table import Table

from srlcli.config import compose_config
from srlcli.runtime import resolve_precision
from srlcli.schema import PriorSetConfig, to_object
from srlcli.srl.encoders import ObservationSpec, build_encoder, encoder_options
from srlcli.srl.trainer import PriorLoss, SrlData, l2_penalty, train_encoder

BAR = 2.0  # bf16 steps/s / fp32 steps/s, default encoder
ENCODERS = ("early_fusion", "early_fusion_thesis", "late_fusion")


def initial_encoder(name: str, seed: int):
    cfg = OmegaConf.to_container(compose_config("train_srl", [f"encoder={name}"]).encoder, resolve=True)
    torch.manual_seed(seed)
    return build_encoder(cfg["arch"], ObservationSpec((24, 32, 3), 40, 3.5), **encoder_options(cfg))


def step_seconds(encoder, data: SrlData, priors: PriorSetConfig, steps: int, seed: int) -> float:
    """Median seconds of one whole training step (partners, forward, priors, backward, Adam), first two
    steps left out (warm-up)."""
    encoder.train()
    optimizer = torch.optim.Adam(encoder.parameters(), lr=priors.lr)
    rng = np.random.default_rng(seed)
    loss_fn = PriorLoss(priors, data, rng)
    times = []
    for _ in range(steps + 2):
        anchors = rng.choice(data.memory.candidates, priors.batch_size, replace=False)
        start = time.perf_counter()
        loss, _ = loss_fn(encoder, anchors, loss_fn.partners(anchors)[0])
        loss = loss + priors.l2_weight * l2_penalty(encoder)
        optimizer.zero_grad(set_to_none=True)
        loss.backward()
        optimizer.step()
        times.append(time.perf_counter() - start)
    return float(np.median(times[2:]))


def closeness(data: SrlData, priors: PriorSetConfig, seed: int) -> dict[str, float]:
    """bf16 against fp32 on the same weights (after one epoch of training) and the same batch."""
    encoder = initial_encoder("early_fusion", seed)
    train_encoder(encoder, data, dataclasses.replace(priors, epochs=1), seed)
    encoder.eval()
    index = torch.as_tensor(data.memory.candidates[:512])
    states = {}
    for name, dtype in (("fp32", None), ("bf16", torch.bfloat16)):
        with torch.no_grad():
            e = encoder.set_precision(dtype)
            states[name] = (e(data.observations(index)), e(data.observations(index + 1)))
    (s, s_next), (b, b_next) = states["fp32"], states["bf16"]
    ds = s_next - s
    rel = lambda x, ref: float((x - ref).norm() / ref.norm())  # noqa: E731
    out = {"state |s_t+1 - s_t| / |s_t|": float(ds.norm(dim=1).mean() / s.norm(dim=1).mean()),
           "state s_t": rel(b, s), "difference s_t+1 - s_t": rel(b_next - b, ds),
           "difference from a state rounded to bf16": rel(s_next.bfloat16().float() - s.bfloat16().float(), ds)}
    encoder.train()
    anchors = np.random.default_rng(seed).choice(data.memory.candidates, priors.batch_size, replace=False)
    results = {}
    for name, dtype in (("fp32", None), ("bf16", torch.bfloat16)):
        e = copy.deepcopy(encoder).set_precision(dtype)
        loss_fn = PriorLoss(priors, data, np.random.default_rng(seed))
        torch.manual_seed(seed)
        loss, _ = loss_fn(e, anchors, loss_fn.partners(anchors)[0])
        loss.backward()
        results[name] = (loss.detach(), torch.cat([p.grad.flatten() for p in e.parameters()]))
    out["prior loss"] = rel(results["bf16"][0], results["fp32"][0])
    out["gradient"] = rel(results["bf16"][1], results["fp32"][1])
    out["gradient cosine"] = float(torch.nn.functional.cosine_similarity(results["bf16"][1], results["fp32"][1],
                                                                         dim=0))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=6000)
    parser.add_argument("--steps", type=int, default=12)
    parser.add_argument("--repeats", type=int, default=2)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    console = Console(width=150)
    precision = resolve_precision("auto", torch.device("cpu"))
    console.print(f"precision=auto here: {precision.name} ({precision.reason}); torch threads "
                  f"{torch.get_num_threads()}; set 3, batch 256, {args.samples} samples of small_square")
    data = SrlData.from_arrays(collect(args.samples, args.seed), torch.device("cpu"))
    priors = to_object(compose_config("train_srl", ["priors=set3"]).priors, PriorSetConfig)
    kinds = [("fp32", None)] + ([("bf16", torch.bfloat16)] if precision.name == "bf16" else [])
    initial = {name: initial_encoder(name, args.seed) for name in ENCODERS}
    best: dict[tuple[str, str], float] = {}
    for _ in range(args.repeats):
        for name in ENCODERS:
            for kind, dtype in kinds:
                seconds = step_seconds(copy.deepcopy(initial[name]).set_precision(dtype), data, priors, args.steps,
                                       args.seed)
                best[name, kind] = min(best.get((name, kind), float("inf")), seconds)
    table = Table(title=f"SRL training step, fp32 against bf16 (median of {args.steps} steps, best of {args.repeats})")
    for column in ("encoder", "fp32 steps/s", "fp32 ms/step", "bf16 steps/s", "bf16 ms/step", "bf16 speed-up"):
        table.add_column(column, justify="left" if column == "encoder" else "right")
    for name in ENCODERS:
        fp32 = best[name, "fp32"]
        row = [name, f"{1 / fp32:.2f}", f"{1000 * fp32:.0f}"]
        if (name, "bf16") in best:
            bf16 = best[name, "bf16"]
            row += [f"{1 / bf16:.2f}", f"{1000 * bf16:.0f}", f"{fp32 / bf16:.2f}x"]
        else:
            row += ["-", "-", "skipped: no bf16 units"]
        table.add_row(*row)
    console.print(table)
    if precision.name != "bf16":
        console.print("this CPU has no bfloat16 units: bf16 columns skipped")
        return
    ratio = best["early_fusion", "fp32"] / best["early_fusion", "bf16"]
    console.print(f"{'PASS' if ratio >= BAR else 'MISS'}: bf16 is {ratio:.2f}x fp32 for the default encoder "
                  f"(bar {BAR}x)")
    close = Table(title="bf16 against fp32 on the same weights and batch (relative error, default encoder)")
    close.add_column("quantity")
    close.add_column("value", justify="right")
    for key, value in closeness(data, priors, args.seed).items():
        close.add_row(key, f"{value:.4f}")
    console.print(close)


if __name__ == "__main__":
    main()
