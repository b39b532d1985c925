"""The navigation task as a Gymnasium env: camera + lidar in, (v, w) out, reward eq. 4.3."""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from srlcli.schema import OUTCOMES, EnvConfig, RobotConfig
from srlcli.sim.world import Pose, World

RUNNING, COLLISION, TARGET, TIMEOUT, WRONG_TARGET = range(len(OUTCOMES))  # the codes of schema.OUTCOMES


def distance_reward(distance_m: float, a: float) -> float:
    """Eq. 4.3 away from walls and target: 1 - exp(a * distance)."""
    return 1.0 - math.exp(a * distance_m)


class NavigationEnv(gym.Env):
    """A TurtleBot3 Waffle Pi driving to a target in one room.

    Observation: ``Dict(camera=uint8[H, W, 3], lidar=float32[num_beams])``; with ``camera=False`` the
    camera is not rendered and the dict holds the lidar only (the lidar decides collisions, so it stays).
    Action: (v, w) in ``Box([0, -w_max], [v_max, w_max])``; actions outside are clipped.
    The episode terminates on a collision (any lidar reading below the collision distance, reward
    -r_t) or on reaching the target (reward +r_t), in a room with ``wrong_target_ends`` also on reaching
    another of its targets (reward -r_t), and is truncated after ``max_steps`` steps.
    ``info`` carries the ground-truth pose, the target, the outcome, the step count and the (v, w) applied
    last (zeros at the start).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 1}

    def __init__(self, room: EnvConfig, robot: RobotConfig, render_mode: str | None = None, camera: bool = True):
        self.room, self.robot_cfg, self.use_camera = room, robot, camera
        self.render_mode = render_mode
        self.world = World(room, robot)
        cam, lidar = robot.camera, robot.lidar
        sensors = {"lidar": spaces.Box(lidar.min_range_m, lidar.max_range_m, shape=(lidar.num_beams,),
                                       dtype=np.float32)}
        if camera:
            sensors["camera"] = spaces.Box(0, 255, shape=(cam.height_px, cam.width_px, 3), dtype=np.uint8)
        self.observation_space = spaces.Dict(sensors)
        act = room.action
        self.action_space = spaces.Box(np.array([0.0, -act.w_max_radps], dtype=np.float32),
                                       np.array([act.v_max_mps, act.w_max_radps], dtype=np.float32))
        self.target = np.asarray(room.targets[room.target], dtype=np.float64)
        self._target_index = room.target
        self._steps = 0
        self._action = np.zeros(2)
        self._camera: np.ndarray | None = None

    ground_truth_names = ("x", "y", "theta")  # info["pose"], in order

    def _observe(self) -> dict[str, np.ndarray]:
        obs = {"lidar": self.world.read_lidar(self.np_random)}
        if self.use_camera:
            self.world.show_cues(self._target_index, self._steps)
            self._camera = obs["camera"] = self.world.read_camera()
        return obs

    def _info(self, outcome: int) -> dict[str, Any]:
        p = self.world.pose
        return {"pose": np.array([p.x, p.y, p.theta]), "target": self.target.copy(),
                "outcome": OUTCOMES[outcome], "steps": self._steps, "action": self._action.copy()}

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Starts an episode at the room's start, or at ``options["start"]`` = (x, y, theta) where given (a
        start curriculum's pose; the caller keeps it clear of walls). The active target is the room's
        ``target``, one drawn from ``targets`` with the env's RNG where the room draws one per episode
        (``target_draw: episode``), or ``options["target"]`` (an index) where given; the cues show it."""
        super().reset(seed=seed)
        index = self.room.target
        if self.room.target_draw == "episode":
            index = int(self.np_random.integers(len(self.room.targets)))
        if options and options.get("target") is not None:
            index = int(options["target"])
            if not 0 <= index < len(self.room.targets):
                raise ValueError(f"room '{self.room.name}' has targets 0..{len(self.room.targets) - 1}, got {index}")
        self.target = np.asarray(self.room.targets[index], dtype=np.float64)
        self._target_index = index
        start = self.room.start
        pose = Pose(start.x, start.y, start.theta_rad)
        if options and options.get("start") is not None:
            x, y, theta = (float(v) for v in options["start"])
            pose = Pose(x, y, theta)
        self.world.reset_robot(pose)
        self._steps = 0
        self._action = np.zeros(2)  # the (v, w) applied last, after clipping: none yet
        return self._observe(), self._info(RUNNING)

    def step(self, action):
        action = np.asarray(action, dtype=np.float64)
        if action.shape != (2,) or not np.isfinite(action).all():
            # clipping would turn NaN into a limit and drive on as if the policy had chosen it
            raise ValueError(f"action must be two finite numbers (v, w), got {action.tolist()}")
        v, w = np.clip(action, self.action_space.low, self.action_space.high)
        self._action = np.array([v, w])
        pose = self.world.drive(float(v), float(w), self.room.control_dt_s)
        self._steps += 1
        obs = self._observe()
        distance = math.hypot(pose.x - self.target[0], pose.y - self.target[1])
        r_t = self.room.reward.terminal
        # A collision is checked first: touching a wall inside the target circle is still a crash.
        if float(obs["lidar"].min()) < self.robot_cfg.collision_distance_m:
            outcome, reward = COLLISION, -r_t
        elif distance < self.room.target_radius_m:
            outcome, reward = TARGET, r_t
        elif self.room.wrong_target_ends and self._at_another_target(pose):
            outcome, reward = WRONG_TARGET, -r_t
        else:
            outcome, reward = RUNNING, distance_reward(distance, self.room.reward.a)
        terminated = outcome != RUNNING
        truncated = not terminated and self._steps >= self.room.max_steps
        if truncated:
            outcome = TIMEOUT
        return obs, float(reward), terminated, truncated, self._info(outcome)

    def _at_another_target(self, pose) -> bool:
        return any(math.hypot(pose.x - x, pose.y - y) < self.room.target_radius_m
                   for i, (x, y) in enumerate(self.room.targets) if i != self._target_index)

    def render(self):
        if self.render_mode == "rgb_array":
            return self._camera if self._camera is not None else self.world.read_camera()
        return None

    def close(self):
        self.world.close()
