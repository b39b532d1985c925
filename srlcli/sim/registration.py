"""Gymnasium ids for the rooms: ``gymnasium.make("srl/SmallSquare-v0")`` after ``import srlcli.sim``."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import gymnasium

from srlcli.config import load_robot, load_room
from srlcli.paths import conf_dir

if TYPE_CHECKING:
    from srlcli.sim.env import NavigationEnv

ROOMS = tuple(sorted(p.stem for p in (conf_dir() / "env").glob("*.yaml")))  # every shipped room file


def env_id(room: str) -> str:
    """Returns the Gymnasium id of a room: small_square -> srl/SmallSquare-v0."""
    return "srl/" + "".join(part.capitalize() for part in room.split("_")) + "-v0"


def make_env(room: str, robot: str = "waffle_pi", room_overrides: Sequence[str] = (),
             robot_overrides: Sequence[str] = (), render_mode: str | None = None) -> NavigationEnv:
    """Returns a NavigationEnv for the named room and robot configs."""
    from srlcli.sim.env import NavigationEnv  # here, not above: sim/__init__ registers the ids before env loads

    return NavigationEnv(load_room(room, room_overrides), load_robot(robot, robot_overrides), render_mode)


def register_envs() -> None:
    for room in ROOMS:
        if env_id(room) not in gymnasium.registry:
            gymnasium.register(id=env_id(room), entry_point="srlcli.sim.registration:make_env",
                               kwargs={"room": room})
