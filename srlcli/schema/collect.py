"""srl collect's schema (conf/collect.yaml) and its checks."""

from __future__ import annotations

from dataclasses import dataclass, field

from omegaconf import MISSING

from srlcli.schema.checks import check, check_out_root
from srlcli.schema.world import EnvConfig, RobotConfig, validate_env, validate_robot


@dataclass
class OUNoiseConfig:
    """Eq. 4.1 in normalised action units: x in [-1, 1] maps linearly onto [low, high] of each action."""

    theta: float = MISSING
    sigma: float = MISSING
    mu: float = MISSING
    dt: float = MISSING


@dataclass
class CollectConfig:
    env: EnvConfig = MISSING
    robot: RobotConfig = MISSING
    samples: int = MISSING
    name: str = MISSING
    seed: int = MISSING
    overwrite: bool = MISSING
    out_root: str = MISSING
    noise: OUNoiseConfig = field(default_factory=OUNoiseConfig)
    preview_frames: int = MISSING
    policy: str = MISSING  # random: OU exploration; actor: a train-rl actor plus its noise schedule (E.1)
    actor_run: str = MISSING  # policy=actor: outputs/<env>/rl/<actor_run>/actor.pt


def validate_collect(cfg: CollectConfig) -> None:
    """Raises ConfigError naming the first collect key outside its range."""
    check_out_root(cfg.out_root)
    validate_robot(cfg.robot)
    validate_env(cfg.env, cfg.robot)
    check(cfg.samples >= 1, "samples", cfg.samples, "must be >= 1")
    check(bool(cfg.name) and "/" not in cfg.name and not cfg.name.startswith("."), "name", cfg.name,
          "need a plain file name")
    check(cfg.seed >= 0, "seed", cfg.seed, "must be >= 0")
    check(cfg.noise.theta >= 0, "noise.theta", cfg.noise.theta, "must be >= 0")
    check(cfg.noise.sigma >= 0, "noise.sigma", cfg.noise.sigma, "must be >= 0")
    check(cfg.noise.dt > 0, "noise.dt", cfg.noise.dt, "must be > 0")
    check(cfg.preview_frames >= 1, "preview_frames", cfg.preview_frames, "must be >= 1")
    check(cfg.policy in ("random", "actor"), "policy", cfg.policy, "use random or actor")
    check(cfg.policy == "random" or bool(cfg.actor_run), "actor_run", cfg.actor_run,
          "policy=actor needs actor_run=<an RL run under outputs/<env>/rl/>")
