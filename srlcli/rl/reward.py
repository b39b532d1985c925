"""What DDPG learns from beside the thesis's reward (eq. 4.3), which the env keeps computing.

Eq. 4.3 charges -r_t for a collision and 1 - exp(a * distance) < 0 for every other step, so where the target is
far along a path an early collision is cheaper than a long search, and DDPG can learn to crash (the crash
optimum). The options below change only the rewards stored in DDPG's replay memory; the episode rewards, target
hits and the SRL data keep eq. 4.3, so runs stay comparable:

- ``collision: timeout``: a collision costs -r_t plus the step rewards a time-out from there would still
  collect (``max_steps - t`` steps at the collision's distance): crashing is never cheaper than waiting.
- ``shaping: k > 0``: potential-based shaping (Ng, Harada and Russell 1999) with Phi = -k * distance to the
  target: + gamma * Phi(s') - Phi(s), with Phi = 0 after a terminal step; it leaves the optimal policy as it is.
- ``distance: path``: every distance above, and the step reward 1 - exp(a * distance) itself, measured along
  the shortest collision-free path around walls and blocks (sim/geodesic.py) instead of the straight line.
  Where a wall stands between start and target, eq. 4.3's straight line makes the wall's near side a local
  optimum that no potential-based shaping can remove; the path distance decreases all along the way. It is
  not policy-invariant: it is another reward, of eq. 4.3's form. ``euclidean`` (default) is eq. 4.3's own.
"""

from __future__ import annotations

import math
from typing import Any

from srlcli.errors import ConfigError
from srlcli.schema import COLLISION_OPTIONS, DISTANCE_OPTIONS, DdpgConfig, EnvConfig, RlRewardConfig
from srlcli.sim.env import distance_reward
from srlcli.sim.geodesic import PathDistance

# The path distance keeps this much more than the collision distance from walls and blocks: a robot that follows
# the shortest path exactly would graze the corners it turns round (its turning radius at full speed is v/w = 1 m).
PATH_MARGIN_M = 0.2
# Where that margin closes a passage on the way from the room's start to a target (a passage between twice the
# collision distance and twice the clearance wide: the robot fits, the path would not), the largest of these that
# leaves the way open. Every shipped room keeps the full margin.
NARROWER_MARGINS_M = (0.15, 0.1, 0.05, 0.0)


def robot_paths(room: EnvConfig, collision_distance_m: float) -> PathDistance:
    """The path distance the robot's options use (path rewards, the start curriculum): around walls and blocks
    with the collision distance plus PATH_MARGIN_M to spare, or plus the largest of NARROWER_MARGINS_M where the
    full margin would cut the room's start off from its target (from one of them, where it draws one per
    episode); ``path_margin`` says which it took. Raises ConfigError where even the collision distance alone cuts
    them apart: no way from the start to that target."""
    start = (room.start.x, room.start.y)
    chosen = room.targets if room.target_draw == "episode" else [room.targets[room.target]]
    targets = [(float(t[0]), float(t[1])) for t in chosen]
    for margin in (PATH_MARGIN_M, *NARROWER_MARGINS_M):
        paths = PathDistance(room, collision_distance_m + margin)
        cut = [t for t in targets if not _joined(paths, start, t)]
        if not cut:
            return paths
    raise ConfigError(f"env: no way from the room's start ({start[0]:g}, {start[1]:g}) to its target ({cut[0][0]:g}, "
                     f"{cut[0][1]:g}) keeps robot.collision_distance_m={collision_distance_m:g} from every wall and "
                     f"block: widen the passage between them, or move the start or the target")


def needs_paths(rl: DdpgConfig) -> bool:
    """Whether a room's learner uses ``robot_paths``: a path reward or a start curriculum."""
    return rl.reward.distance == "path" or bool(rl.start_curriculum)


def path_margin(paths: PathDistance, collision_distance_m: float) -> float:
    """The margin beyond the collision distance that ``robot_paths`` gave ``paths``."""
    return round(paths.clearance_m - collision_distance_m, 6)


def _joined(paths: PathDistance, start: tuple[float, float], target: tuple[float, float]) -> bool:
    """Whether ``paths`` joins the start to the target (False where the target stands in its blocked band)."""
    try:
        return paths.joined(*start, target)
    except ValueError:
        return False


def target_distance(info: dict[str, Any]) -> float:
    pose, target = info["pose"], info["target"]
    return math.hypot(float(pose[0] - target[0]), float(pose[1] - target[1]))


class RewardForLearning:
    """Maps the env's reward of one step to the reward DDPG stores; the identity with the defaults."""

    def __init__(self, cfg: RlRewardConfig, room: EnvConfig, gamma: float, clearance_m: float,
                 paths: PathDistance | None = None):
        """``clearance_m``: the robot's collision distance; ``paths``: its ``robot_paths`` where the caller has
        them already (made here when needed otherwise)."""
        if cfg.collision not in COLLISION_OPTIONS:
            raise ValueError(f"collision must be one of {', '.join(COLLISION_OPTIONS)}, got {cfg.collision!r}")
        if cfg.distance not in DISTANCE_OPTIONS:
            raise ValueError(f"distance must be one of {', '.join(DISTANCE_OPTIONS)}, got {cfg.distance!r}")
        self.cfg, self.room, self.gamma = cfg, room, gamma
        self.identity = cfg.collision == "thesis" and cfg.shaping == 0 and cfg.distance == "euclidean"
        self.path = None
        if cfg.distance == "path":
            self.path = paths if paths is not None else robot_paths(room, clearance_m)
        self._last: tuple[tuple[float, ...], float] | None = None  # (pose and target, path distance)

    def distance(self, info: dict[str, Any]) -> float:
        """The distance to the target the options use: the straight line, or along the room's free paths. The
        last path lookup is kept: a step's ``before`` is the previous step's ``after``."""
        if self.path is None:
            return target_distance(info)
        key = (float(info["pose"][0]), float(info["pose"][1]), float(info["target"][0]), float(info["target"][1]))
        if self._last is None or self._last[0] != key:
            self._last = (key, self.path(key[0], key[1], key[2:]))
        return self._last[1]

    def __call__(self, reward: float, before: dict[str, Any], after: dict[str, Any], terminated: bool) -> float:
        if self.identity:
            return reward
        r = reward
        d_before = self.distance(before) if self.cfg.shaping else 0.0  # looked up first: it is the last step's after
        d_after = self.distance(after)
        if self.path is not None and after["outcome"] in ("running", "timeout"):  # eq. 4.3 on the path distance
            r = distance_reward(d_after, self.room.reward.a)
        if self.cfg.collision == "timeout" and after["outcome"] == "collision":
            remaining = max(self.room.max_steps - int(after["steps"]), 0)
            r += remaining * distance_reward(d_after, self.room.reward.a)
        if self.cfg.shaping:
            phi_after = 0.0 if terminated else -self.cfg.shaping * d_after
            r += self.gamma * phi_after + self.cfg.shaping * d_before
        return r
