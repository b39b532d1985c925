"""Which env a config opens, and Gymnasium ids for the shipped ones: ``gymnasium.make("srl/SmallSquare-v0")``
(a room) or ``gymnasium.make("srl/Pendulum-v0")`` (a gym task from pixels) after ``import srlcli.sim``."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import gymnasium
from omegaconf import OmegaConf

from srlcli.config import load_robot, load_room
from srlcli.paths import conf_dir
from srlcli.schema import EnvConfig, RobotConfig

if TYPE_CHECKING:
    from srlcli.sim.env import NavigationEnv
    from srlcli.sim.gym_task import PixelTask

_ENV_FILES = sorted((conf_dir() / "env").glob("*.yaml"))
TASKS = tuple(p.stem for p in _ENV_FILES if "gym" in OmegaConf.load(p))  # the shipped gym pixel tasks
ROOMS = tuple(p.stem for p in _ENV_FILES if p.stem not in TASKS)  # every shipped room file


def open_env(room: EnvConfig, robot: RobotConfig, render_mode: str | None = None,
             camera: bool = True) -> NavigationEnv | PixelTask:
    """Returns the env of a composed ``env`` config: a room's NavigationEnv, or a gym task's PixelTask (which
    has no use for the robot). ``camera=False``: the camera is not part of the observation."""
    # imported here, not above: sim/__init__ registers the ids before the envs load
    if room.gym is not None:
        from srlcli.sim.gym_task import PixelTask

        return PixelTask(room, render_mode, camera=camera)
    from srlcli.sim.env import NavigationEnv

    return NavigationEnv(room, robot, render_mode, camera=camera)


def env_id(room: str) -> str:
    """Returns the Gymnasium id of a room: small_square -> srl/SmallSquare-v0."""
    return "srl/" + "".join(part.capitalize() for part in room.split("_")) + "-v0"


def make_env(room: str, robot: str = "waffle_pi", room_overrides: Sequence[str] = (),
             robot_overrides: Sequence[str] = (), render_mode: str | None = None) -> NavigationEnv | PixelTask:
    """Returns the env for the named room (or gym task) and robot configs."""
    return open_env(load_room(room, room_overrides), load_robot(robot, robot_overrides), render_mode)


def register_envs() -> None:
    for room in (*ROOMS, *TASKS):
        if env_id(room) not in gymnasium.registry:
            gymnasium.register(id=env_id(room), entry_point="srlcli.sim.registration:make_env",
                               kwargs={"room": room})
