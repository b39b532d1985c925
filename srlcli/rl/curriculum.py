"""A reverse start curriculum for rooms whose target lies far along a path (``rl.start_curriculum``).

With eq. 4.3 an early collision costs less than a long search, so where the target is far round a wall DDPG on
the room's fixed start learns to crash before it ever finds the target (the crash optimum). A reverse
curriculum (Florensa et al. 2017, "Reverse curriculum generation for reinforcement learning") starts the first
episodes near the target and moves the start back along the path: episode e of the first K starts at a free
position whose path distance to the target is about e / K of the fixed start's, heading down the path (its first
step along the shortest path) give or take 45 degrees. From episode K + 1 on, every episode starts at
the room's own start, so the hits counted over the last episodes are the thesis's task. The reward, the
network and the noise schedule are untouched; only where the first K episodes begin changes.

With a gate (``rl.curriculum_gate`` g > 0) the start moves back only as fast as the policy follows: the path
is cut into LEVELS stages, level l starting at l / LEVELS of the fixed start's path distance, and the next level
begins once the last WINDOW episodes of this one hit the target at a rate of at least g. After the last level
the episodes start at the room's own start, and from episode K + 1 on they do in any case. The level is a
function of the episodes' outcomes so far, so a resumed run continues where it stopped.
"""

from __future__ import annotations

import math

import numpy as np

from srlcli.rl.reward import robot_paths
from srlcli.schema import EnvConfig
from srlcli.sim.geodesic import PathDistance

HEADING_NOISE_RAD = math.pi / 4  # a start's heading: down the path, plus or minus this
BAND_M = 0.3  # a start's path distance lies in [goal - BAND_M, goal]
LEVELS = 10  # a gated curriculum's stages along the path
WINDOW = 10  # a gated level ends once the hit rate over its last WINDOW episodes reaches the gate


class StartCurriculum:
    """``start(episode, rng)``: the pose (x, y, theta) episode ``episode`` (1-based) starts at, or None for
    the room's own start."""

    def __init__(self, room: EnvConfig, episodes: int, paths: PathDistance, gate: float = 0.0):
        """``paths``: the room's ``rl.reward.robot_paths``; the starts are its reachable cells, so they keep the
        collision distance and the path's margin from every wall. ``gate``: 0 for the schedule by episode, or
        the hit rate that moves a gated curriculum to its next level."""
        if episodes < 1:
            raise ValueError(f"a start curriculum needs at least one episode, got {episodes}")
        if not 0.0 <= gate <= 1.0:
            raise ValueError(f"a curriculum's gate is a hit rate in [0, 1], got {gate}")
        self.episodes, self.gate = episodes, gate
        self.path = paths
        target = tuple(float(v) for v in room.targets[room.target])
        field = self.path.field(target)
        reachable = self.path.reachable(target)
        self.start_distance = self.path(room.start.x, room.start.y, target)
        self.positions = self.path.cell_positions(reachable)
        self.distances = field[reachable]
        self.headings = self.path.downhill(target)
        self.min_distance = room.target_radius_m + 0.1  # never inside the target circle

    def goal_distance(self, episode: int) -> float:
        """The path distance episode ``episode`` of the curriculum starts at (at most the start's)."""
        return max(self.start_distance * episode / self.episodes, self.min_distance + BAND_M)

    def level(self, outcomes: list[str]) -> int:
        """A gated curriculum's level (1 to LEVELS, or LEVELS + 1 when done) after episodes with ``outcomes``."""
        level, hits = 1, []
        for outcome in outcomes[:self.episodes]:
            hits.append(outcome == "target")
            if len(hits) >= WINDOW and np.mean(hits[-WINDOW:]) >= self.gate:
                level, hits = level + 1, []
            if level > LEVELS:
                break
        return level

    def start(self, episode: int, rng: np.random.Generator,
              outcomes: list[str] | None = None) -> tuple[float, float, float] | None:
        """``outcomes``: the outcomes of the episodes before ``episode``, which a gated curriculum needs."""
        if episode > self.episodes:
            return None
        if self.gate:
            if outcomes is None or len(outcomes) != episode - 1:
                raise ValueError(f"a gated curriculum needs the outcomes of the {episode - 1} episodes before "
                                 f"episode {episode}")
            level = self.level(outcomes)
            if level > LEVELS:
                return None
            goal = max(self.start_distance * level / LEVELS, self.min_distance + BAND_M)
        else:
            goal = self.goal_distance(episode)
        near = np.flatnonzero((self.distances <= goal) & (self.distances >= max(goal - BAND_M, self.min_distance)))
        if not len(near):  # a room too narrow for the band here: the cell closest to the goal distance
            near = np.array([int(np.argmin(np.abs(self.distances - goal)))])
        i = int(near[rng.integers(len(near))])
        theta = float(self.headings[i]) + float(rng.uniform(-HEADING_NOISE_RAD, HEADING_NOISE_RAD))
        theta = math.atan2(math.sin(theta), math.cos(theta))
        return float(self.positions[i, 0]), float(self.positions[i, 1]), theta


def shortest_drive_steps(room: EnvConfig, paths: PathDistance) -> float:
    """The control steps the shortest path from the room's own start to its target takes at full speed
    (``env.action.v_max_mps`` for ``env.control_dt_s`` a step); ``paths``: the room's ``robot_paths``. The crash
    check (``analysis.metrics.crash_optimum``) compares a curriculum run's last episodes with it, since the
    curriculum's first episodes begin next to the target and are short by design."""
    target = tuple(float(v) for v in room.targets[room.target])
    return paths(room.start.x, room.start.y, target) / (room.action.v_max_mps * room.control_dt_s)


def crash_baseline_steps(room: EnvConfig, start_curriculum: int, clearance_m: float,
                         paths: PathDistance | None = None) -> float | None:
    """The crash check's baseline for a run with ``rl.start_curriculum`` episodes of curriculum: its
    ``shortest_drive_steps`` (along ``paths``, else the room's ``robot_paths`` for ``clearance_m``); None without a
    curriculum, where the run's own first episodes are the baseline."""
    if not start_curriculum:
        return None
    return shortest_drive_steps(room, paths if paths is not None else robot_paths(room, clearance_m))
