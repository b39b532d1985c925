"""srl evaluate: metrics of an SRL run, an RL run, or both (thesis 3.3.1, 5, appendix E).

An SRL run gets ``metrics.json``, ``pc_correlation.csv`` (tables E.1-E.4) and ``explained_variance.csv`` in
its folder, for its training data, the near-wall subset of it, and optionally a test set; an RL run gets
``metrics.json`` with its hits, rewards and outcomes.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from omegaconf import DictConfig
from rich.markup import escape

from srlcli.analysis.metrics import near_wall, representation_metrics, target_probe
from srlcli.analysis.outcomes import crash_warning, rl_metrics
from srlcli.outcome import StageResult
from srlcli.progress import stderr_console
from srlcli.runs import atomic_write, rl_run_dir, srl_run_dir
from srlcli.runs.finished import (
    crash_baseline,
    rl_run_files,
    srl_run_files,
    test_representation,
    training_representation,
)
from srlcli.schema import EvaluateConfig, to_object, validate_evaluate

METRICS_FILE = "metrics.json"


def _json(path: Path, payload: dict[str, Any]) -> None:
    with atomic_write(path) as tmp:
        tmp.write_text(json.dumps(payload, indent=2, allow_nan=True) + "\n")


def cue_hidden_from(env) -> int:
    """The first step of an episode at which every cue of the room is hidden (0: none hides)."""
    return max([cue.visible_steps or 0 for cue in env.cues or []], default=0)


def evaluate_srl(c: EvaluateConfig, files: dict[str, Path]) -> dict[str, Any]:
    """Writes and returns the SRL run's metrics (its checked ``srl_run_files``): training set, its near-wall
    subset, and the test set."""
    sets = {"train": training_representation(c, files)}
    if c.test_dataset:
        sets["test"] = test_representation(c, files)
    metrics: dict[str, Any] = {"run": str(files["encoder"].parent), "near_wall_m": c.near_wall_m}
    pc_rows, ev_rows = [], []
    for name, rep in list(sets.items()):
        mask = near_wall(rep.lidar, c.near_wall_m)
        subsets = {name: np.ones(len(mask), bool)}
        if mask.sum() > c.knn.k:
            subsets[f"{name}_near_wall"] = mask
        for sub, m in subsets.items():
            whole = sub == name  # the previous action needs consecutive samples: not on the near-wall subset
            result = representation_metrics(rep.states[m], rep.pose[m], rep.reward[m], c.knn.k, c.knn.samples,
                                            c.seed, rep.names, rep.action if whole else None,
                                            rep.episode if whole else None)
            if whole and rep.target is not None:  # what the state remembers of a per-episode target
                result["target_probe"] = target_probe(rep.states, rep.pose, rep.target, rep.episode,
                                                      cue_hidden_from(c.env))
            metrics[sub] = result
            for gt, row in result["pc_correlation"].items():
                pc_rows.append({"set": sub, "ground_truth": gt, **row})
            ev_rows += [{"set": sub, "component": i + 1, "explained_variance": v}
                        for i, v in enumerate(result["explained_variance"])]
    run_dir = files["encoder"].parent
    _json(run_dir / METRICS_FILE, metrics)
    for file, rows in (("pc_correlation.csv", pc_rows), ("explained_variance.csv", ev_rows)):
        with atomic_write(run_dir / file) as tmp:
            pd.DataFrame(rows).to_csv(tmp, index=False, float_format="%.4f")
    return metrics


def evaluate_rl(c: EvaluateConfig, files: dict[str, Path]) -> dict[str, Any]:
    """Writes and returns the RL run's metrics from its episodes.csv (its checked ``rl_run_files``)."""
    metrics = {"run": str(files["actor"].parent), **rl_metrics(pd.read_csv(files["episodes"]), c.last_episodes,
                                                               crash_baseline_steps=crash_baseline(c, files))}
    if files["evaluation"].exists():  # the deterministic policy's evaluation episodes, the last one its result
        evaluations = pd.read_csv(files["evaluation"])
        final = evaluations.iloc[-1]
        metrics["evaluation"] = {"after": int(final["after"]), "episodes": int(final["episodes"]),
                                 "success": float(final["success"]), "mean_steps": float(final["mean_steps"]),
                                 "every": evaluations[["after", "success"]].to_dict("records")}
    _json(files["actor"].parent / METRICS_FILE, metrics)
    return metrics


def run(cfg: DictConfig) -> StageResult:
    """Runs the stage for a composed ``evaluate`` config; returns the metrics {"srl": ..., "rl": ...}, with the
    evaluated RL run (or else SRL run) as the run."""
    c: EvaluateConfig = to_object(cfg, EvaluateConfig)
    validate_evaluate(c)
    console = stderr_console()
    # Check every input before writing anything.
    srl_files = srl_run_files(c) if c.what in ("srl", "all") else None
    rl_files = rl_run_files(c) if c.what in ("rl", "all") else None
    out: dict[str, Any] = {}
    if srl_files is not None:
        out["srl"] = m = evaluate_srl(c, srl_files)
        g, t = m["train"]["gtc"], m["train"]
        knn = f"KNN-MSE {t['knn_mse_xy']:.3f} m^2" if "knn_mse_xy" in t else f"KNN-MSE {t['knn_mse']:.3f}"
        console.print(f"SRL {m['run']}: GTC " + " ".join(f"{k} {v:.2f}" for k, v in g.items() if k != "mean")
                      + f" (mean {g['mean']:.2f}), {knn}, PC1-2 explain "
                      f"{sum(t['explained_variance'][:2]):.0%}" + (
                          f", previous action R^2 {t['previous_action_r2']:.2f}"
                          if t.get("previous_action_r2") is not None else "") + (
                          ", target probe {accuracy:.2f} (pose alone {pose_accuracy:.2f}, chance {chance:.2f}) from "
                          "step {from_step}".format(**t["target_probe"]) if t.get("target_probe") else "") + (
                          f"; test GTC mean {m['test']['gtc']['mean']:.2f}" if "test" in m else ""))
    if rl_files is not None:
        out["rl"] = m = evaluate_rl(c, rl_files)
        console.print(f"RL {m['run']}: {m['hits_last']} target hits in the last {m['last']} episodes, mean reward "
                      f"{m['mean_reward_last']:.1f}, " + (
                          f"solved after episode {m['solved_after_episode']}" if m["solved_after_episode"] is not None
                          else "never solved (no 10-episode window of 90% hits to the end)") + "; outcomes "
                      + ", ".join(f"{k} {v}" for k, v in m["outcomes"].items()))
        warning = crash_warning(m["crash_optimum"])
        if warning:
            console.print(f"[yellow]evaluate: warning: {escape(warning)}[/]")
    evaluated = (rl_run_dir(c.out_root, c.env.name, c.rl_run) if rl_files is not None
                 else srl_run_dir(c.out_root, c.env.name, c.srl_run))
    return StageResult("evaluate", run=evaluated, metrics=out)
