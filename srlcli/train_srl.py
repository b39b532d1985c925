"""srl train-srl: learn a state encoder from an srl collect dataset with robotic priors (thesis 3.2, 4.2.2), or
with another SRL method (docs/methods.md)."""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import torch
from omegaconf import DictConfig, OmegaConf
from rich.console import Console
from torch import nn

from srlcli import __version__
from srlcli.analysis.representation import ground_truth_correlation
from srlcli.data.dataset import first_samples, load_dataset
from srlcli.errors import ArtefactError
from srlcli.outcome import StageResult
from srlcli.plots.losses import loss_curves
from srlcli.progress import progress_bar, stderr_console
from srlcli.runs import (
    SRL_FILES,
    Decision,
    Found,
    atomic_write,
    config_identity,
    dataset_path,
    decide,
    ensure_writable_dir,
    file_lock,
    file_sha256,
    git_commit,
    run_config,
    srl_run_dir,
)
from srlcli.runtime import Precision, resolve_device, resolve_precision, seed_everything
from srlcli.schema import PriorSetConfig, TrainSrlConfig, ground_truth_names, to_object, validate_train_srl
from srlcli.srl.checkpoint import read_checkpoint, save_encoder
from srlcli.srl.encoders import ARCHITECTURES, ObservationSpec, build_encoder, encoder_options
from srlcli.srl.memory import check_sequences, head_context, training_length
from srlcli.srl.trainer import DivergedError, EpochLog, SrlData, encode_dataset, train_encoder, training_priors
from srlcli.torchio import load_payload, save_payload
from srlcli.tracking import Tracker, tracking

# Keys that say where or on what to run, or where it is reported, not what is learned.
_NOT_IDENTITY = ("overwrite", "resume", "out_root", "device", "logger")


def _write_csv(path: Path, rows: list[dict[str, float]]) -> pd.DataFrame:
    frame = pd.DataFrame(rows)
    with atomic_write(path) as tmp:
        frame.to_csv(tmp, index=False, float_format="%.6g")
    return frame


def run(cfg: DictConfig) -> StageResult:
    """Returns the StageResult of the stage for a composed ``train_srl`` config: the SRL run folder, with the
    last epoch's losses and the states' ground-truth correlation as metrics ({} where the run was there
    already). Raises SrlError for bad input (no dataset, another room's, a run of another config)."""
    c: TrainSrlConfig = to_object(cfg, TrainSrlConfig)
    validate_train_srl(c)
    console = stderr_console()
    data_file = _dataset_file(c)
    run_dir = srl_run_dir(c.out_root, c.env.name, c.run)
    # no other process may train into this folder meanwhile
    with file_lock(run_dir, wait=False), tracking(c.logger, c.out_root, run_dir) as tracker:
        metrics = _train(cfg, c, data_file, run_dir, console, tracker)
    return StageResult("train_srl", run=run_dir, metrics=metrics)


@dataclass(frozen=True)
class _Plan:
    """How the run trains, settled from the config and the dataset before anything is written."""

    precision: Precision  # what is computed in
    recurrent: bool
    length: int  # L of a recurrent encoder's training sequences; 0: single observations
    trained: PriorSetConfig  # the prior set with the batch and lr used (smaller for sequences beyond 16)
    supervised: bool  # the one method that reads the ground truth


def _train(cfg: DictConfig, c: TrainSrlConfig, data_file: Path, run_dir: Path, console: Console,
           tracker: Tracker) -> dict[str, Any]:
    """The stage in the order it runs: the run already there, the dataset, the encoder, training, the
    artefacts; returns the metrics of the StageResult."""
    files = {k: run_dir / v for k, v in SRL_FILES.items()}
    device = resolve_device(c.device)
    precision = resolve_precision(c.precision, device)
    cfg = cfg.copy()
    cfg.precision = precision.name  # what was computed in, not the word asked: auto names no result
    identity = config_identity(cfg, _NOT_IDENTITY)
    decision, resume = _existing_run(c, files, run_dir, identity)
    if decision == Decision.done:
        console.print(f"SRL run [bold]{run_dir}[/] already exists with this config; nothing to do")
        return {}

    robot, arrays = _read_dataset(c, data_file)
    plan = _plan(c, arrays, data_file, precision)
    tracker.start(replace_from=0 if resume is None else resume["epoch"] + 1)  # a tracker down stops it here
    ensure_writable_dir(run_dir)
    if resume is None:  # an overwritten run's states go first: killed, the new run must not read as finished
        files["states"].unlink(missing_ok=True)

    seed_everything(c.seed)
    encoder, options = _build_encoder(cfg, c, plan, robot, arrays, device)
    data = SrlData.from_arrays(arrays, device, plan.length, c.priors.reward_variation, ground_truth=plan.supervised,
                               sequences=c.priors.sequences, burn_in=c.priors.burn_in)
    meta = _run_meta(c, plan, identity, options, data_file, arrays)
    _write_config(files["config"], cfg, precision, tracker, logged=resume is not None)

    writer = _EpochWriter(files, encoder, meta, tracker)
    if resume is not None:
        encoder.load_state_dict(resume["state_dict"])
        writer.rows = list(resume["rows"])
        console.print(f"resuming {run_dir} after epoch {resume['epoch']} of {c.priors.epochs}")
    try:
        seconds = _fit(c, plan, encoder, data, writer, run_dir, resume)
    except BaseException:
        if resume is None and not writer.rows:  # no epoch finished: nothing trained to keep, nor its config
            files["config"].unlink(missing_ok=True)
        raise

    states = _write_states(c, encoder, data, files, meta, writer.rows, tracker)
    corr = ground_truth_correlation(states, arrays["pose"], ground_truth_names(c.env))
    trained_epochs = c.priors.epochs - (resume["epoch"] if resume is not None else 0)
    steps = data.steps_per_epoch(plan.trained.batch_size)
    ceiling = "[bold]trained on the ground-truth pose[/] (supervised: the ceiling, not an SRL method); "
    console.print(
        f"wrote [bold]{run_dir}[/]: {_how_trained(c, plan, writer.rows[-1], steps, trained_epochs, seconds)}; "
        f"{ceiling if plan.supervised else ''}ground-truth |r| (evaluation only) max over state dims / PCs: "
        + ", ".join(f"{k} {v['state']:.2f}/{v['pc']:.2f}" for k, v in corr.items()))
    return {"losses": dict(writer.rows[-1]), "ground_truth_correlation": corr}


def _dataset_file(c: TrainSrlConfig) -> Path:
    """Returns the dataset the run trains on; ArtefactError where it was not collected."""
    data_file = dataset_path(c.out_root, c.env.name, c.dataset)
    if not data_file.exists():
        name = "" if c.dataset == "train" else f" name={c.dataset}"
        raise ArtefactError(f"no dataset for env '{c.env.name}' at {data_file}; "
                            f"run `srl collect env={c.env.name}{name}` first")
    return data_file


def _existing_run(c: TrainSrlConfig, files: dict[str, Path], run_dir: Path,
                  identity: dict[str, Any]) -> tuple[Decision, dict[str, Any] | None]:
    """Returns the decision on the run already in ``run_dir`` and, to resume it, what continuing needs: its
    train_state.pt with the weights it matches (else None). ArtefactError where the two do not match."""
    found = None
    if files["encoder"].exists():
        old = read_checkpoint(files["encoder"])
        found = Found(old.get("config", {}), finished=old.get("epoch") == c.priors.epochs and files["states"].exists(),
                      progress=f"epoch {old.get('epoch')} of {c.priors.epochs}")
    decision = decide("run", run_dir, found, identity, c.overwrite, c.resume)
    if decision != Decision.resume:
        return decision, None
    resume = load_payload(files["train_state"], "train-srl state", "start over with overwrite=true")
    if resume.get("epoch") != old.get("epoch"):
        raise ArtefactError(f"{files['train_state']} is of epoch {resume.get('epoch')} but encoder.pt of epoch "
                            f"{old.get('epoch')} (stopped between the two writes); start over with overwrite=true")
    resume["state_dict"] = old["state_dict"]
    return decision, resume


def _read_dataset(c: TrainSrlConfig, data_file: Path) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """Returns the robot config the dataset was collected with and its arrays (the first ``max_samples``);
    ArtefactError for a dataset of another room."""
    dataset = load_dataset(data_file)
    if dataset.meta.get("config", {}).get("env", {}).get("name") != c.env.name:
        raise ArtefactError(f"{data_file} was collected in another room; collect it again for env={c.env.name}")
    arrays = dataset.arrays
    if c.max_samples:
        arrays = first_samples(arrays, c.max_samples)
    return dataset.meta["config"]["robot"], arrays


def _plan(c: TrainSrlConfig, arrays: dict[str, np.ndarray], data_file: Path, precision: Precision) -> _Plan:
    """Returns how the run trains; SequenceError, before anything is written, where a recurrent encoder finds
    too few sequences of length L with their context."""
    recurrent = ARCHITECTURES[c.encoder.arch].recurrent
    length = training_length(c.encoder.sequence_length, c.env.sequence_length) if recurrent else 0
    trained = training_priors(c.priors, length)
    if recurrent:
        check_sequences(arrays["episode_end"], head_context(length, c.priors.sequences, c.priors.burn_in) + 1,
                        trained.batch_size, source=str(data_file))
    return _Plan(precision, recurrent, length, trained, "supervised" in c.priors.objective)


def _build_encoder(cfg: DictConfig, c: TrainSrlConfig, plan: _Plan, robot: dict[str, Any],
                   arrays: dict[str, np.ndarray], device: torch.device) -> tuple[nn.Module, dict[str, Any]]:
    """Returns a fresh encoder for the dataset's observations, on ``device`` in the plan's precision, and the
    options it was built with (the encoder config, L resolved)."""
    beams = int(arrays["lidar"].shape[1])  # 0 in a gym task: camera only
    spec = ObservationSpec(tuple(arrays["camera"].shape[1:]), beams or None, float(robot["lidar"]["max_range_m"]))
    options = encoder_options(OmegaConf.to_container(cfg.encoder, resolve=True))
    if plan.recurrent:
        options["sequence_length"] = plan.length  # resolved from the room if the encoder config leaves it unset
    encoder = build_encoder(c.encoder.arch, spec, **options).to(device).set_precision(plan.precision.dtype)
    return encoder, options


def _run_meta(c: TrainSrlConfig, plan: _Plan, identity: dict[str, Any], options: dict[str, Any], data_file: Path,
              arrays: dict[str, np.ndarray]) -> dict[str, Any]:
    """Returns what encoder.pt records beside the weights: the config, the dataset, the precision, the code."""
    precision = plan.precision
    return {"config": identity, "encoder_config": {"arch": c.encoder.arch, **options},
            "env": c.env.name, "priors": c.priors.name,
            **({"trained_on_ground_truth": "pose (method supervised: a ceiling, not learned from the robot's "
                                          "own data alone)"} if plan.supervised else {}),
            "dataset": {"path": str(data_file), "sha256": file_sha256(data_file), "samples": len(arrays["reward"])},
            "precision": {"name": precision.name, "reason": precision.reason},
            "srl_version": __version__, "git_commit": git_commit()}


def _write_config(path: Path, cfg: DictConfig, precision: Precision, tracker: Tracker, logged: bool) -> None:
    """Writes the run's config.yaml, and gives it to the tracker unless it holds it already (``logged``: a
    resumed run)."""
    with atomic_write(path) as tmp:
        tmp.write_text(f"# precision {precision.name}: {precision.reason}\n"
                       + OmegaConf.to_yaml(run_config(cfg), resolve=True))
    if not logged:
        tracker.log_config(OmegaConf.to_container(run_config(cfg), resolve=True, enum_to_str=True))


@dataclass
class _EpochWriter:
    """The trainer's callbacks: after each epoch, losses.csv, train_state.pt, then the encoder.pt it belongs
    to, and the epoch's row to the tracker."""

    files: dict[str, Path]
    encoder: nn.Module
    meta: dict[str, Any]
    tracker: Tracker
    rows: list[dict[str, float]] = field(default_factory=list)
    latest: dict[str, Any] = field(default_factory=dict)  # what continuing after the last epoch needs

    def on_state(self, state: dict[str, Any]) -> None:
        self.latest.update(state)

    def on_epoch(self, log: EpochLog) -> None:
        rows, files, meta = self.rows, self.files, self.meta
        rows.append(log.row())
        _write_csv(files["losses"], rows)
        save_payload(files["train_state"], {**self.latest, "rows": rows})  # before the weights it belongs to
        save_encoder(files["encoder"], self.encoder, meta["encoder_config"],
                     {k: v for k, v in meta.items() if k != "encoder_config"} | {"epoch": log.epoch})
        self.tracker.log_metrics(log.epoch, {k: v for k, v in rows[-1].items() if k != "epoch"})  # losses.csv's row


def _fit(c: TrainSrlConfig, plan: _Plan, encoder: nn.Module, data: SrlData, writer: _EpochWriter, run_dir: Path,
         resume: dict[str, Any] | None) -> float:
    """Trains ``encoder`` (from ``resume`` where given) with a progress bar over its steps; returns the seconds
    it took. DivergedError says which checkpoint was kept."""
    steps = data.steps_per_epoch(plan.trained.batch_size)
    start = time.perf_counter()
    with progress_bar(f"train-srl {c.priors.name} ({plan.precision.name})", c.priors.epochs * steps, unit="steps",
                      plain_every=steps, done=resume["epoch"] * steps if resume is not None else 0) as bar:
        def on_step(epoch: int, step: int, running: dict[str, float]) -> None:
            short = " ".join(f"{k.split('_')[0][:5]} {v:.3g}" for k, v in running.items() if k != "total")
            bar.update(0, completed=(epoch - 1) * steps + step,
                       status=f"epoch {epoch}/{c.priors.epochs} loss {running['total']:.4g} ({short})")

        try:
            train_encoder(encoder, data, c.priors, c.seed, on_epoch=writer.on_epoch, on_step=on_step,
                          on_state=writer.on_state, resume=resume)
        except DivergedError as exc:
            rows = writer.rows
            kept = f"kept the checkpoint of epoch {rows[-1]['epoch']}" if rows else "no epoch finished, no checkpoint"
            raise DivergedError(f"{exc}; {kept} in {run_dir}") from None
    return time.perf_counter() - start


def _write_states(c: TrainSrlConfig, encoder: nn.Module, data: SrlData, files: dict[str, Path],
                  meta: dict[str, Any], rows: list[dict[str, float]], tracker: Tracker) -> np.ndarray:
    """Writes states.npz (the run is then complete: train_state.pt goes) and the loss curves; returns the
    states [N, state_dim]."""
    states = encode_dataset(encoder, data)
    with atomic_write(files["states"]) as tmp, open(tmp, "wb") as f:
        np.savez(f, states=states, dataset_sha256=np.array(meta["dataset"]["sha256"]))
    files["train_state"].unlink(missing_ok=True)  # complete: nothing left to resume
    frame = pd.DataFrame(rows)
    terms = [k for k in rows[-1] if k not in ("epoch", "total", "seconds") and not k.startswith("yield_")]
    loss_curves(frame, terms, f"{c.env.name}: {c.priors.name}, {c.encoder.name}, seed {c.seed}",
                files["losses_plot"])
    tracker.log_figure(files["losses_plot"])
    return states


def _how_trained(c: TrainSrlConfig, plan: _Plan, last: dict[str, float], steps: int, trained_epochs: int,
                 seconds: float) -> str:
    """Returns the summary line's account of the training: epochs, steps, speed, final loss, partner yields."""
    trained, precision = plan.trained, plan.precision
    yields = ", ".join(f"{k.removeprefix('yield_')} {v:.0%}" for k, v in last.items()
                       if k.startswith("yield_") and k != "yield_none") or "none needed (no pair conditions)"
    how = {"window": f"sequences of {plan.length}"
                     + (f" after a burn-in of {c.priors.burn_in}" if c.priors.burn_in else ""),
           "episode": "sequences from the episode's start" + (f", gradient cut every {c.priors.tbptt} steps"
                                                               if c.priors.tbptt else "")}[c.priors.sequences]
    sequences = (f" ({how}, batch {trained.batch_size}, lr {trained.lr:g})" if plan.recurrent else "")
    trained_how = {"pca": f"fitted by PCA of the raw observations in {seconds:.1f} s, residual variance per value "
                          f"{last['total']:.4g}",
                   "random": "left untrained at its seeded initialisation (fit=random)"}.get(c.priors.fit)
    if trained_how is None:
        trained_how = (f"{c.priors.epochs} epochs x {steps} steps{sequences} in {seconds:.1f} s "
                       f"({trained_epochs * steps / seconds:.2f} steps/s; precision {precision.name}: "
                       f"{precision.reason}), final loss {last['total']:.4g}, partners found: {yields}")
    return trained_how
