"""fp32 against bf16 encoders over seeds: GTC, KNN-MSE, target hits and training time, room by room.

Reads two sweep output roots made with the same rooms, prior set and seeds, one per precision, e.g.

    srl sweep -m env=small_square,large_square priors=set3 seed=0,1,2 precision=fp32 out_root=outputs/precision/fp32
    srl sweep -m env=small_square,large_square priors=set3 seed=0,1,2 precision=bf16 out_root=outputs/precision/bf16

and prints a markdown table per seed and a summary per room over the seeds both precisions finished (mean
over seeds; the bf16 - fp32 difference of the GTC mean; the hits' spread over the seeds of each precision).

Run: ``.venv/bin/python bench/compare_precision.py [--fp32 outputs/precision/fp32] [--bf16 outputs/precision/bf16]
[--envs small_square,large_square] [--run set3-early_fusion]``.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
import pandas as pd


def runs(root: Path, env: str, run: str) -> list[dict]:
    """One row per finished seed of ``run`` in ``env`` under ``root``."""
    rows = []
    for srl_dir in sorted((root / env / "srl").glob(f"{run}-seed*")):
        seed = int(srl_dir.name.rsplit("seed", 1)[1])
        rl_dir = root / env / "rl" / f"{run}-target0-seed{seed}"
        if not (srl_dir / "metrics.json").exists() or not (rl_dir / "metrics.json").exists():
            continue
        srl, rl = (json.loads((d / "metrics.json").read_text()) for d in (srl_dir, rl_dir))
        gtc = srl["train"]["gtc"]
        rows.append({"env": env, "seed": seed, "gtc_x": gtc["x"], "gtc_y": gtc["y"], "gtc_theta": gtc["theta"],
                     "gtc_mean": gtc["mean"], "knn_mse": srl["train"]["knn_mse_xy"], "hits": rl["hits_last"],
                     "srl_seconds": float(pd.read_csv(srl_dir / "losses.csv")["seconds"].sum())})
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fp32", type=Path, default=Path("outputs/precision/fp32"))
    parser.add_argument("--bf16", type=Path, default=Path("outputs/precision/bf16"))
    parser.add_argument("--envs", default="small_square,large_square")
    parser.add_argument("--run", default="set3-early_fusion")
    args = parser.parse_args()
    frames = []
    for precision, root in (("fp32", args.fp32), ("bf16", args.bf16)):
        for env in args.envs.split(","):
            frames.append(pd.DataFrame(runs(root, env, args.run)).assign(precision=precision))
    table = pd.concat(frames, ignore_index=True)
    if table.empty:
        raise SystemExit(f"no finished runs of {args.run} under {args.fp32} or {args.bf16}")
    wide = table.pivot_table(index=["env", "seed"], columns="precision",
                             values=["gtc_x", "gtc_y", "gtc_theta", "gtc_mean", "knn_mse", "hits", "srl_seconds"])
    print("| room | seed | GTC x / y / theta fp32 | bf16 | GTC mean fp32 | bf16 | KNN-MSE fp32 | bf16 "
          "| hits fp32 | bf16 | SRL training s fp32 | bf16 |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    columns = [("gtc_mean", ".3f"), ("knn_mse", ".4f"), ("hits", ".0f"), ("srl_seconds", ".0f")]
    for (env, seed), r in wide.iterrows():
        def cell(metric: str, precision: str, fmt: str, r=r) -> str:
            value = r.get((metric, precision), np.nan)
            return "-" if pd.isna(value) else format(value, fmt)

        xyz = [" / ".join(cell(m, p, ".2f") for m in ("gtc_x", "gtc_y", "gtc_theta")) for p in ("fp32", "bf16")]
        cells = xyz + [cell(m, p, fmt) for m, fmt in columns for p in ("fp32", "bf16")]
        print(f"| {env} | {int(seed)} | " + " | ".join(cells) + " |")
    print()
    print("| room | seeds fp32 / bf16 | GTC mean fp32 | bf16 | bf16 - fp32 | KNN-MSE fp32 | bf16 | hits fp32 (min-max) "
          "| bf16 (min-max) |")
    print("|---|---|---|---|---|---|---|---|---|")
    for env, group in table.groupby("env", sort=False):
        both = set(group[group["precision"] == "fp32"]["seed"]) & set(group[group["precision"] == "bf16"]["seed"])
        group = group[group["seed"].isin(both)]  # the same seeds on both sides
        by = {p: group[group["precision"] == p] for p in ("fp32", "bf16")}
        gtc = {p: by[p]["gtc_mean"].mean() for p in by}
        knn = {p: by[p]["knn_mse"].mean() for p in by}
        hits = {p: f"{by[p]['hits'].mean():.1f} ({by[p]['hits'].min():.0f}-{by[p]['hits'].max():.0f})"
                if len(by[p]) else "-" for p in by}
        print(f"| {env} | {len(by['fp32'])} / {len(by['bf16'])} | {gtc['fp32']:.3f} | {gtc['bf16']:.3f} | "
              f"{gtc['bf16'] - gtc['fp32']:+.3f} | {knn['fp32']:.4f} | {knn['bf16']:.4f} | {hits['fp32']} | "
              f"{hits['bf16']} |")


if __name__ == "__main__":
    main()
