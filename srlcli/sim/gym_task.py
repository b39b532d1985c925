"""A Gymnasium task seen from its rendered frames (thesis 5.4.3): Pendulum and LunarLanderContinuous from pixels.

The task speaks the same interface as the rooms' ``NavigationEnv``, so every stage runs it without a special
case: the observation is ``Dict(camera=uint8[H, W, 3])`` (the task's ``rgb_array`` frame, area-resized), the
action space is the task's own Box, and ``info`` carries the ground truth under ``pose`` (here the task's
observation vector, for evaluation and the ground-truth baseline only), an empty ``target``, the outcome, the
step count and the action applied last.
"""

from __future__ import annotations

import os
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from PIL import Image

from srlcli.schema import OUTCOMES, EnvConfig

RUNNING, COLLISION, TARGET, TIMEOUT = (OUTCOMES.index(o) for o in ("running", "collision", "target", "timeout"))
# the tasks draw with pygame: headless, with no display or audio device to look for
os.environ.setdefault("SDL_VIDEODRIVER", "dummy")


def area_resize(frame: np.ndarray, height: int, width: int) -> np.ndarray:
    """Returns ``frame`` [h, w, 3] uint8 resized to [height, width, 3] by area averaging (each output pixel the
    mean of the input pixels it covers, as the rooms' camera is anti-aliased)."""
    if frame.shape[:2] == (height, width):
        return frame
    h, w = frame.shape[:2]
    if h % height == 0 and w % width == 0:  # whole blocks: the exact mean from integer sums
        bh, bw = h // height, w // width
        # sum the bh rows of each block in the frame's own memory order (255 * bh * bw fits in uint16 up to
        # 257 pixels a block), then the bw columns as strided slices of a small channel-major copy
        rows = np.ascontiguousarray(frame).reshape(height, bh, w * 3)
        sums = rows[:, 0].astype(np.uint16)
        for i in range(1, bh):
            sums += rows[:, i]
        planar = np.ascontiguousarray(sums.reshape(height, w, 3).transpose(0, 2, 1))  # [height, 3, w]
        cols = planar[..., 0::bw].copy()
        for j in range(1, bw):
            cols += planar[..., j::bw]
        return np.ascontiguousarray(np.rint(cols / np.float32(bh * bw)).astype(np.uint8).transpose(0, 2, 1))
    return np.asarray(Image.fromarray(frame).resize((width, height), Image.Resampling.BOX), dtype=np.uint8)


class PixelTask(gym.Env):
    """A Gymnasium task whose observation is its own rendering, resized to ``env.gym.image_hw``.

    The episode ends as the task's does: truncated at ``env.max_steps`` (outcome ``timeout``), or terminated
    by the task, where a last reward of at least ``env.gym.target_reward`` is the goal reached (``target``)
    and anything else a failure (``collision``).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 30}

    def __init__(self, room: EnvConfig, render_mode: str | None = None, camera: bool = True):
        if room.gym is None:
            raise ValueError(f"env '{room.name}' is a room, not a gym task")
        self.room, self.task, self.use_camera, self.render_mode = room, room.gym, camera, render_mode
        self.inner = gym.make(self.task.id, render_mode="rgb_array", max_episode_steps=room.max_steps)
        height, width = self.task.image_hw
        sensors = {"camera": spaces.Box(0, 255, shape=(height, width, 3), dtype=np.uint8)} if camera else {}
        self.observation_space = spaces.Dict(sensors)
        inner_space = self.inner.action_space
        if not isinstance(inner_space, spaces.Box):
            raise ValueError(f"{self.task.id} has a {type(inner_space).__name__} action space; a pixel task needs "
                             "a Box (continuous actions, as DDPG does)")
        self.action_space = spaces.Box(inner_space.low.astype(np.float32), inner_space.high.astype(np.float32))
        size = int(np.prod(self.inner.observation_space.shape))
        if size != len(self.task.ground_truth):
            raise ValueError(f"{self.task.id} observes {size} numbers, but env.gym.ground_truth names "
                             f"{len(self.task.ground_truth)}: {list(self.task.ground_truth)}")
        self.target = np.zeros(0)
        self._steps = 0
        self._action = np.zeros(self.action_space.shape)
        self._state = np.zeros(size)
        self._camera: np.ndarray | None = None

    @property
    def ground_truth_names(self) -> tuple[str, ...]:
        return tuple(self.task.ground_truth)

    def _observe(self) -> dict[str, np.ndarray]:
        if not self.use_camera:  # the ground-truth baseline: no frame to draw
            return {}
        height, width = self.task.image_hw
        if not self.task.draw_action:  # the pendulum draws its arrow only while it holds a last torque
            self.inner.unwrapped.last_u = None
        self._camera = area_resize(np.asarray(self.inner.render(), np.uint8), height, width)
        return {"camera": self._camera}

    def _info(self, outcome: int) -> dict[str, Any]:
        return {"pose": self._state.copy(), "target": self.target.copy(), "outcome": OUTCOMES[outcome],
                "steps": self._steps, "action": self._action.copy()}

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Starts an episode as the task does (its own random start); a start curriculum's pose is refused."""
        super().reset(seed=seed)
        if options and options.get("start") is not None:
            raise ValueError(f"task '{self.room.name}' has no start pose to set")
        state, _ = self.inner.reset(seed=seed)
        self._state = np.asarray(state, np.float64).ravel()
        self._steps = 0
        self._action = np.zeros(self.action_space.shape)
        return self._observe(), self._info(RUNNING)

    def step(self, action):
        action = np.asarray(action, dtype=np.float64).reshape(self.action_space.shape)
        if not np.isfinite(action).all():
            raise ValueError(f"action must be finite, got {action.tolist()}")
        action = np.clip(action, self.action_space.low, self.action_space.high)
        self._action = action
        state, reward, terminated, truncated, _ = self.inner.step(action.astype(np.float32))
        self._state = np.asarray(state, np.float64).ravel()
        self._steps += 1
        outcome = RUNNING
        if terminated:
            goal = self.task.target_reward
            outcome = TARGET if goal is not None and reward >= goal else COLLISION
        elif truncated:
            outcome = TIMEOUT
        return self._observe(), float(reward), bool(terminated), bool(truncated), self._info(outcome)

    def render(self):
        if self.render_mode == "rgb_array":
            return self._camera
        return None

    def close(self):
        self.inner.close()
