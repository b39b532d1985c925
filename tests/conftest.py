"""Shared fixtures: typed room and robot configs composed by Hydra, and real pybullet envs and worlds."""

from __future__ import annotations

import copy
from collections.abc import Callable, Iterator

import pytest

from srlcli.config import load_robot, load_room
from srlcli.schema import EnvConfig, RobotConfig
from srlcli.sim.env import NavigationEnv
from srlcli.sim.world import World


@pytest.fixture(scope="session")
def room() -> Callable[..., EnvConfig]:
    """``room(name, *overrides)`` returns conf/env/<name>.yaml composed with overrides (``"max_steps=3"``)."""
    cache: dict[tuple[str, tuple[str, ...]], EnvConfig] = {}

    def _room(name: str, *overrides: str) -> EnvConfig:
        key = (name, overrides)
        if key not in cache:
            cache[key] = load_room(name, list(overrides))
        return copy.deepcopy(cache[key])  # tests may change a config without leaking into others

    return _room


@pytest.fixture(scope="session")
def robot() -> Callable[..., RobotConfig]:
    """``robot(*overrides)`` returns conf/robot/waffle_pi.yaml composed with overrides (``"drive=wheels"``)."""
    cache: dict[tuple[str, ...], RobotConfig] = {}

    def _robot(*overrides: str) -> RobotConfig:
        if overrides not in cache:
            cache[overrides] = load_robot("waffle_pi", list(overrides))
        return copy.deepcopy(cache[overrides])

    return _robot


@pytest.fixture
def make_env(room, robot) -> Iterator[Callable[..., NavigationEnv]]:
    """``make_env(name="small_square", room_overrides=(), robot_overrides=())`` -> NavigationEnv, closed after."""
    envs: list[NavigationEnv] = []

    def _make(name: str = "small_square", room_overrides=(), robot_overrides=(),
              render_mode: str | None = None) -> NavigationEnv:
        env = NavigationEnv(room(name, *room_overrides), robot(*robot_overrides), render_mode=render_mode)
        envs.append(env)
        return env

    yield _make
    for env in envs:
        env.close()


@pytest.fixture
def make_world(room, robot) -> Iterator[Callable[..., World]]:
    """``make_world(name="small_square", room_overrides=(), robot_overrides=())`` -> World, closed after."""
    worlds: list[World] = []

    def _make(name: str = "small_square", room_overrides=(), robot_overrides=()) -> World:
        world = World(room(name, *room_overrides), robot(*robot_overrides))
        worlds.append(world)
        return world

    yield _make
    for world in worlds:
        world.close()
