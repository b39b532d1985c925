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

In a room that draws its target per episode (``target_draw: episode``) each curriculum episode first draws its
target, uniformly from the room's targets with the loop's generator, and starts along the path to that one; the
level is shared by the targets. After the curriculum the room draws its targets itself again.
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


def gated_level(outcomes: list[str], episodes: int, gate: float) -> int:
    """The level (1 to LEVELS, or LEVELS + 1 when done) of a curriculum gated at hit rate ``gate`` over its first
    ``episodes`` episodes, after episodes with ``outcomes``: a run's own episodes table tells where it got to."""
    level, hits = 1, []
    for outcome in outcomes[:episodes]:
        hits.append(outcome == "target")
        if len(hits) >= WINDOW and np.mean(hits[-WINDOW:]) >= gate:
            level, hits = level + 1, []
        if level > LEVELS:
            break
    return level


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
        # the targets its episodes walk back from: the room's one, or each that it draws per episode
        self.draws_target = room.target_draw == "episode"
        self.targets = list(range(len(room.targets))) if self.draws_target else [room.target]
        self._walks = {i: _Walk(room, paths, tuple(float(v) for v in room.targets[i])) for i in self.targets}
        self.min_distance = room.target_radius_m + 0.1  # never inside the target circle

    def level(self, outcomes: list[str]) -> int:
        """A gated curriculum's level (1 to LEVELS, or LEVELS + 1 when done) after episodes with ``outcomes``."""
        return gated_level(outcomes, self.episodes, self.gate)

    def target(self, episode: int, rng: np.random.Generator) -> int | None:
        """The target episode ``episode`` walks back from, drawn with ``rng``, in a room that draws its target per
        episode and while the curriculum lasts (None otherwise, with no draw: the room picks its own)."""
        if not self.draws_target or episode > self.episodes:
            return None
        return int(self.targets[rng.integers(len(self.targets))])

    def start(self, episode: int, rng: np.random.Generator, outcomes: list[str] | None = None,
              target: int | None = None) -> tuple[float, float, float] | None:
        """``outcomes``: the outcomes of the episodes before ``episode``, which a gated curriculum needs.
        ``target``: the episode's target (``target(episode, rng)``) in a room that draws one per episode."""
        if episode > self.episodes:
            return None
        if self.draws_target == (target is None):
            raise ValueError("a room that draws its target per episode walks back from the episode's target "
                             "(target=curriculum.target(episode, rng)); a room with one target takes none")
        walk = self._walks[self.targets[0] if target is None else target]
        if self.gate:
            if outcomes is None or len(outcomes) != episode - 1:
                raise ValueError(f"a gated curriculum needs the outcomes of the {episode - 1} episodes before "
                                 f"episode {episode}")
            step, steps = self.level(outcomes), LEVELS
            if step > LEVELS:
                return None
        else:
            step, steps = episode, self.episodes
        # the path distance it starts at: step / steps of the start's, never inside the target's band
        goal = max(walk.start_distance * step / steps, self.min_distance + BAND_M)
        near = np.flatnonzero((walk.distances <= goal) & (walk.distances >= max(goal - BAND_M, self.min_distance)))
        if not len(near):  # a room too narrow for the band here: the cell closest to the goal distance
            near = np.array([int(np.argmin(np.abs(walk.distances - goal)))])
        i = int(near[rng.integers(len(near))])
        theta = float(walk.headings[i]) + float(rng.uniform(-HEADING_NOISE_RAD, HEADING_NOISE_RAD))
        theta = math.atan2(math.sin(theta), math.cos(theta))
        return float(walk.positions[i, 0]), float(walk.positions[i, 1]), theta


class _Walk:
    """One target's side of a curriculum: the reachable cells, their path distances to it and the heading down
    the path from each, and the room's start's path distance."""

    def __init__(self, room: EnvConfig, paths: PathDistance, target: tuple[float, float]):
        field = paths.field(target)
        reachable = paths.reachable(target)
        self.start_distance = paths(room.start.x, room.start.y, target)
        self.positions = paths.cell_positions(reachable)
        self.distances = field[reachable]
        self.headings = paths.downhill(target)


def shortest_drive_steps(room: EnvConfig, paths: PathDistance) -> float:
    """The control steps the shortest path from the room's own start to its target takes at full speed
    (``env.action.v_max_mps`` for ``env.control_dt_s`` a step; the mean over the targets of a room that draws one
    per episode); ``paths``: the room's ``robot_paths``. The crash check (``analysis.outcomes.crash_optimum``)
    compares a curriculum run's last episodes with it, since the curriculum's first episodes begin next to the
    target and are short by design."""
    chosen = range(len(room.targets)) if room.target_draw == "episode" else [room.target]
    distance = np.mean([paths(room.start.x, room.start.y, tuple(float(v) for v in room.targets[i])) for i in chosen])
    return float(distance) / (room.action.v_max_mps * room.control_dt_s)


def crash_baseline_steps(room: EnvConfig, start_curriculum: int, clearance_m: float,
                         paths: PathDistance | None = None) -> float | None:
    """The crash check's baseline for a run with ``rl.start_curriculum`` episodes of curriculum: its
    ``shortest_drive_steps`` (along ``paths``, else the room's ``robot_paths`` for ``clearance_m``); None without a
    curriculum, where the run's own first episodes are the baseline."""
    if not start_curriculum:
        return None
    return shortest_drive_steps(room, paths if paths is not None else robot_paths(room, clearance_m))
