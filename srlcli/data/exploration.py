"""Random exploration with OU noise (eq. 4.1): fills an SRL memory of a fixed number of transitions."""

from __future__ import annotations

from collections.abc import Callable

import gymnasium as gym
import numpy as np

from srlcli.data.dataset import FIELDS
from srlcli.noise import OrnsteinUhlenbeckNoise
from srlcli.schema import OUTCOMES


def ou_action(x: np.ndarray, low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """Returns the action for OU sample x in normalised units: clip(x, -1, 1) mapped linearly onto [low, high]."""
    return low + 0.5 * (np.clip(x, -1.0, 1.0) + 1.0) * (high - low)


# A policy: (observation, info, noise sample) -> action; and a hook called at each episode's start.
Policy = Callable[[dict, dict, np.ndarray], np.ndarray]


def explore(env: gym.Env, samples: int, noise: OrnsteinUhlenbeckNoise, seed: int,
            on_step: Callable[[int, int], None] | None = None, policy: Policy | None = None,
            on_episode: Callable[[int], None] | None = None) -> dict[str, np.ndarray]:
    """Returns ``samples`` transitions gathered by OU random exploration, as the arrays of ``FIELDS``.

    Sample t holds o_t, a_t, r_{t+1} and d (the last sample of an episode). The noise restarts with every
    episode. If the memory fills up mid-episode, that episode's last stored sample gets d = 1 and
    outcome "running". With a ``policy`` the action is ``policy(o_t, info_t, noise sample)`` instead of the
    noise mapped onto the limits; ``on_episode(i)`` runs before episode i (to set a noise schedule, say).
    """
    obs_space = env.observation_space
    obs, info = env.reset(seed=seed)
    # a gym task has no lidar (0 beams); its ground truth "pose" is the task's own state, its target empty
    lidar = obs_space["lidar"].shape if "lidar" in obs_space.spaces else (0,)
    out = {name: np.zeros((samples, *shape), dtype=FIELDS[name][0]) for name, shape in {
        "camera": obs_space["camera"].shape, "lidar": lidar, "action": env.action_space.shape, "reward": (),
        "episode_end": (), "terminal": (), "outcome": (), "pose": np.shape(info["pose"]),
        "target": np.shape(info["target"]), "episode": (),
    }.items()}
    low, high = env.action_space.low.astype(np.float64), env.action_space.high.astype(np.float64)
    noise.reset()
    episode = 0
    if on_episode is not None:
        on_episode(episode)
    for t in range(samples):
        action = ou_action(noise(), low, high) if policy is None else policy(obs, info, noise())
        next_obs, reward, terminated, truncated, next_info = env.step(action)
        out["camera"][t] = obs["camera"]
        if lidar[0]:
            out["lidar"][t] = obs["lidar"]
        out["action"][t] = action
        out["reward"][t] = reward
        out["pose"][t] = info["pose"]
        out["target"][t] = info["target"]
        out["episode"][t] = episode
        done = terminated or truncated
        out["episode_end"][t] = done or t == samples - 1
        out["terminal"][t] = terminated
        out["outcome"][t] = OUTCOMES.index(next_info["outcome"])
        if done:
            episode += 1
            obs, info = env.reset()
            noise.reset()
            if on_episode is not None:
                on_episode(episode)
        else:
            obs, info = next_obs, next_info
        if on_step is not None:
            on_step(t + 1, episode)
    return out
