"""Which env a config opens, and Gymnasium ids for the shipped ones: ``gymnasium.make("srl/SmallSquare-v0")``
(a room) or ``gymnasium.make("srl/Pendulum-v0")`` (a gym task from pixels) after ``register_envs()``.

Nothing is read or registered on import: the room and task lists come from conf/env/ when first asked for,
and the ids exist once ``register_envs()`` has run (``sim.wrappers.sb3_env`` calls it itself).
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import gymnasium
from omegaconf import OmegaConf

from srlcli.config import load_robot, load_room
from srlcli.paths import conf_dir
from srlcli.schema import EnvConfig, RobotConfig

if TYPE_CHECKING:
    from srlcli.sim.env import NavigationEnv
    from srlcli.sim.gym_task import PixelTask


@functools.cache
def _env_files() -> tuple[Path, ...]:
    return tuple(sorted((conf_dir() / "env").glob("*.yaml")))


@functools.cache
def shipped_tasks() -> tuple[str, ...]:
    """Returns the names of the shipped gym pixel tasks: the conf/env files with a ``gym`` section."""
    return tuple(p.stem for p in _env_files() if "gym" in OmegaConf.load(p))


@functools.cache
def shipped_rooms() -> tuple[str, ...]:
    """Returns the names of the shipped rooms: every other conf/env file."""
    return tuple(p.stem for p in _env_files() if p.stem not in shipped_tasks())


def open_env(room: EnvConfig, robot: RobotConfig, render_mode: str | None = None,
             camera: bool = True) -> NavigationEnv | PixelTask:
    """Returns the env of a composed ``env`` config: a room's NavigationEnv, or a gym task's PixelTask (which
    has no use for the robot). ``camera=False``: the camera is not part of the observation."""
    # imported here, not above: registering the ids needs this module, not the envs (and sim.env imports pybullet)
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
    """Registers the Gymnasium id of every shipped room and gym task (``env_id``), those not registered yet:
    ``gymnasium.make("srl/SmallSquare-v0", robot=..., room_overrides=[...])`` opens it with ``make_env``."""
    for room in (*shipped_rooms(), *shipped_tasks()):
        if env_id(room) not in gymnasium.registry:
            gymnasium.register(id=env_id(room), entry_point="srlcli.sim.registration:make_env",
                               kwargs={"room": room})
