"""An RL episode replayed in the simulator from its log: the target that was active, and what the sensors read
at each logged pose (srlcli/plots/video.py draws them).

trajectories.npz keeps the pose at each step, not what the sensors read there. Both sensors are functions of
the pose (srlcli/sim/world.py), so the frames are rendered again in a World of the run's own room and robot
(its config.yaml), with the room's cues as the env showed them at that step for the episode's target. The
lidar comes back without its noise (robot.lidar.noise_std_m, 0 by default): the env drew that from its own
random stream. The RL loop logs the active target at every step (trajectories.npz "target"); for a run made
before it did, a room that draws its target per episode has it replayed: the env drew it from that stream,
seeded with the run's seed, once at the RL loop's first reset and once per episode; with a noiseless lidar
nothing else draws from it. The rewards check the replay, or say the target alone with a noisy lidar: each
running step is paid eq. 4.3 for the distance to the active target.
"""

from __future__ import annotations

import math

import numpy as np
from gymnasium.utils import seeding

from srlcli.errors import SrlError
from srlcli.schema import EnvConfig, RobotConfig
from srlcli.sim.env import distance_reward
from srlcli.sim.world import Pose, World

_REWARD_TOLERANCE = 1e-4  # float32 rewards and poses agree with eq. 4.3 to about 1e-6


def drawn_targets(room: EnvConfig, robot: RobotConfig, seed: int, episodes: int) -> list[int] | None:
    """Returns the target index the env drew for each of a run's episodes 1..``episodes``, replaying its RNG
    as the RL loop seeded it (``seed`` at the first reset, one draw at that reset and one at each episode's);
    None where the room draws no targets or the lidar's noise draws from the same RNG between resets."""
    if room.target_draw != "episode" or robot.lidar.noise_std_m > 0:
        return None
    rng, _ = seeding.np_random(seed)
    draws = [int(rng.integers(len(room.targets))) for _ in range(episodes + 1)]
    return draws[1:]


def episode_target(room: EnvConfig, poses: np.ndarray, rewards: np.ndarray, episode: int,
                   drawn: int | None = None) -> int:
    """Returns the index of the target active in an episode of ``room``: the room's ``target``, or, in a room
    that draws one per episode, ``drawn`` (see drawn_targets) checked against the rewards, else the target
    whose eq. 4.3 reward for the distance from poses [T, 3] matches the episode's running rewards [T] (step
    k is paid at pose k + 1). Raises SrlError where the rewards contradict ``drawn``, or without ``drawn``
    fit no target or several (an episode that ended at its first step has no running step)."""
    if room.target_draw != "episode":
        return room.target
    paid, after = rewards[:-1].astype(np.float64), poses[1:, :2].astype(np.float64)  # the last step may be terminal
    fits = []
    for i, (tx, ty) in enumerate(room.targets):
        expected = [distance_reward(math.hypot(x - tx, y - ty), room.reward.a) for x, y in after]
        if len(paid) and np.abs(np.asarray(expected) - paid).max() < _REWARD_TOLERANCE:
            fits.append(i)
    if drawn is not None and (not len(paid) or drawn in fits):
        return drawn
    if drawn is not None:
        raise SrlError(f"episode {episode}'s rewards were not paid for target T{drawn + 1}, the one the env's "
                       f"replayed draws give: they cannot be replayed for this run; choose other video.episodes")
    if len(fits) != 1:
        why = ("it ended at its first step, before any distance reward" if not len(paid) else
               "its rewards fit none of them" if not fits else
               f"its rewards fit targets {', '.join(f'T{i + 1}' for i in fits)} alike")
        raise SrlError(f"cannot tell which of room '{room.name}''s targets was active in episode {episode}: {why} "
                       "(and the lidar's noise keeps the env's draws from being replayed); choose other "
                       "video.episodes")
    return fits[0]


def logged_target(room: EnvConfig, targets: np.ndarray) -> int | None:
    """Returns the index of the room's target at the episode's logged target positions [T, 2] (the RL loop
    logs them), or None where they are unknown (NaN: a run resumed from an older checkpoint) or no target."""
    if not len(targets) or not np.isfinite(targets).all():
        return None
    for i, position in enumerate(room.targets):
        if np.allclose(targets, position, atol=1e-5):
            return i
    return None


def episode_observations(room: EnvConfig, robot: RobotConfig, poses: np.ndarray,
                         target: int) -> tuple[np.ndarray, np.ndarray]:
    """Returns the camera frames [T, H, W, 3] uint8 and lidar scans [T, num_beams] float32 that the env
    observes at an episode's poses [T, 3] (x, y, theta), step k with the cues as shown at step k with
    ``target`` active; the lidar without noise."""
    world = World(room, robot)
    try:
        camera, lidar = [], []
        for step, (x, y, theta) in enumerate(np.asarray(poses, np.float64)):
            world.reset_robot(Pose(float(x), float(y), float(theta)))
            world.show_cues(target, step)
            camera.append(world.read_camera())
            lidar.append(world.read_lidar())
    finally:
        world.close()
    return np.asarray(camera), np.asarray(lidar)
