"""Finished runs, as the stages that read them find them: an SRL or RL run's files (a missing or unfinished
run, or one that diverged, is refused naming the command that makes or finishes it), the states an SRL run's
encoder gives its training data or a test set, and the encoder a train-rl run reads (checked against the room
and robot it drives). evaluate, plot, compare and train-rl read runs through here.
"""

from __future__ import annotations

import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
import torch
import yaml
from omegaconf import OmegaConf

from srlcli.data.dataset import load_dataset
from srlcli.errors import ArtefactError
from srlcli.files import file_sha256
from srlcli.rl.curriculum import crash_baseline_steps
from srlcli.rl.state import training_statistics
from srlcli.runs import RL_FILES, SRL_FILES, dataset_path, rl_run_dir, srl_run_dir, srl_run_name
from srlcli.runs.records import read_episodes
from srlcli.schema import CompareConfig, EvaluateConfig, LearnedStateRlConfig, ground_truth_names
from srlcli.srl.checkpoint import load_encoder, read_checkpoint
from srlcli.srl.encoders import ARCHITECTURES
from srlcli.srl.trainer import SrlData, encode_dataset


def srl_run_files(c: EvaluateConfig) -> dict[str, Path]:
    """The SRL run's files; raises ArtefactError if the run is missing or unfinished."""
    return finished_srl_files(c.out_root, c.env.name, c.srl_run,
                              f"no SRL run at {srl_run_dir(c.out_root, c.env.name, c.srl_run)}; run `srl train-srl "
                              f"env={c.env.name} priors={c.priors.name} encoder={c.encoder.name} seed={c.seed}` first")


def finished_srl_files(out_root: str, env: str, run: str, missing: str) -> dict[str, Path]:
    """A finished SRL run's files; raises ArtefactError with ``missing`` when the run does not exist, and
    names the epoch it stopped after when it is unfinished."""
    run_dir = srl_run_dir(out_root, env, run)
    files = {k: run_dir / v for k, v in SRL_FILES.items()}
    if not files["encoder"].exists():
        raise ArtefactError(missing)
    if not files["states"].exists():
        epoch = read_checkpoint(files["encoder"]).get("epoch")
        raise ArtefactError(f"the SRL run at {run_dir} is incomplete (stopped after epoch {epoch}, no states.npz); "
                            "continue it with its `srl train-srl ... resume=true`")
    read_npz(files["states"], ("states", "dataset_sha256"), "train the run again with overwrite=true")
    return files


def read_npz(path: Path, keys: tuple[str, ...], fix: str) -> dict[str, np.ndarray]:
    """The arrays ``keys`` of an .npz file; raises ArtefactError naming the file when it is empty, truncated,
    not an .npz or lacks one of them."""
    try:
        with np.load(path, allow_pickle=False) as npz:
            missing = [k for k in keys if k not in npz.files]
            if missing:
                raise ArtefactError(f"{path} lacks {', '.join(missing)}; {fix}")
            return {k: npz[k] for k in npz.files}
    except (OSError, ValueError, EOFError, zipfile.BadZipFile) as exc:
        text = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise ArtefactError(f"{path} is not a readable .npz file ({text}); {fix}") from None


def rl_run_files(c: EvaluateConfig) -> dict[str, Path]:
    """The RL run's files; raises ArtefactError if the run is missing or unfinished."""
    run_dir = rl_run_dir(c.out_root, c.env.name, c.rl_run)
    files = {k: run_dir / v for k, v in RL_FILES.items()}
    if files["actor"].exists():
        _check_finite_run(files, run_dir)
        return files
    if files["checkpoint"].exists():
        done = _rows(files["episodes"]) if files["episodes"].exists() else 0
        raise ArtefactError(f"the RL run at {run_dir} is incomplete (checkpointed after {done} episodes); "
                            "continue it with its `srl train-rl ... resume=true`")
    raise ArtefactError(f"no RL run at {run_dir}; run `srl train-rl env={c.env.name} state={c.state.source.value} "
                        f"seed={c.seed}` (with the same priors/encoder/target) first")


def _rows(path: Path) -> int | str:
    """The rows of an unfinished run's episodes.csv so far ("?" where it cannot be read)."""
    try:
        return len(pd.read_csv(path))
    except (pd.errors.EmptyDataError, pd.errors.ParserError, UnicodeDecodeError):
        return "?"


def crash_baseline(c: EvaluateConfig, files: dict[str, Path]) -> float | None:
    """The crash check's baseline (``analysis.outcomes.crash_optimum``) for an RL run whose config.yaml names a
    start curriculum: the steps of the shortest drive from the room's start (``rl.curriculum``)."""
    rl = read_run_config(files["config"]).get("rl") or {}
    return crash_baseline_steps(c.env, int(rl.get("start_curriculum") or 0), c.robot.collision_distance_m)


def read_run_config(path: Path) -> dict:
    """A run's config.yaml as a dict; raises ArtefactError naming the file when it is not a YAML mapping."""
    try:
        value = OmegaConf.to_container(OmegaConf.load(path))
    except (OSError, ValueError, yaml.YAMLError) as exc:
        raise ArtefactError(f"{path} is not a readable run config ({type(exc).__name__}); train the run again "
                            "with overwrite=true") from None
    if not isinstance(value, dict):
        raise ArtefactError(f"{path} is not a run config (no mapping); train the run again with overwrite=true")
    return value


def _check_finite_run(files: dict[str, Path], run_dir: Path) -> None:
    """Refuses a run that diverged: a non-finite reward or trajectory value, or a loss that turned NaN
    after it was finite (before the replay holds a batch there is no loss, NaN by design)."""
    config = read_run_config(files["config"])
    episodes = read_episodes(files["episodes"], int((config.get("rl") or {}).get("episodes", 0)) or None)
    problems = [f"{col} in episode {int(episodes['episode'][~np.isfinite(episodes[col])].iloc[0])}"
                for col in ("reward", "terminal_reward") if not np.isfinite(episodes[col]).all()]
    for col in ("critic_loss", "actor_loss"):
        values = episodes[col].to_numpy(float)
        finite = np.isfinite(values)
        if finite.any() and not finite[int(np.argmax(finite)):].all():
            problems.append(f"{col} in episode {int(episodes['episode'].iloc[np.flatnonzero(~finite)[-1]])}")
    traj = read_npz(files["trajectories"], ("pose", "action", "reward"), "train the run again with overwrite=true")
    problems += [f"trajectory {k}" for k in ("pose", "action", "reward", "q") if k in traj
                 and not np.isfinite(traj[k]).all()]
    if problems:
        raise ArtefactError(f"the RL run at {run_dir} has non-finite values ({', '.join(problems)}): it diverged; "
                            "train it again with overwrite=true and smaller rl.lr_critic / rl.lr_actor")


@dataclass
class Representation:
    """A state set with the ground truth and rewards it is judged against."""

    states: np.ndarray
    pose: np.ndarray  # [N, K] the ground truth, named by ``names``
    reward: np.ndarray
    lidar: np.ndarray
    names: tuple[str, ...] = ("x", "y", "theta")
    action: np.ndarray | None = None  # [N, A] a_t, for previous_action_r2
    episode: np.ndarray | None = None  # [N] the episode of each sample
    target: np.ndarray | None = None  # [N, 2] the active target, in a room that draws it per episode


def training_representation(c: EvaluateConfig | CompareConfig, files: dict[str, Path]) -> Representation:
    """The run's states on its own training dataset (states.npz), checked against the dataset's hash."""
    ck = read_checkpoint(files["encoder"])
    data_file = dataset_path(c.out_root, c.env.name, ck["config"]["dataset"])
    if not data_file.exists():
        raise ArtefactError(f"the dataset {data_file} of SRL run {files['encoder'].parent} is gone; "
                            f"run `srl collect env={c.env.name}` again")
    npz = read_npz(files["states"], ("states", "dataset_sha256"), "train the run again with overwrite=true")
    states, sha = npz["states"], str(npz["dataset_sha256"])
    if sha != file_sha256(data_file):
        raise ArtefactError(f"{data_file} changed since SRL run {files['encoder'].parent} was trained; "
                            "train it again with overwrite=true")
    arrays = load_dataset(data_file).arrays
    n = len(states)  # a max_samples run encoded the first n samples
    return Representation(states, arrays["pose"][:n], arrays["reward"][:n], arrays["lidar"][:n],
                          ground_truth_names(c.env), arrays["action"][:n], arrays["episode"][:n],
                          arrays["target"][:n] if c.env.target_draw else None)


def test_representation(c: EvaluateConfig | CompareConfig, files: dict[str, Path],
                        check_encoder: bool = True) -> Representation:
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
    return Representation(states, a["pose"], a["reward"], a["lidar"], ground_truth_names(c.env), a["action"],
                          a["episode"], a["target"] if c.env.target_draw else None)


# ---- the encoder a train-rl run reads ----

def encoder_checkpoint(c: LearnedStateRlConfig) -> Path:
    """The encoder.pt that state=srl reads; raises ArtefactError saying which train-srl to run if missing."""
    if c.state.encoder_path:
        path = Path(c.state.encoder_path)
        if not path.exists():
            raise ArtefactError(f"no encoder checkpoint at {path}; check state.encoder_path")
        return path
    path = srl_run_dir(c.out_root, c.env.name, c.state.encoder_run) / SRL_FILES["encoder"]
    if not path.exists():
        default = srl_run_name(c.priors.name, c.encoder.name, c.seed)
        run = "" if c.state.encoder_run == default else f" run={c.state.encoder_run}"
        raise ArtefactError(f"no encoder for state=srl at {path}; run `srl train-srl env={c.env.name} "
                            f"priors={c.priors.name} encoder={c.encoder.name} seed={c.seed}{run}` first")
    return path


def encoder_training_statistics(encoder_file: Path) -> tuple[np.ndarray, np.ndarray]:
    """The mean and std of the encoder's states on its training data (states.npz beside encoder.pt)."""
    states_file = encoder_file.parent / SRL_FILES["states"]
    if not states_file.exists():
        raise ArtefactError(f"state.standardize needs the encoder's training states, but {states_file} is missing; "
                            "name an encoder of a finished train-srl run")
    return training_statistics(read_npz(states_file, ("states",), "train the encoder's run again")["states"])


