"""The simulated world: a TurtleBot3 Waffle Pi with camera and lidar in rooms built from YAML.

Importing it imports pybullet with its banner silenced and nothing else; the Gymnasium ids ``srl/...`` exist
after ``srlcli.sim.register_envs()``."""

from __future__ import annotations

import os
import sys
from collections.abc import Iterator
from contextlib import contextmanager

from srlcli.sim.registration import register_envs

__all__ = ["quiet_stdout", "register_envs"]


@contextmanager
def quiet_stdout() -> Iterator[None]:
    """Silences C-level stdout and stderr (pybullet's banner lines) for the duration of the block."""
    sys.stdout.flush()
    sys.stderr.flush()
    saved = os.dup(1), os.dup(2)
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        os.dup2(devnull, 2)
        yield
    finally:
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for fd in (*saved, devnull):
            os.close(fd)


with quiet_stdout():
    import pybullet  # noqa: F401  (prints its build time on first import)
