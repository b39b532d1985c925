"""Gymnasium wrappers that let Stable-Baselines3 train on our envs as they are, from pixels.

SB3 asks two things our envs do not give: a Box action space in [-1, 1] (its squashed Gaussians and noise
assume it) and camera images of at least 36 x 36 (its NatureCNN's 8x8/4, 4x4/2 and 3x3/1 convolutions
leave nothing of a smaller image; our camera is 32 x 24). ``for_sb3`` adds what an env lacks, ``sb3_env``
opens a shipped room or gym task with it::

    env = sb3_env("small_square")                   # Dict(camera uint8 [48, 64, 3], lidar), actions in [-1, 1]
    SAC("MultiInputPolicy", env, buffer_size=10_000).learn(10_000)

A learned state instead of pixels: ``srlcli.rl.wrappers`` (it needs an encoder, which sim does not know).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.wrappers import RescaleAction

from srlcli.errors import ConfigError
from srlcli.sim.registration import env_id, register_envs, shipped_rooms, shipped_tasks

SB3_MIN_IMAGE_PX = 36  # the smallest height and width SB3's NatureCNN (and its check_env) accept


class UpscaledCamera(gym.ObservationWrapper):
    """The env with its camera image repeated k times along height and width: ``Dict(camera=uint8[k H, k W, 3],
    ...)``, the other keys (the lidar) unchanged, k the smallest integer that makes both sides >= ``min_px``
    (2 for our 24 x 32 camera: 48 x 64).

    Why a wrapper that upscales, not a features extractor for small images: with the image at SB3's minimum
    size, SB3's own ``MultiInputPolicy`` / ``CnnPolicy`` and its ``check_env`` take the env as they find it,
    with no ``policy_kwargs`` to pass to each algorithm. Why an integer nearest-neighbour repeat, not an
    interpolating resize: every camera pixel reaches the CNN unchanged as a k x k block, no colour is
    invented between the room's flat-coloured walls, and it stays uint8 (SB3 scales images by 1/255 itself).
    The price is k^2 times the pixels in the replay buffer and in the CNN's first layer (size ``buffer_size``
    with that in mind: 9216 bytes per observation at k = 2, twice that with next observations).
    """

    def __init__(self, env: gym.Env, min_px: int = SB3_MIN_IMAGE_PX, key: str = "camera"):
        super().__init__(env)
        space = env.observation_space
        image = space.spaces.get(key) if isinstance(space, spaces.Dict) else None
        if not (isinstance(image, spaces.Box) and image.dtype == np.uint8 and len(image.shape) == 3):
            raise ConfigError(f"UpscaledCamera needs a Dict observation with a uint8 image '{key}' [H, W, C], got "
                              f"{space}; open the env with its camera (camera=True), or leave the wrapper out")
        if min_px < 1:
            raise ConfigError(f"min_px must be a positive number of pixels, got {min_px}")
        height, width, channels = image.shape
        self.key = key
        self.factor = max(1, math.ceil(min_px / min(height, width)))
        k = self.factor
        self.observation_space = spaces.Dict({
            **space.spaces,
            key: spaces.Box(0, 255, shape=(k * height, k * width, channels), dtype=np.uint8),
        })

    def observation(self, observation: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        """Returns the observation with its image [H, W, C] as [k H, k W, C], each pixel a k x k block."""
        image = observation[self.key]
        return {**observation, self.key: image.repeat(self.factor, axis=0).repeat(self.factor, axis=1)}


def _is_unit_box(space: spaces.Space) -> bool:
    return isinstance(space, spaces.Box) and bool(np.all(space.low == -1) and np.all(space.high == 1))


def for_sb3(env: gym.Env, min_image_px: int = SB3_MIN_IMAGE_PX) -> gym.Env:
    """Returns ``env`` wrapped as SB3 wants it: a Box action space rescaled onto [-1, 1] (gymnasium's
    ``RescaleAction``: -1 is the env's low bound, +1 its high bound) and a camera smaller than
    ``min_image_px`` upscaled (``UpscaledCamera``). What the env already has is left as it is, so a
    learned-state env (a Box observation) gets the action rescaling only."""
    space = env.observation_space
    image = space.spaces.get("camera") if isinstance(space, spaces.Dict) else None
    if image is not None and min(image.shape[:2]) < min_image_px:
        env = UpscaledCamera(env, min_image_px)
    if isinstance(env.action_space, spaces.Box) and not _is_unit_box(env.action_space):
        # float32 bounds: float ones would make gymnasium warn that it casts them to the space's float32
        env = RescaleAction(env, np.float32(-1.0), np.float32(1.0))
    return env


def sb3_env(room: str = "small_square", robot: str = "waffle_pi", room_overrides: Sequence[str] = (),
            robot_overrides: Sequence[str] = (), render_mode: str | None = None,
            min_image_px: int = SB3_MIN_IMAGE_PX,
            observation_wrapper: Callable[[gym.Env], gym.Env] | None = None) -> gym.Env:
    """Returns the shipped room or gym task ``room`` (a conf/env name: ``small_square``, ``pendulum``), opened
    with ``gymnasium.make`` (its id registered first) and wrapped by ``for_sb3``: SB3's algorithms train on it
    unchanged.

    ``observation_wrapper`` wraps the env's own observation first, before SB3's wrappers see it (a learned
    state: ``srlcli.rl.wrappers.learned_state_env``). ``room_overrides`` and ``robot_overrides`` are config
    overrides relative to the room and robot (``"max_steps=100"``).
    """
    known = (*shipped_rooms(), *shipped_tasks())
    if room not in known:
        raise ConfigError(f"unknown room or gym task '{room}'; known: {', '.join(known)}")
    kwargs: dict[str, Any] = {"robot": robot, "room_overrides": list(room_overrides),
                              "robot_overrides": list(robot_overrides), "render_mode": render_mode}
    register_envs()
    env = gym.make(env_id(room), **kwargs)
    if observation_wrapper is not None:
        env = observation_wrapper(env)
    return for_sb3(env, min_image_px)
