"""A train-srl encoder's state as a Gymnasium observation, so Stable-Baselines3 (SAC, TD3, PPO) trains on it.

::

    env = learned_state_env("small_square", "outputs/small_square/srl/set3-early_fusion-seed0/encoder.pt")
    SAC("MlpPolicy", env).learn(10_000)      # observation: s = phi(o), float32 [state_dim]; actions in [-1, 1]

The state is the one train-rl's DDPG sees before its own options (``state.standardize``, ``velocity``,
``append``): the encoder in eval mode, in its training precision, one observation at a time, through
``srlcli.rl.state.build_state``. SB3's ``VecNormalize`` standardises it where wanted.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch
from gymnasium import spaces

from srlcli.errors import ArtefactError
from srlcli.rl.state import StateSpec, build_state
from srlcli.sim.wrappers import sb3_env
from srlcli.srl.checkpoint import load_encoder


def _check_observation(path: Path, meta: dict[str, Any], env: gym.Env) -> None:
    """Raises ArtefactError if the encoder was trained in another room, or for sensors other than the env's
    observation gives."""
    room = getattr(getattr(env.unwrapped, "room", None), "name", None)
    if room is not None and meta.get("env") not in (None, room):
        raise ArtefactError(f"the encoder at {path} was trained in room '{meta.get('env')}', not '{room}'; train "
                            f"one with `srl train-srl env={room}`, or open room '{meta.get('env')}'")
    spec = meta["observation_spec"]
    space = env.observation_space
    given = space.spaces if isinstance(space, spaces.Dict) else {}
    want = {"camera": None if spec["camera_shape"] is None else list(spec["camera_shape"]),
            "lidar": None if spec["lidar_beams"] is None else [spec["lidar_beams"]]}
    got = {k: list(given[k].shape) if k in given else None for k in want}
    if any(shape is not None and got[k] != shape for k, shape in want.items()):
        raise ArtefactError(f"the encoder at {path} expects camera {want['camera']} and lidar {want['lidar']}, but "
                            f"the env observes camera {got['camera']} and lidar {got['lidar']}; wrap the env's own "
                            "observation (LearnedState inside for_sb3 and UpscaledCamera), of the robot the "
                            "encoder was trained for")


class LearnedState(gym.ObservationWrapper):
    """The env with the state s = phi(o) of the train-srl encoder at ``encoder_path`` (its ``encoder.pt``) as
    its observation: ``Box(-inf, inf, [state_dim], float32)``. Actions, rewards and info are the env's.

    A recurrent encoder keeps its memory of the episode as train-rl's does (its checkpoint's ``context``:
    the LSTM's hidden state carried from step to step, or its window of the last L observations) and
    forgets it at every ``reset``, SB3's automatic resets at an episode's end included.
    The encoder is refused (ArtefactError) where it was trained in another room or for other sensor shapes.
    """

    def __init__(self, env: gym.Env, encoder_path: str | Path, device: torch.device | str = "cpu"):
        super().__init__(env)
        path = Path(encoder_path)
        encoder, meta = load_encoder(path, device)
        _check_observation(path, meta, env)
        self.encoder_path = path
        self.state = build_state(StateSpec("srl"), encoder, device=device)
        self.observation_space = spaces.Box(-np.inf, np.inf, shape=(self.state.dim,), dtype=np.float32)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        """Returns the env's reset with the episode's first state; a recurrent encoder starts from zero."""
        self.state.reset()  # before the first observation is encoded
        return super().reset(seed=seed, options=options)

    def observation(self, observation: dict[str, np.ndarray]) -> np.ndarray:
        """Returns s = phi(o) [state_dim] float32 of the env's observation dict."""
        return self.state(observation, {})


def learned_state_env(room: str, encoder_path: str | Path, robot: str = "waffle_pi",
                      room_overrides: Sequence[str] = (), robot_overrides: Sequence[str] = (),
                      device: torch.device | str = "cpu") -> gym.Env:
    """Returns the shipped room (or gym task) ``room`` with the learned state of the encoder at
    ``encoder_path`` as its observation and its actions in [-1, 1]: what SB3's ``MlpPolicy`` trains on."""
    return sb3_env(room, robot, room_overrides, robot_overrides,
                   observation_wrapper=lambda env: LearnedState(env, encoder_path, device))
