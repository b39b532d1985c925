"""Composing configs outside a Hydra app (gym env factories, tests) with the same conf/ and schemas."""

from __future__ import annotations

from collections.abc import Sequence

from hydra import compose, initialize_config_dir
from hydra.core.global_hydra import GlobalHydra
from omegaconf import DictConfig

from srlcli.paths import conf_dir
from srlcli.schema import EnvConfig, RobotConfig, register_schemas, to_object


def compose_config(config_name: str, overrides: Sequence[str] = ()) -> DictConfig:
    """Returns the composed primary config ``config_name`` (e.g. "collect") with Hydra overrides applied."""
    register_schemas()
    if GlobalHydra.instance().is_initialized():  # inside a running Hydra app: reuse its search path
        return compose(config_name=config_name, overrides=list(overrides))
    with initialize_config_dir(config_dir=str(conf_dir()), version_base=None):
        return compose(config_name=config_name, overrides=list(overrides))


def load_room(name: str, overrides: Sequence[str] = ()) -> EnvConfig:
    """Returns the typed room config conf/env/<name>.yaml; overrides are relative to it (``target=1``)."""
    cfg = compose_config("collect", [f"env={name}", *(f"env.{o}" for o in overrides)])
    return to_object(cfg.env, EnvConfig)


def load_robot(name: str = "waffle_pi", overrides: Sequence[str] = ()) -> RobotConfig:
    """Returns the typed robot config conf/robot/<name>.yaml; overrides are relative to it (``drive=wheels``)."""
    cfg = compose_config("collect", [f"robot={name}", *(f"robot.{o}" for o in overrides)])
    return to_object(cfg.robot, RobotConfig)
