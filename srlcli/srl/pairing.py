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
        end = episode_end.astype(bool)  # a copy
        end[-1] = True  # whatever the flag says, the memory holds no o_{t+1} for its last sample
        variation = np.zeros_like(reward)
        variation[:-1] = reward[1:] - reward[:-1]
        variation[end] = 0.0
        return cls(action.astype(np.float32), reward, variation, np.flatnonzero(~end))


def _circular(values: np.ndarray, split: int) -> np.ndarray:
    """Returns ``values`` with its first ``split`` entries appended again, so every
    window of ``split`` consecutive entries from any start is one row of a sliding-window view."""
    return np.concatenate([values, values[:split]])


def find_partners(memory: PairMemory, anchors: np.ndarray, condition: str, rng: np.random.Generator,
                  eps: float = 0.01, kappa: float = 0.01, mu: float = 0.1,
                  split_size: int = 1000) -> tuple[np.ndarray, np.ndarray]:
    """Returns (partners [B], found [B] bool) for ``anchors`` [B] under ``condition``.

    Anchors without a partner anywhere in the memory get a random one and found = False; the
    conditional priors recompute their condition and leave such pairs out of the expectation.
    """
    if condition not in CONDITIONS:
        raise ValueError(f"unknown pair condition '{condition}'; known: {', '.join(CONDITIONS)}")
    cands = memory.candidates
    m = len(cands)
    partners = cands[rng.integers(m, size=len(anchors))]
    if condition == "none":
        return partners, np.ones(len(anchors), dtype=bool)
    split = min(split_size, m)
    # Per-candidate columns, extended circularly: the window of a start is a contiguous row copy.
    windows = {"index": _circular(cands, split)}
    mine: dict[str, np.ndarray] = {}
    if condition in ("action", "action_reward"):
        for axis, name in enumerate(("v", "w")):
            windows[name] = _circular(memory.action[cands, axis], split)
            mine[name] = memory.action[anchors, axis]
    if condition == "action_reward":
        windows["r"], mine["r"] = _circular(memory.reward[cands], split), memory.reward[anchors]
    if condition == "reward_variation":
        windows["dr"] = _circular(memory.reward_variation[cands], split)
        mine["dr"] = memory.reward_variation[anchors]
    views = {k: np.lib.stride_tricks.sliding_window_view(v, split) for k, v in windows.items()}

    found = np.zeros(len(anchors), dtype=bool)
    offsets = rng.integers(m, size=len(anchors))
    for k in range(-(-m // split)):
        todo = np.flatnonzero(~found)
        if len(todo) == 0:
            break
        start = (offsets[todo] + k * split) % m
        row = {name: view[start] for name, view in views.items()}  # [T, split] each
        col = {name: value[todo, None] for name, value in mine.items()}
        if condition == "reward_variation":
            ok = np.abs(row["dr"] - col["dr"]) < kappa
        else:
            ok = (row["v"] - col["v"]) ** 2 + (row["w"] - col["w"]) ** 2 < eps * eps
            if condition == "action_reward":
                ok &= np.abs(row["r"] - col["r"]) > mu
        ok &= row["index"] != anchors[todo, None]
        hit = ok.any(axis=1)
        # A uniformly random satisfying sample per row: the largest random key among the valid ones.
        pick = np.argmax(np.where(ok, rng.random(ok.shape, dtype=np.float32), np.float32(-1.0)), axis=1)
        rows = np.flatnonzero(hit)
        partners[todo[rows]] = row["index"][rows, pick[rows]]
        found[todo[rows]] = True
    return partners, found


def find_action_partners(memory: PairMemory, anchors: np.ndarray, rng: np.random.Generator, eps: float = 0.01,
                         mu: float = 0.1, split_size: int = 1000) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Algorithm 3 for set 1: returns (c1 [B], c2 [B], found [B]) from the first split (scanning from a random
    start per anchor) whose C2 = {||a - a_i|| < eps, |r - r_i| > mu} is not empty.

    c2 is uniform over C2 and c1 uniform over C1 = {||a - a_i|| < eps}, as in the thesis. Since C2 lies inside
    C1, c1 is coupled to c2: c1 = c2 with probability |C2| / |C1|, else uniform over C1 minus C2. Each
    marginal is unchanged, and the encoder sees one observation where the thesis would encode two.
    """
    cands = memory.candidates
    m = len(cands)
    c1 = cands[rng.integers(m, size=len(anchors))]
    c2 = c1.copy()
    found = np.zeros(len(anchors), dtype=bool)
    split = min(split_size, m)
    windows = {"index": _circular(cands, split), "v": _circular(memory.action[cands, 0], split),
               "w": _circular(memory.action[cands, 1], split), "r": _circular(memory.reward[cands], split)}
    views = {k: np.lib.stride_tricks.sliding_window_view(v, split) for k, v in windows.items()}
    mine = {"v": memory.action[anchors, 0], "w": memory.action[anchors, 1], "r": memory.reward[anchors]}
    offsets = rng.integers(m, size=len(anchors))
    for k in range(-(-m // split)):
        todo = np.flatnonzero(~found)
        if len(todo) == 0:
            break
        start = (offsets[todo] + k * split) % m
        row = {name: view[start] for name, view in views.items()}
        col = {name: value[todo, None] for name, value in mine.items()}
        in_c1 = (row["v"] - col["v"]) ** 2 + (row["w"] - col["w"]) ** 2 < eps * eps
        in_c1 &= row["index"] != anchors[todo, None]
        in_c2 = in_c1 & (np.abs(row["r"] - col["r"]) > mu)
        rows = np.flatnonzero(in_c2.any(axis=1))
        if len(rows) == 0:
            continue
        in_c1, in_c2, index = in_c1[rows], in_c2[rows], row["index"][rows]
        keys = rng.random(in_c1.shape, dtype=np.float32)  # disjoint sets: their maxima are independent picks
        pick2 = np.argmax(np.where(in_c2, keys, np.float32(-1.0)), axis=1)
        only_c1 = in_c1 & ~in_c2
        pick1 = np.argmax(np.where(only_c1, keys, np.float32(-1.0)), axis=1)
        share = rng.random(len(rows)) * in_c1.sum(axis=1) < in_c2.sum(axis=1)
        pick1 = np.where(share | ~only_c1.any(axis=1), pick2, pick1)
        hit = todo[rows]
        c2[hit] = index[np.arange(len(rows)), pick2]
        c1[hit] = index[np.arange(len(rows)), pick1]
        found[hit] = True
    return c1, c2, found
