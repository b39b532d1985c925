"""Ground-truth correlation of recurrent SRL runs' states with episode and with window context.

A recurrent encoder trains on windows of L + 1 steps from the zero hidden state; at rollout it either carries
the hidden state through the whole episode (``encoder.context=episode``, the thesis) or runs over the last L
observations only (``window``, what training saw). This re-encodes each run's training data both ways and
prints GTC (max |r| over the state dimensions of x, y, theta, and their mean) next to a non-recurrent run's.

Run: ``.venv/bin/python bench/context_gtc.py --env l_shape_one_color [--out-root outputs] RUN [RUN ...]``.
Informative only: exits 0 unless something raises.
"""

from __future__ import annotations

import argparse

import srlcli.sim  # noqa: F401  (first: it imports pybullet with its build-time banner silenced)

# isort: split
import numpy as np
import torch
from rich.console import Console
from rich.table import Table

from srlcli.analysis.metrics import gtc
from srlcli.data.dataset import first_samples, load_dataset
from srlcli.runs import dataset_path, srl_run_dir
from srlcli.srl.checkpoint import load_encoder
from srlcli.srl.trainer import SrlData, encode_dataset


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", help="SRL run names under <out-root>/<env>/srl/")
    parser.add_argument("--env", default="l_shape_one_color")
    parser.add_argument("--out-root", default="outputs")
    args = parser.parse_args()
    table = Table(title=f"GTC on the training data, {args.env}: x / y / theta (mean)")
    for column in ("run", "samples", "context", "GTC"):
        table.add_column(column)
    for run in args.runs:
        encoder, meta = load_encoder(srl_run_dir(args.out_root, args.env, run) / "encoder.pt")
        arrays = load_dataset(dataset_path(args.out_root, args.env, meta["config"]["dataset"])).arrays
        n = int(meta["dataset"]["samples"])  # a max_samples run trained on the first n samples
        arrays = first_samples(arrays, n)
        data = SrlData.from_arrays(arrays, torch.device("cpu"))
        contexts = ({"episode": "episode", "window": f"window (L = {encoder.sequence_length})"}
                    if encoder.recurrent else {None: "-"})
        for context, label in contexts.items():
            if context:
                encoder.context = context
            with torch.no_grad():
                g = gtc(encode_dataset(encoder, data), np.asarray(arrays["pose"]))
            table.add_row(run, str(n), label, f"{g['x']:.2f} / {g['y']:.2f} / {g['theta']:.2f} ({g['mean']:.2f})")
    Console(width=150).print(table)


if __name__ == "__main__":
    main()
