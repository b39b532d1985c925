"""Recurrent SRL training throughput at L = 8 and L = 16 next to the non-recurrent encoder, on the same data.

Each encoder trains one epoch of its thesis configuration (non-recurrent: early fusion, set 3, batch 256;
recurrent: fig. 4.8 with set3_recurrent, batch 128 sequences) on the same in-memory dataset, ``--repeats``
times, interleaved; the best epoch counts. A recurrent step encodes (L + 1) observations per sequence for
the anchors and again for their partners, so the table gives steps/s, anchors/s and the time per step
relative to the non-recurrent encoder, and the projected thesis-scale training time (30000 samples of the
room, the configured epochs).

Run: ``.venv/bin/python bench/bench_recurrent.py [--env l_shape_one_color] [--samples 6000] [--repeats 2]``.
Exits 0 unless something raises; the numbers are informative.
"""

from __future__ import annotations

import argparse
import copy

import srlcli.sim  # noqa: F401  (first: it imports pybullet with its build-time banner silenced)

# isort: split
import torch
from bench_srl import collect  # the bench scripts' folder is on sys.path when run as a script
from omegaconf import OmegaConf
from rich.console import Console
from rich.table import Table

from srlcli.config import compose_config
from srlcli.schema import PriorSetConfig, to_object
from srlcli.srl.encoders import ObservationSpec, build_encoder, encoder_options
from srlcli.srl.memory import check_sequences
from srlcli.srl.trainer import SrlData, train_encoder, training_priors

THESIS_SAMPLES = 30000


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env", default="l_shape_one_color")
    parser.add_argument("--samples", type=int, default=6000)
    parser.add_argument("--repeats", type=int, default=2)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    console = Console(width=150)
    arrays = collect(args.samples, args.seed, args.env)
    spec = ObservationSpec((24, 32, 3), 40, 3.5)
    cases = {"early_fusion (non-recurrent)": ("early_fusion", 0), "recurrent, L = 8": ("recurrent", 8),
             "recurrent, L = 16": ("recurrent", 16)}
    setups = {}
    for label, (encoder, length) in cases.items():
        cfg = compose_config("train_srl", [f"env={args.env}", f"method={encoder}", "priors.epochs=1"])
        options = encoder_options(OmegaConf.to_container(cfg.encoder, resolve=True))
        torch.manual_seed(args.seed)
        initial = build_encoder(cfg.encoder.arch, spec, **options)
        priors = to_object(cfg.priors, PriorSetConfig)
        data = SrlData.from_arrays(arrays, torch.device("cpu"), length)
        epochs = int(compose_config("train_srl", [f"env={args.env}", f"method={encoder}"]).priors.epochs)
        setups[label] = (initial, priors, data, epochs, length)
    best: dict[str, float] = {}
    steps: dict[str, int] = {}
    for _ in range(args.repeats):
        for label, (initial, priors, data, _, _) in setups.items():
            log = train_encoder(copy.deepcopy(initial), data, priors, seed=args.seed)[0]
            best[label] = min(best.get(label, float("inf")), log.seconds / log.steps)
            steps[label] = log.steps
    console.print(f"dataset: {args.samples} samples of {args.env} (OU exploration, seed {args.seed}), "
                  f"{int(arrays['episode_end'].sum())} episodes; torch threads {torch.get_num_threads()}; "
                  f"best of {args.repeats}")
    table = Table(title="SRL training throughput, same data: recurrent vs non-recurrent")
    for column in ("encoder", "batch", "steps/s", "anchors/s", "time/step vs non-rec.", "thesis-scale time"):
        table.add_column(column, justify="left" if column == "encoder" else "right")
    base = next(iter(cases))
    for label, (_, priors, data, epochs, length) in setups.items():
        batch = training_priors(priors, length).batch_size
        heads = len(data.memory.candidates) / len(arrays["reward"])  # share of samples that head a sequence
        if length:
            check_sequences(data.episode_end, length, batch)
        thesis_steps = int(THESIS_SAMPLES * heads) // batch * epochs
        minutes = thesis_steps * best[label] / 60
        table.add_row(label, str(batch), f"{1 / best[label]:.2f}", f"{batch / best[label]:.0f}",
                      f"{best[label] / best[base]:.2f}x", f"{minutes:.0f} min ({epochs} epochs x "
                      f"{thesis_steps // epochs} steps)")
    console.print(table)


if __name__ == "__main__":
    main()
