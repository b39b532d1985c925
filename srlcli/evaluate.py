"""srl evaluate: metrics of an SRL run, an RL run, or both (thesis 3.3.1, 5, appendix E).

An SRL run gets ``metrics.json``, ``pc_correlation.csv`` (tables E.1-E.4) and ``explained_variance.csv`` in
its folder, for its training data, the near-wall subset of it, and optionally a test set; an RL run gets
``metrics.json`` with its hits, rewards and outcomes.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import torch
from omegaconf import DictConfig

from srlcli.analysis.metrics import near_wall, representation_metrics, rl_metrics
from srlcli.data.dataset import file_sha256, load_dataset
from srlcli.errors import ArtefactError
from srlcli.paths import RL_FILES, SRL_FILES, atomic_write, dataset_path, rl_run_dir, srl_run_dir
from srlcli.progress import stderr_console
from srlcli.schema import EvaluateConfig, to_object, validate_evaluate
from srlcli.srl.checkpoint import load_encoder, read_checkpoint
from srlcli.srl.encoders import ARCHITECTURES
from srlcli.srl.trainer import SrlData, encode_dataset

METRICS_FILE = "metrics.json"


def srl_run_files(c: EvaluateConfig) -> dict[str, Path]:
    """The SRL run's files; raises ArtefactError if the run is missing or unfinished."""
    run_dir = srl_run_dir(c.out_root, c.env.name, c.srl_run)
    files = {k: run_dir / v for k, v in SRL_FILES.items()}
    if not files["encoder"].exists():
        raise ArtefactError(f"no SRL run at {run_dir}; run `srl train-srl env={c.env.name} priors={c.priors.name} "
                            f"encoder={c.encoder.name} seed={c.seed}` first")
    if not files["states"].exists():
        epoch = read_checkpoint(files["encoder"]).get("epoch")
        raise ArtefactError(f"the SRL run at {run_dir} is incomplete (stopped after epoch {epoch}, no states.npz); "
                            "run its `srl train-srl` again with overwrite=true")
    return files


def rl_run_files(c: EvaluateConfig) -> dict[str, Path]:
    """The RL run's files; raises ArtefactError if the run is missing or unfinished."""
    run_dir = rl_run_dir(c.out_root, c.env.name, c.rl_run)
    files = {k: run_dir / v for k, v in RL_FILES.items()}
    if files["actor"].exists():
        _check_finite_run(files, run_dir)
        return files
    if files["checkpoint"].exists():
        done = len(pd.read_csv(files["episodes"])) if files["episodes"].exists() else 0
        raise ArtefactError(f"the RL run at {run_dir} is incomplete (checkpointed after {done} episodes); "
                            "continue it with its `srl train-rl ... resume=true`")
    raise ArtefactError(f"no RL run at {run_dir}; run `srl train-rl env={c.env.name} state={c.state.source.value} "
                        f"seed={c.seed}` (with the same priors/encoder/target) first")


def _check_finite_run(files: dict[str, Path], run_dir: Path) -> None:
    """Refuses a run that diverged: a non-finite reward or trajectory value, or a loss that turned NaN
    after it was finite (before the replay holds a batch there is no loss, NaN by design)."""
    episodes = pd.read_csv(files["episodes"])
    problems = [f"{col} in episode {int(episodes['episode'][~np.isfinite(episodes[col])].iloc[0])}"
                for col in ("reward", "terminal_reward") if not np.isfinite(episodes[col]).all()]
    for col in ("critic_loss", "actor_loss"):
        values = episodes[col].to_numpy(float)
        finite = np.isfinite(values)
        if finite.any() and not finite[int(np.argmax(finite)):].all():
            problems.append(f"{col} in episode {int(episodes['episode'].iloc[np.flatnonzero(~finite)[-1]])}")
    with np.load(files["trajectories"]) as traj:
        problems += [f"trajectory {k}" for k in ("pose", "action", "reward", "q") if k in traj
                     and not np.isfinite(traj[k]).all()]
    if problems:
        raise ArtefactError(f"the RL run at {run_dir} has non-finite values ({', '.join(problems)}): it diverged; "
                            "train it again with overwrite=true and smaller rl.lr_critic / rl.lr_actor")


@dataclass
class Representation:
    """A state set with the ground truth and rewards it is judged against."""

    states: np.ndarray
    pose: np.ndarray
    reward: np.ndarray
    lidar: np.ndarray


def training_representation(c: EvaluateConfig, files: dict[str, Path]) -> Representation:
    """The run's states on its own training dataset (states.npz), checked against the dataset's hash."""
    ck = read_checkpoint(files["encoder"])
    data_file = dataset_path(c.out_root, c.env.name, ck["config"]["dataset"])
    if not data_file.exists():
        raise ArtefactError(f"the dataset {data_file} of SRL run {files['encoder'].parent} is gone; "
                            f"run `srl collect env={c.env.name}` again")
    with np.load(files["states"]) as npz:
        states, sha = npz["states"], str(npz["dataset_sha256"])
    if sha != file_sha256(data_file):
        raise ArtefactError(f"{data_file} changed since SRL run {files['encoder'].parent} was trained; "
                            "train it again with overwrite=true")
    arrays = load_dataset(data_file).arrays
    n = len(states)  # a max_samples run encoded the first n samples
    return Representation(states, arrays["pose"][:n], arrays["reward"][:n], arrays["lidar"][:n])


def test_representation(c: EvaluateConfig, files: dict[str, Path], check_encoder: bool = True) -> Representation:
    """The encoder's states on the test dataset ``test_dataset`` (for example gathered by a trained actor).
    With ``check_encoder``, a checkpoint that is not recurrent as ``c.encoder`` says is refused."""
    data_file = dataset_path(c.out_root, c.env.name, c.test_dataset)
    if not data_file.exists():
        raise ArtefactError(f"no test dataset at {data_file}; gather it with `srl collect env={c.env.name} "
                            f"name={c.test_dataset} policy=actor actor_run=<an RL run>`")
    dataset = load_dataset(data_file)
    expect = dict(recurrent=ARCHITECTURES[c.encoder.arch].recurrent, encoder_name=c.encoder.name) \
        if check_encoder else {}
    encoder, _ = load_encoder(files["encoder"], **expect)  # in its training precision, as states.npz
    data = SrlData.from_arrays(dataset.arrays, torch.device("cpu"))
    states = encode_dataset(encoder, data)
    a = dataset.arrays
    return Representation(states, a["pose"], a["reward"], a["lidar"])


def _json(path: Path, payload: dict[str, Any]) -> None:
    with atomic_write(path) as tmp:
        tmp.write_text(json.dumps(payload, indent=2, allow_nan=True) + "\n")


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
            result = representation_metrics(rep.states[m], rep.pose[m], rep.reward[m], c.knn.k, c.knn.samples,
                                            c.seed)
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
    metrics = {"run": str(files["actor"].parent), **rl_metrics(pd.read_csv(files["episodes"]), c.last_episodes)}
    _json(files["actor"].parent / METRICS_FILE, metrics)
    return metrics


def main(cfg: DictConfig) -> dict[str, Any]:
    """Runs the stage for a composed ``evaluate`` config; returns {"srl": ..., "rl": ...} metrics."""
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
        console.print(f"SRL {m['run']}: GTC x {g['x']:.2f} y {g['y']:.2f} theta {g['theta']:.2f} "
                      f"(mean {g['mean']:.2f}), "
                      f"KNN-MSE {t['knn_mse_xy']:.3f} m^2, PC1-2 explain "
                      f"{sum(t['explained_variance'][:2]):.0%}" + (
                          f"; test GTC mean {m['test']['gtc']['mean']:.2f}" if "test" in m else ""))
    if rl_files is not None:
        out["rl"] = m = evaluate_rl(c, rl_files)
        console.print(f"RL {m['run']}: {m['hits_last']} target hits in the last {m['last']} episodes, mean reward "
                      f"{m['mean_reward_last']:.1f}, " + (
                          f"solved after episode {m['solved_after_episode']}" if m["solved_after_episode"] is not None
                          else "never solved (no 10-episode window of 90% hits to the end)") + "; outcomes "
                      + ", ".join(f"{k} {v}" for k, v in m["outcomes"].items()))
    return out
