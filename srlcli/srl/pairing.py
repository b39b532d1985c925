"""Partners for the priors' pairs (thesis 4.2.2, algorithms 3 and 4), vectorised over the batch.

For each sample of a batch one partner is searched in the SRL memory: the memory is scanned in splits
(about 1000 samples) starting at a random place per sample; in the first split holding samples that
satisfy the condition, one of them is picked at random. Continuous priors have no condition: their
partner is a random sample (the thesis's "2x batch split in two").

Samples that end an episode have no o_{t+1}: they are never anchors nor partners.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# Condition name -> what a partner t2 of anchor t1 must satisfy.
CONDITIONS = {
    "none": "any sample",
    "action": "||a_t1 - a_t2|| < eps (eqs. 3.8, 3.10)",
    "action_reward": "||a_t1 - a_t2|| < eps and |r_t1+1 - r_t2+1| > mu (eq. 3.9)",
    "reward_variation": "|Delta r_t1 - Delta r_t2| < kappa (eqs. 3.5, 3.6)",
}


@dataclass
class PairMemory:
    """What pair conditions look at, for every sample of a dataset."""

    action: np.ndarray  # [N, 2]
    reward: np.ndarray  # [N] r_{t+1}
    reward_variation: np.ndarray  # [N] Delta r of each sample, 0 where undefined (episode ends)
    candidates: np.ndarray  # [M] indices with an o_{t+1}: the possible anchors and partners

    @classmethod
    def from_arrays(cls, action: np.ndarray, reward: np.ndarray, episode_end: np.ndarray) -> PairMemory:
        """Builds the memory. As in algorithm 4, the reward variation of sample t is reward[t+1] - reward[t]
        (stored rewards are r_{t+1}), defined wherever sample t does not end its episode."""
        reward = reward.astype(np.float32)
        end = episode_end.astype(bool)
        variation = np.zeros_like(reward)
        variation[:-1] = reward[1:] - reward[:-1]
        variation[end] = 0.0
        return cls(action.astype(np.float32), reward, variation, np.flatnonzero(~end))


def _satisfied(memory: PairMemory, anchors: np.ndarray, window: np.ndarray, condition: str, eps: float,
               kappa: float, mu: float) -> np.ndarray:
    """Returns [B, S] bool: does window[b, j] satisfy ``condition`` as partner of anchors[b]?"""
    if condition in ("action", "action_reward"):
        diff = memory.action[window] - memory.action[anchors][:, None, :]
        ok = (diff * diff).sum(axis=-1) < eps * eps
        if condition == "action_reward":
            ok &= np.abs(memory.reward[window] - memory.reward[anchors][:, None]) > mu
    elif condition == "reward_variation":
        ok = np.abs(memory.reward_variation[window] - memory.reward_variation[anchors][:, None]) < kappa
    else:
        raise ValueError(f"unknown pair condition '{condition}'; known: {', '.join(CONDITIONS)}")
    return ok & (window != anchors[:, None])


def find_partners(memory: PairMemory, anchors: np.ndarray, condition: str, rng: np.random.Generator,
                  eps: float = 0.01, kappa: float = 0.01, mu: float = 0.1,
                  split_size: int = 1000) -> tuple[np.ndarray, np.ndarray]:
    """Returns (partners [B], found [B] bool) for ``anchors`` [B] under ``condition``.

    Anchors without a partner anywhere in the memory get a random one and found = False; the
    conditional priors recompute their condition and leave such pairs out of the expectation.
    """
    cands = memory.candidates
    partners = cands[rng.integers(len(cands), size=len(anchors))]
    if condition == "none":
        return partners, np.ones(len(anchors), dtype=bool)
    found = np.zeros(len(anchors), dtype=bool)
    split = min(split_size, len(cands))
    offsets = rng.integers(len(cands), size=len(anchors))
    for k in range(-(-len(cands) // split)):
        todo = np.flatnonzero(~found)
        if len(todo) == 0:
            break
        window = cands[(offsets[todo, None] + k * split + np.arange(split)) % len(cands)]
        ok = _satisfied(memory, anchors[todo], window, condition, eps, kappa, mu)
        hit = ok.any(axis=1)
        # A uniformly random satisfying sample per row: the largest random key among the valid ones.
        pick = np.argmax(np.where(ok, rng.random(ok.shape), -1.0), axis=1)
        rows = np.flatnonzero(hit)
        partners[todo[rows]] = window[rows, pick[rows]]
        found[todo[rows]] = True
    return partners, found
