"""srl train-rl: DDPG on the ground-truth state or on a learned state (thesis 4.2.1, algorithm 5)."""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from omegaconf import DictConfig, OmegaConf
from rich.markup import escape
from torch import nn

from srlcli import __version__
from srlcli.analysis.outcomes import crash_optimum, crash_warning
from srlcli.errors import ArtefactError
from srlcli.outcome import StageResult
from srlcli.plots.rewards import episode_rewards
from srlcli.progress import progress_bar, stderr_console
from srlcli.rl.curriculum import crash_baseline_steps
from srlcli.rl.loop import OnlineSrl, RlDivergedError, RlLoop
from srlcli.rl.online import SrlMemory
from srlcli.rl.reward import PATH_MARGIN_M, needs_paths, path_margin, robot_paths
from srlcli.rl.state import EncoderRecord, StateSpec, build_state
from srlcli.runs import (
    RL_FILES,
    SRL_FILES,
    Decision,
    Found,
    atomic_write,
    beside_run_name,
    config_identity,
    decide,
    ensure_writable_dir,
    file_lock,
    file_sha256,
    git_commit,
    learner_seed,
    rl_run_dir,
    run_config,
    srl_run_dir,
)
from srlcli.runs.finished import encoder_checkpoint, encoder_training_statistics
from srlcli.runtime import Precision, resolve_device, resolve_precision, seed_everything, set_threads
from srlcli.schema import (
    StateSource,
    TrainRlConfig,
    ground_truth_names,
    observed_shapes,
    to_object,
    train_rl_schema,
    validate_train_rl,
)
from srlcli.sim.geodesic import PathDistance
from srlcli.sim.registration import open_env
from srlcli.srl.checkpoint import load_fitting_encoder, save_encoder
from srlcli.srl.encoders import ARCHITECTURES, ObservationSpec, build_encoder, encoder_options
from srlcli.srl.memory import training_length
from srlcli.torchio import load_payload, save_payload
from srlcli.tracking import Tracker, tracking

FORMAT_VERSION = 1
# Keys that say where or how to run, or where it is reported, not what is learned.
_NOT_IDENTITY = ("overwrite", "resume", "out_root", "device", "checkpoint_every", "threads", "logger")


def _existing_run(c: TrainRlConfig, files: dict[str, Path], identity: dict[str, Any], run_dir: Path) -> str | dict:
    """Decides what to do with what is already in ``run_dir``: "fresh", "done", or the checkpoint to resume.
    Raises ArtefactError, before anything is written, when the folder holds something else."""
    fix = "pass overwrite=true to replace it, or run=<other name>"
    found, ck = None, None
    if files["actor"].exists() and not c.overwrite:
        found = Found(load_payload(files["actor"], "actor", fix).get("config", {}), finished=True)
    elif files["checkpoint"].exists() and not c.overwrite:
        ck = load_payload(files["checkpoint"], "train-rl checkpoint", fix)
        if ck.get("format_version") != FORMAT_VERSION:
            raise ArtefactError(f"{files['checkpoint']} has format {ck.get('format_version')}, this srl reads "
                                f"{FORMAT_VERSION}; {fix}")
        found = Found(ck.get("config", {}), finished=False, progress=f"episode {ck['loop']['episode']}/{c.rl.episodes}")
    decision = decide("run", run_dir, found, identity, c.overwrite, c.resume)
    return ck if decision == Decision.resume else decision.value


def _write_csv(path: Path, rows: list[dict[str, Any]]) -> None:
    with atomic_write(path) as tmp:
        pd.DataFrame(rows).to_csv(tmp, index=False, float_format="%.6g")


def _network_payload(net, kind: str, loop: RlLoop, identity: dict[str, Any], extra: dict[str, Any]) -> dict:
    return {"format_version": FORMAT_VERSION, "kind": kind, "state_dict": net.state_dict(),
            "state_dim": loop.replay.s.shape[1], "hidden": list(loop.rl.hidden),
            "action_low": loop.agent.low.tolist(), "action_high": loop.agent.high.tolist(),
            "heads": "gaussian" if loop.samples else "box" if loop.env.room.gym is not None else "navigation",
            "config": identity, "episodes": loop.episode, **extra}


def run(cfg: DictConfig) -> StageResult:
    """Runs the stage for a composed ``train_rl`` config; returns the run folder and, when it trained, its target
    hits in the last 100 episodes and its episodes."""
    c: TrainRlConfig = to_object(cfg, train_rl_schema(cfg))
    validate_train_rl(c)
    console = stderr_console()
    run_dir = rl_run_dir(c.out_root, c.env.name, c.run)
    # no other process may train into this folder meanwhile; the tracker starts in _run once the run trains
    with file_lock(run_dir, wait=False), tracking(c.logger, c.out_root, run_dir) as tracker:
        return _run(cfg, c, run_dir, console, tracker)


@dataclass
class _Encoders:
    """The encoders a state=srl run computes its state with (none under state=gt) and what it records of them."""

    encoder: nn.Module | None = None
    config: dict[str, Any] = field(default_factory=dict)  # how to build it again (encoder.pt's encoder_config)
    info: dict[str, Any] = field(default_factory=dict)  # actor.pt's "encoder" entry
    length: int = 0  # the sequence length a recurrent one retrains on (online)
    beside: nn.Module | None = None
    beside_info: dict[str, Any] = field(default_factory=dict)  # actor.pt's "encoder" entry's "beside"


def _run(cfg: DictConfig, c: TrainRlConfig, run_dir: Path, console, tracker: Tracker) -> StageResult:
    files = {k: run_dir / v for k, v in RL_FILES.items()}
    seed = learner_seed(c.seed, c.rl.seed)
    device = resolve_device(c.device)
    rollout = resolve_precision(c.precision, device, one_at_a_time=True)
    retraining = resolve_precision(c.precision, device)
    identity = _identity(cfg, c, seed, rollout.name, retraining.name)
    set_threads(c.threads)
    seed_everything(seed)  # the learner's: the encoder (state=srl) was chosen by the run's seed and is read whole
    encoders = _read_encoders(cfg, c, device, identity) if c.state.source == StateSource.srl else _Encoders()

    paths = _paths(c, console)
    found = _existing_run(c, files, identity, run_dir)
    if found == "done":
        console.print(f"RL run [bold]{run_dir}[/] already exists with this config; nothing to do")
        return StageResult("train_rl", run=run_dir)
    tracker.start(replace_from=0 if found == "fresh" else found["loop"]["episode"] + 1)  # a tracker down stops here
    ensure_writable_dir(run_dir)
    if found == "fresh":
        for f in files.values():
            f.unlink(missing_ok=True)
    elif c.resume:
        console.print(f"resuming {run_dir} after episode {found['loop']['episode']}")

    spec = _state_spec(c, encoders, rollout)
    state = build_state(spec, encoders.encoder, encoders.beside, device)
    online = None
    if c.state.source == StateSource.srl and c.state.online.enabled:
        memory = SrlMemory(c.state.online.memory, encoders.encoder.spec.camera_shape, c.robot.lidar.num_beams)
        online = OnlineSrl(c.state.online, encoders.encoder, memory, c.priors, encoders.length, retraining.dtype)
    env = open_env(c.env, c.robot, camera=state.needs_camera)
    try:
        loop = RlLoop(env, state, state.dim, c.rl, seed, device, online, paths)
        if isinstance(found, dict):
            loop.load_state_dict(found["loop"])
        with atomic_write(files["config"]) as tmp:
            tmp.write_text(OmegaConf.to_yaml(run_config(cfg), resolve=True))
        if found == "fresh":  # a resumed run's tracker holds its config already
            tracker.log_config(OmegaConf.to_container(run_config(cfg), resolve=True, enum_to_str=True))
        seconds = _train(c, loop, files, identity, tracker)
    except BaseException:
        if found == "fresh" and not files["checkpoint"].exists():  # nothing trained to keep, nor its config
            files["config"].unlink(missing_ok=True)
        raise
    finally:
        env.close()

    episodes = _write_results(c, run_dir, files, loop, identity, spec, encoders, online is not None, tracker)
    last = loop.logs[-100:]
    _report(c, console, run_dir, loop, episodes, seconds, rollout, retraining)
    return StageResult("train_rl", run=run_dir, metrics={"hits_last100": sum(log.outcome == "target" for log in last),
                                                         "episodes": loop.episode})


def _paths(c: TrainRlConfig, console) -> PathDistance | None:
    """The room's ``robot_paths`` where the learner's options follow paths round walls (None otherwise), made
    before anything is written so that a room whose start no path joins to its target is refused first; says so
    where the path keeps less than the full margin from walls."""
    if c.env.gym is not None or not needs_paths(c.rl):
        return None
    paths = robot_paths(c.env, c.robot.collision_distance_m)
    margin = path_margin(paths, c.robot.collision_distance_m)
    if margin < PATH_MARGIN_M:
        console.print(f"train-rl {c.env.name}: the path distance keeps {margin:g} m beyond "
                      f"robot.collision_distance_m from walls and blocks, not {PATH_MARGIN_M:g} m: the full margin "
                      "closes a passage between the start and the target")
    return paths


def _identity(cfg: DictConfig, c: TrainRlConfig, seed: int, rollout: str, retraining: str) -> dict[str, Any]:
    """What the run learns, as its config identity: without the keys that play no part in it."""
    identity = config_identity(cfg, _NOT_IDENTITY)
    if seed == c.seed:  # the learner on the run's own seed: the run as it was before rl.seed existed
        identity["rl"].pop("seed", None)
    if c.state.source == StateSource.gt:  # the prior set and encoder groups play no part in a ground-truth run
        identity.pop("priors", None)
        identity.pop("encoder", None)
    identity.pop("precision", None)
    if c.state.source == StateSource.srl:  # what the encoder computes in at rollout (and when retrained online)
        identity["precision"] = rollout
        if c.state.online.enabled:
            identity["precision"] = f"rollout {rollout}, retraining {retraining}"
    return identity


def _read_encoders(cfg: DictConfig, c: TrainRlConfig, device, identity: dict[str, Any]) -> _Encoders:
    """The encoder of state=srl (read from its train-srl run, or built at random for online init=random) and the
    ``state.beside`` one; a read one's file hash joins ``identity``: a retrained encoder makes a different run."""
    online = c.state.online
    recurrent = ARCHITECTURES[c.encoder.arch].recurrent
    read = _Encoders()
    if not (online.enabled and online.init == "random"):
        path = encoder_checkpoint(c)
        read.encoder, meta, read.info = load_fitting_encoder(path, device, c.env, c.robot, recurrent=recurrent,
                                                             encoder_name=c.encoder.name)
        read.config = meta["encoder_config"]
        read.length = int(read.config.get("sequence_length", 0)) if recurrent else 0
        if recurrent:  # how the state sees the episode: the config's word, else the checkpoint's
            read.encoder.context = c.encoder.context or read.encoder.context
            read.config = {**read.config, "context": read.encoder.context}
            read.info["context"] = read.encoder.context
        identity["encoder_sha256"] = read.info["sha256"]
    else:
        camera, beams = observed_shapes(c.env, c.robot)
        spec = ObservationSpec(tuple(camera), beams, c.robot.lidar.max_range_m)
        options = encoder_options(OmegaConf.to_container(cfg.encoder, resolve=True))
        read.length = training_length(c.encoder.sequence_length, c.env.sequence_length) if recurrent else 0
        if recurrent:
            options["sequence_length"] = read.length
        read.encoder = build_encoder(c.encoder.arch, spec, **options).to(device).eval()
        read.config = {"arch": c.encoder.arch, **options}
    if c.state.beside:
        read.beside, _, read.beside_info = load_fitting_encoder(_beside_checkpoint(c), device, c.env, c.robot)
        if read.beside.recurrent:  # carried through the episode as its own train-srl run trained it to be read
            read.beside_info["context"] = read.beside.context
        identity["beside_sha256"] = read.beside_info["sha256"]  # as the first encoder's: retrained, another run
    return read


def _beside_checkpoint(c: TrainRlConfig) -> Path:
    """The encoder.pt of ``state.beside`` (the train-srl run <beside>-seed<seed> of the room); raises
    ArtefactError saying which train-srl to run if it is missing."""
    run = beside_run_name(c.state.beside, c.seed)
    path = srl_run_dir(c.out_root, c.env.name, run) / SRL_FILES["encoder"]
    if not path.exists():
        raise ArtefactError(f"no encoder for state.beside={c.state.beside} at {path}; train it first with the "
                            f"`srl train-srl env={c.env.name} seed={c.seed} ...` that names its run {run}")
    return path


def _state_spec(c: TrainRlConfig, encoders: _Encoders, rollout: Precision) -> StateSpec:
    """The state the run's DDPG sees; the encoders set to compute in the ``rollout`` precision, and what actor.pt
    records of them (``encoders.info``) saying so, as a policy=actor collect computes the states the same way."""
    records, statistics = {}, None
    if c.state.source == StateSource.srl:
        encoders.encoder.set_precision(rollout.dtype)
        encoders.info["precision"] = rollout.name
        records["encoder"] = EncoderRecord(encoders.info.get("path", ""), encoders.info.get("sha256", ""),
                                           encoders.info.get("context"), rollout.name)
    if encoders.beside is not None:
        encoders.beside.set_precision(rollout.dtype)
        beside = encoders.info["beside"] = {**encoders.beside_info, "precision": rollout.name}
        records["beside"] = EncoderRecord(beside["path"], beside["sha256"], beside.get("context"), rollout.name)
    if c.state.standardize:
        mean, std = encoder_training_statistics(encoder_checkpoint(c))
        encoders.info["standardize"] = {"mean": mean.tolist(), "std": std.tolist()}
        statistics = (tuple(encoders.info["standardize"]["mean"]), tuple(encoders.info["standardize"]["std"]))
    return StateSpec(c.state.source.value, c.state.heading,
                     ground_truth_names(c.env) if c.env.gym is not None else None,
                     tuple(c.state.ground_truth) if c.state.ground_truth is not None else None,
                     tuple(c.state.append), bool(c.state.velocity), c.state.velocity_scale, c.state.velocity_lag,
                     statistics, **records)


def _write_results(c: TrainRlConfig, run_dir: Path, files: dict[str, Path], loop: RlLoop, identity: dict[str, Any],
                   spec: StateSpec, encoders: _Encoders, online: bool, tracker: Tracker) -> pd.DataFrame:
    """Writes the trained run's files, actor.pt last (it marks the run done); returns its episodes table."""
    traj = loop.trajectory_arrays()
    with atomic_write(files["trajectories"]) as tmp, open(tmp, "wb") as f:
        np.savez(f, **traj)
    episodes = pd.DataFrame([log.row() for log in loop.logs])
    with atomic_write(files["episodes"]) as tmp:
        episodes.to_csv(tmp, index=False, float_format="%.6g")
    if loop.evaluations:
        _write_csv(files["evaluation"], [e.row() for e in loop.evaluations])
    where = c.env.name
    if c.env.gym is None and c.env.target_draw == "episode":
        where += f", a target drawn per episode from {len(c.env.targets)}"
    elif c.env.gym is None:
        target = c.env.targets[c.env.target]
        where += f", target {c.env.target} ({target[0]:g}, {target[1]:g})"
    seeds = f"seed {c.seed}" + (f", learner seed {c.rl.seed}" if learner_seed(c.seed, c.rl.seed) != c.seed else "")
    episode_rewards(episodes, f"{where}: state {c.state.tag}, {seeds}", files["episodes_plot"])
    tracker.log_figure(files["episodes_plot"])
    if online:  # the actor learned last on the retrained encoder: a replayed actor reads that one
        retrained = run_dir / SRL_FILES["encoder"]
        save_encoder(retrained, encoders.encoder, encoders.config,
                     {"env": c.env.name, "priors": c.priors.name, "online_retrained_from": encoders.info.get("path")})
        spec = replace(spec, encoder=replace(spec.encoder, path=str(retrained), sha256=file_sha256(retrained)))
    extra = {"state_source": c.state.source.value, "encoder": encoders.info, "state": spec.to_dict(),
             "srl_version": __version__, "git_commit": git_commit()}
    for kind, net in (("critic", loop.agent.critic), ("actor", loop.agent.actor)):  # the actor last: it marks done
        save_payload(files[kind], _network_payload(net, kind, loop, identity, extra))
    files["checkpoint"].unlink(missing_ok=True)
    return episodes


def _report(c: TrainRlConfig, console, run_dir: Path, loop: RlLoop, episodes: pd.DataFrame, seconds: float,
            rollout: Precision, retraining: Precision) -> None:
    """Prints what the run did, and a warning where its episodes look like crashing early pays."""
    precision_note = "" if c.state.source == StateSource.gt else (
        f"; encoder precision {rollout.name} at rollout: {rollout.reason}"
        + (f", {retraining.name} retraining: {retraining.reason}" if c.state.online.enabled else ""))
    steps = sum(log.steps for log in loop.logs)
    last = loop.logs[-100:]
    hits = sum(log.outcome == "target" for log in last)
    outcomes = pd.Series([log.outcome for log in loop.logs]).value_counts().to_dict()
    console.print(f"wrote [bold]{run_dir}[/]: {loop.episode} episodes, {steps} steps in {seconds:.1f} s "
                  f"({steps / max(seconds, 1e-9):.0f} steps/s this session{precision_note}); target hits in the last "
                  f"{len(last)}: "
                  f"{hits}; mean reward of the last {min(10, len(loop.logs))}: "
                  f"{np.mean([log.reward for log in loop.logs[-10:]]):.1f}; outcomes: "
                  + ", ".join(f"{k} {v}" for k, v in sorted(outcomes.items()))
                  + (f"; evaluation after episode {loop.evaluations[-1].after}: success "
                     f"{loop.evaluations[-1].success:.0%} of {loop.evaluations[-1].episodes} deterministic episodes"
                     if loop.evaluations else ""))
    baseline = crash_baseline_steps(c.env, c.rl.start_curriculum, c.robot.collision_distance_m,
                                    None if loop.curriculum is None else loop.curriculum.path)
    warning = crash_warning(crash_optimum(episodes, baseline_steps=baseline))
    if warning:
        console.print(f"[yellow]train-rl: warning: {escape(warning)}[/]")


def _checkpoint_episode(path: Path) -> int:
    return int(load_payload(path, "train-rl checkpoint", "")["loop"]["episode"])


def _train(c: TrainRlConfig, loop: RlLoop, files: dict[str, Path], identity: dict[str, Any],
           tracker: Tracker) -> float:
    """Plays episodes until ``rl.episodes``, checkpointing every ``checkpoint_every`` and reporting each to
    ``tracker``; returns seconds spent."""
    start = time.perf_counter()
    label = f"train-rl {c.env.name} {c.state.tag}"
    with progress_bar(label, c.rl.episodes, unit="episodes", plain_every=max(1, c.rl.episodes // 20),
                      done=loop.episode) as bar:
        while loop.episode < c.rl.episodes:
            try:
                log = loop.run_episode()
            except RlDivergedError as exc:  # nothing of this episode is saved; the last checkpoint stays
                kept = (f"kept the checkpoint of episode {_checkpoint_episode(files['checkpoint'])}"
                        if files["checkpoint"].exists() else "no checkpoint yet")
                raise RlDivergedError(f"DDPG diverged: {exc}; {kept} in {files['checkpoint'].parent}; lower "
                                      f"rl.lr_critic (now {c.rl.lr_critic:g}) or rl.lr_actor "
                                      f"(now {c.rl.lr_actor:g})") from None
            tracker.log_metrics(log.episode, log.metrics())  # episodes.csv's row, as numbers
            recent = loop.logs[-10:]
            hits = sum(x.outcome == "target" for x in recent)
            bar.update(0, completed=loop.episode,
                       status=f"hits {hits}/{len(recent)} "
                              + (f"alpha {log.alpha:.3g}" if log.alpha is not None else f"sigma {log.sigma:.3f}")
                              + f" reward {log.reward:.1f} "
                              f"({log.outcome}, {log.steps} steps)")
            if loop.episode % c.checkpoint_every == 0 and loop.episode < c.rl.episodes:
                save_payload(files["checkpoint"], {"format_version": FORMAT_VERSION, "config": identity,
                                                   "loop": loop.state_dict()})
                _write_csv(files["episodes"], [x.row() for x in loop.logs])
                if loop.evaluations:
                    _write_csv(files["evaluation"], [e.row() for e in loop.evaluations])
    return time.perf_counter() - start
