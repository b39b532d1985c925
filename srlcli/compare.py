"""srl compare: SRL runs of one room side by side, with their RL runs (thesis 5.3, appendix E).

The thesis's RQ2 comparison of the recurrent and the non-recurrent encoder: principal components and t-SNE
of each representation (figs. 5.18, 5.19), the near-wall subset (5.21), the policy-gathered test set (5.23,
E.1), the correlation of the ground truth with PCs 1-4 on training and test data (tables E.1-E.4), and the
episode reward and target hits of the RL runs on them (5.22, 5.24). Writes
``outputs/<env>/compare/<name>/``: pca.png, tsne.png, near_wall_pca.png, test_pca.png and test_tsne.png
(with a test set), rewards.png, pc_correlation.csv / .md and summary.csv.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from omegaconf import DictConfig

from srlcli.analysis.metrics import gtc, near_wall, pc_correlation
from srlcli.analysis.outcomes import rl_metrics
from srlcli.errors import ArtefactError
from srlcli.outcome import StageResult
from srlcli.plots.compare import rewards_and_hits, side_by_side_pca, side_by_side_tsne
from srlcli.progress import stderr_console
from srlcli.runs import (
    RL_FILES,
    SRL_FILES,
    atomic_write,
    compare_dir,
    ensure_writable_dir,
    rl_run_dir,
    rl_run_on,
    srl_run_dir,
)
from srlcli.runs.finished import finished_srl_files, test_representation, training_representation
from srlcli.runs.records import read_episodes
from srlcli.schema import CompareConfig, to_object, validate_compare

SETS = {"train": "training data", "train_near_wall": "training data near the walls", "test": "test data"}


def srl_files(c: CompareConfig, run: str) -> dict[str, Path]:
    """A finished SRL run's files; raises ArtefactError naming the run if it is missing or unfinished."""
    run_dir = srl_run_dir(c.out_root, c.env.name, run)
    have = sorted(p.parent.name for p in run_dir.parent.glob(f"*/{SRL_FILES['states']}"))
    return finished_srl_files(c.out_root, c.env.name, run,
                              f"no finished SRL run '{run}' at {run_dir}; finished runs in {c.env.name}: "
                              f"{', '.join(have) or 'none'} (train it with `srl train-srl env={c.env.name} ...`)")


def _bold_max(frame: pd.DataFrame) -> pd.DataFrame:
    """Each row's largest |r| in bold, as in tables E.1-E.4."""
    out = frame.map(lambda v: f"{v:.2f}")
    for gt, row in frame.iterrows():
        best = row.abs().idxmax()
        out.loc[gt, best] = f"**{row[best]:.2f}**"
    return out


def correlation_tables(tables: dict[tuple[str, str], pd.DataFrame]) -> str:
    """Tables E.1-E.4 as markdown: per run and set, Pearson r of x, y, theta with PCs 1-4."""
    lines = []
    for (run, subset), frame in tables.items():
        shown = _bold_max(frame)
        lines += [f"### {run}: {SETS[subset]}", "", "| | " + " | ".join(shown.columns) + " |",
                  "|---|" + "---|" * len(shown.columns)]
        lines += [f"| {gt} | " + " | ".join(row) + " |" for gt, row in shown.iterrows()]
        lines.append("")
    return "\n".join(lines)


def run(cfg: DictConfig) -> StageResult:
    """Runs the comparison for a composed ``compare`` config; returns its folder as the run, with metrics
    {run: headline numbers}."""
    c: CompareConfig = to_object(cfg, CompareConfig)
    validate_compare(c)
    console = stderr_console()
    files = {run: srl_files(c, run) for run in c.runs}  # every input checked before anything is written
    rl_names = list(c.rl_runs) or [rl_run_on(run, c.env.target) for run in c.runs]
    rl_found = {run: rl_run_dir(c.out_root, c.env.name, name) / RL_FILES["episodes"]
                for run, name in zip(c.runs, rl_names, strict=True)}
    rl_found = {run: path for run, path in rl_found.items() if (path.parent / RL_FILES["actor"]).exists()}
    if c.rl_runs and len(rl_found) < len(c.runs):
        missing = [n for run, n in zip(c.runs, rl_names, strict=True) if run not in rl_found]
        raise ArtefactError(f"no finished RL run {', '.join(missing)} in {c.env.name}; run its `srl train-rl` first")
    train = {run: training_representation(c, f) for run, f in files.items()}
    # each run's own checkpoint, whatever its architecture: no encoder config to check it against
    test = ({run: test_representation(c, f, check_encoder=False) for run, f in files.items()}
            if c.test_dataset else {})

    out = compare_dir(c.out_root, c.env.name, c.name)
    ensure_writable_dir(out)
    title = f"{c.env.name}"
    pairs = {run: (rep.states, rep.reward) for run, rep in train.items()}
    walls = {run: near_wall(rep.lidar, c.near_wall_m) for run, rep in train.items()}
    side_by_side_pca(pairs, f"{title}: first two principal components (training data)", out / "pca.png")
    side_by_side_tsne(pairs, f"{title}: t-SNE (training data)", out / "tsne.png", c.tsne_samples, c.seed)
    if all(m.sum() > 2 for m in walls.values()):
        side_by_side_pca(pairs, f"{title}: PCA of the samples near the walls (lidar < {c.near_wall_m} m)",
                         out / "near_wall_pca.png", mask=walls)
    if test:
        test_pairs = {run: (rep.states, rep.reward) for run, rep in test.items()}
        side_by_side_pca(test_pairs, f"{title}: principal components (test data {c.test_dataset})",
                         out / "test_pca.png")
        side_by_side_tsne(test_pairs, f"{title}: t-SNE (test data {c.test_dataset})", out / "test_tsne.png",
                          c.tsne_samples, c.seed)

    tables: dict[tuple[str, str], pd.DataFrame] = {}
    summary = []
    for run in c.runs:
        subsets = {"train": (train[run], np.ones(len(train[run].states), bool)), "train_near_wall": (train[run],
                                                                                                     walls[run])}
        if run in test:
            subsets["test"] = (test[run], np.ones(len(test[run].states), bool))
        row: dict[str, Any] = {"run": run}
        for subset, (rep, mask) in subsets.items():
            if mask.sum() < 5:
                continue
            tables[(run, subset)] = pc_correlation(rep.states[mask], rep.pose[mask], names=rep.names)
            row[f"gtc_mean_{subset}"] = gtc(rep.states[mask], rep.pose[mask], rep.names)["mean"]
        if run in rl_found:
            metrics = rl_metrics(read_episodes(rl_found[run]))
            row.update(rl_run=rl_found[run].parent.name, episodes=metrics["episodes"],
                       hits_last100=metrics["hits_last"], hits_total=int(metrics["outcomes"]["target"]))
        summary.append(row)
    rows = [{"run": run, "set": subset, "ground_truth": gt, **frame.loc[gt].to_dict()}
            for (run, subset), frame in tables.items() for gt in frame.index]
    with atomic_write(out / "pc_correlation.csv") as tmp:
        pd.DataFrame(rows).to_csv(tmp, index=False, float_format="%.4f")
    with atomic_write(out / "pc_correlation.md") as tmp:
        tmp.write_text(f"# {c.env.name}: Pearson r of the ground truth with PCs 1-4 (tables E.1-E.4)\n\n"
                       + correlation_tables(tables))
    with atomic_write(out / "summary.csv") as tmp:
        pd.DataFrame(summary).to_csv(tmp, index=False, float_format="%.4f")
    if rl_found:
        rewards_and_hits({run: read_episodes(path) for run, path in rl_found.items()},
                         f"{title}, target {c.env.target}: RL on each representation", out / "rewards.png")
    for row in summary:
        hits = (f", RL {row['rl_run']}: {row['hits_last100']} hits in the last 100 of {row['episodes']}"
                if "rl_run" in row else ", no finished RL run")
        test_gtc = f", test {row['gtc_mean_test']:.2f}" if "gtc_mean_test" in row else ""
        console.print(f"{row['run']}: GTC mean train {row['gtc_mean_train']:.2f}{test_gtc}{hits}")
    console.print(f"wrote [bold]{out}[/]: " + ", ".join(sorted(p.name for p in out.iterdir())))
    return StageResult("compare", run=out, metrics={row["run"]: row for row in summary})
