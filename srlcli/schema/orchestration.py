"""srl sweep's and srl calibrate's schemas, which run other stages, and their own checks (each stage checks
the rest)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from omegaconf import MISSING

from srlcli.schema.checks import check, check_out_root, check_precision, check_run_name, closest
from srlcli.schema.logger import LoggerConfig, validate_logger
from srlcli.schema.rl import DdpgConfig, StateConfig, check_learner_seed
from srlcli.schema.srl import EncoderConfig, PriorSetConfig
from srlcli.schema.world import EnvConfig, RobotConfig

SWEEP_STAGES = ("collect", "train_srl", "train_rl", "evaluate", "plot")  # the pipeline's stages, in order


@dataclass
class SweepConfig:
    """One pipeline job: the choices of every stage, and per-stage extra keys (``collect.samples=...``)."""

    env: EnvConfig = MISSING
    robot: RobotConfig = MISSING
    priors: PriorSetConfig = MISSING
    encoder: EncoderConfig = MISSING
    rl: DdpgConfig = MISSING
    state: StateConfig = MISSING
    logger: LoggerConfig = MISSING  # train-srl's, train-rl's and plot's experiment tracker
    seed: int = MISSING
    dataset: str = MISSING
    threads: int = MISSING  # torch CPU threads per job, so parallel jobs don't oversubscribe the cores
    precision: str = MISSING  # train-srl's and train-rl's precision
    out_root: str = MISSING
    stages: list[str] = MISSING
    # A metric of the job's record (gtc_mean, knn_mse, hits_last100, ...) returned as the job's value: what a
    # sweeper that optimises (hydra/sweeper=optuna) reads. None: the job returns its whole record.
    objective: str | None = MISSING
    # results/<name>: a multirun job whose run that archive collection holds (same identity, seeds and numerics
    # version) runs nothing, and every other job is archived there as it ends. None: no archive is read or written.
    archive_to: str | None = MISSING
    # True: a train-srl or train-rl run that a killed job left unfinished goes on from its last checkpoint (the
    # stages' own resume=true; changes no identity). False: such a run is refused, naming this key.
    resume: bool = MISSING
    collect: dict[str, Any] = field(default_factory=dict)
    train_srl: dict[str, Any] = field(default_factory=dict)
    train_rl: dict[str, Any] = field(default_factory=dict)
    evaluate: dict[str, Any] = field(default_factory=dict)
    plot: dict[str, Any] = field(default_factory=dict)


@dataclass
class CalibrateConfig:
    """DDPG on the ground-truth state over seeds in one room, and a verdict per seed (srl calibrate)."""

    env: EnvConfig = MISSING
    robot: RobotConfig = MISSING
    rl: DdpgConfig = MISSING
    seeds: list[int] = MISSING
    name: str = MISSING  # outputs/<env>/calibrate/<name>/ (its RL runs in runs/ there)
    solved_hits: int = MISSING  # solved: at least this many target hits in the last 100 episodes
    threads: int = MISSING
    overwrite: bool = MISSING  # replace this calibration's RL runs made with another config
    out_root: str = MISSING


# The metrics of a sweep job an optimising sweeper can read (its record's headline metrics), each with the
# direction that improves it.
OBJECTIVES = {"gtc_mean": "maximize", "gtc_x": "maximize", "gtc_y": "maximize", "gtc_theta": "maximize",
              "knn_mse": "minimize", "hits_last100": "maximize", "mean_reward_last100": "maximize",
              "mean_reward_last10": "maximize", "eval_success": "maximize"}


def _closest(name: str, known) -> str:
    near = closest(name, known)
    return f" (did you mean {near[0]}?)" if near else ""


def check_objective_direction(objective: str | None, direction: str) -> None:
    """Refuses an optimising sweep whose direction makes its objective worse (knn_mse maximised)."""
    if objective in OBJECTIVES:
        want = OBJECTIVES[objective]
        check(direction == want, "hydra.sweeper.direction", direction,
              f"objective={objective} improves as it {'falls' if want == 'minimize' else 'rises'}: use {want}")


def validate_sweep(cfg: SweepConfig) -> None:
    """Raises ConfigError naming the first sweep key outside its range (each stage checks its own keys)."""
    check_out_root(cfg.out_root)
    for stage in cfg.stages:
        check(stage in SWEEP_STAGES, "stages", list(cfg.stages), f"each must be one of {', '.join(SWEEP_STAGES)}")
    check(len(cfg.stages) >= 1, "stages", list(cfg.stages), "need at least one stage")
    check(cfg.threads >= 0, "threads", cfg.threads, "must be >= 0 (0: torch's default)")
    check(cfg.seed >= 0, "seed", cfg.seed, "must be >= 0")
    check_learner_seed(cfg.state.source, cfg.seed, cfg.rl.seed)
    check_precision(cfg.precision)
    validate_logger(cfg.logger)
    if cfg.archive_to is not None:
        name = Path(cfg.archive_to).name
        check(bool(name) and not name.startswith("."), "archive_to", cfg.archive_to,
              "name an archive collection's folder, e.g. results/rq1")
        check(cfg.objective is None, "archive_to", cfg.archive_to,
              "an optimising sweep needs every trial's value: leave archive_to out, or objective")
    if cfg.objective is not None:
        check(cfg.objective in OBJECTIVES, "objective", cfg.objective,
              f"an optimiser reads one of {', '.join(OBJECTIVES)}" + _closest(cfg.objective, OBJECTIVES))
        check("evaluate" in cfg.stages, "objective", cfg.objective,
              "comes from srl evaluate: add evaluate to stages")
        needs_rl = not cfg.objective.startswith(("gtc_", "knn_mse"))
        check(not needs_rl or "train_rl" in cfg.stages, "objective", cfg.objective,
              "is an RL metric: add train_rl to stages, or optimise gtc_mean / knn_mse")
        check(needs_rl or cfg.state.source.value != "gt", "objective", cfg.objective,
              "is a learned state's metric: use state=srl")


def validate_calibrate(cfg: CalibrateConfig) -> None:
    """Raises ConfigError naming the first calibrate key outside its range (train-rl checks the rest)."""
    check_out_root(cfg.out_root)
    check(len(cfg.seeds) >= 1, "seeds", list(cfg.seeds), "name at least one seed, e.g. seeds=[0,1,2]")
    check(len(set(cfg.seeds)) == len(cfg.seeds) and all(x >= 0 for x in cfg.seeds), "seeds", list(cfg.seeds),
          "distinct seeds >= 0")
    check_run_name(cfg.name)
    check(0 <= cfg.solved_hits <= 100, "solved_hits", cfg.solved_hits, "must be in 0..100")
    check(cfg.threads >= 0, "threads", cfg.threads, "must be >= 0")
