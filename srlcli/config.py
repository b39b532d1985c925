"""Composing configs outside a Hydra app (gym env factories, tests) with the same conf/ and schemas."""

from __future__ import annotations

import copy
import functools
from collections.abc import Sequence
from typing import Any

from hydra import compose, initialize_config_dir
from hydra.core.global_hydra import GlobalHydra
from omegaconf import DictConfig, OmegaConf

from srlcli.paths import conf_dir
from srlcli.schema import DdpgConfig, EnvConfig, RobotConfig, register_schemas, to_object


def compose_config(config_name: str, overrides: Sequence[str] = ()) -> DictConfig:
    """Returns the composed primary config ``config_name`` (e.g. "collect") with Hydra overrides applied."""
    register_schemas()
    if GlobalHydra.instance().is_initialized():  # inside a running Hydra app: reuse its search path
        return compose(config_name=config_name, overrides=list(overrides))
    with initialize_config_dir(config_dir=str(conf_dir()), version_base=None):
        return compose(config_name=config_name, overrides=list(overrides))


def compose_stage(config_name: str, cfg: DictConfig, keys: Sequence[str], overrides: Sequence[str] = (),
                  **values: Any) -> DictConfig:
    """The config `srl <config_name>` composes (with ``overrides``), its ``keys`` nodes replaced by ``cfg``'s
    resolved ones and top-level ``values`` set: how an orchestrator (sweep, calibrate) runs a stage with its
    own choices. The stage's own ${...} interpolations stay unresolved, as in the stage's own run."""
    resolved = OmegaConf.to_container(cfg, resolve=True, enum_to_str=True)
    out = copy.deepcopy(_stage_defaults(config_name, tuple(overrides)))
    out.update({key: resolved[key] for key in keys}, **values)
    return OmegaConf.create(out)


@functools.lru_cache(maxsize=64)
def _stage_defaults(config_name: str, overrides: tuple[str, ...]) -> dict[str, Any]:
    """The stage's own composed config, unresolved, composed once a process (a matrix's jobs all start from it:
    composing is the slow part of planning or running a sweep job's stages)."""
    return OmegaConf.to_container(compose_config(config_name, overrides), resolve=False, enum_to_str=True)


def load_room(name: str, overrides: Sequence[str] = ()) -> EnvConfig:
    """Returns the typed room config conf/env/<name>.yaml; overrides are relative to it (``target=1``)."""
    return copy.deepcopy(_room(name, tuple(overrides)))


@functools.lru_cache(maxsize=64)
def _room(name: str, overrides: tuple[str, ...]) -> EnvConfig:
    cfg = compose_config("collect", [f"env={name}", *(f"env.{o}" for o in overrides)])
    return to_object(cfg.env, EnvConfig)


def load_robot(name: str = "waffle_pi", overrides: Sequence[str] = ()) -> RobotConfig:
    """Returns the typed robot config conf/robot/<name>.yaml; overrides are relative to it (``drive=wheels``)."""
    cfg = compose_config("collect", [f"robot={name}", *(f"robot.{o}" for o in overrides)])
    return to_object(cfg.robot, RobotConfig)


def load_learner(name: str = "ddpg", overrides: Sequence[str] = ()) -> DdpgConfig:
    """Returns the typed learner config conf/rl/<name>.yaml; overrides are relative to it (``episodes=3``,
    ``reward.shaping=1``)."""
    cfg = compose_config("train_rl", [f"rl={name}", *(f"rl.{o}" for o in overrides)])
    return to_object(OmegaConf.to_container(cfg.rl, resolve=True), DdpgConfig)  # ${rl.episodes} read in place
