"""Partners for the priors' pairs (thesis 4.2.2, algorithms 3 and 4), vectorised over the batch.

For each sample of a batch one partner is searched in the SRL memory: the memory is scanned in splits
(about 1000 samples) starting at a random place per sample; in the first split holding samples that
satisfy the condition, one of them is picked at random. Continuous priors have no condition: their
partner is a random sample (the thesis's "2x batch split in two").

Samples that end an episode have no o_{t+1}: they are never anchors nor partners. For a recurrent encoder
the first L-1 samples of every episode are left out as well: they are context only (4.2.3).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from srlcli.srl.memory import steps_in_episode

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
    candidates: np.ndarray  # [M] indices with an o_{t+1} (and the context): the possible anchors and partners

    @classmethod
    def from_arrays(cls, action: np.ndarray, reward: np.ndarray, episode_end: np.ndarray,
                    context: int = 0) -> PairMemory:
        """Builds the memory. As in algorithm 4, the reward variation of sample t is reward[t+1] - reward[t]
        (stored rewards are r_{t+1}), defined wherever sample t does not end its episode. Candidates need
        ``context`` earlier samples in their episode (L - 1 for sequences of length L)."""
        reward = reward.astype(np.float32)
        end = episode_end.astype(bool)  # a copy
        end[-1] = True  # whatever the flag says, the memory holds no o_{t+1} for its last sample
        variation = np.zeros_like(reward)
        variation[:-1] = reward[1:] - reward[:-1]
        variation[end] = 0.0
        usable = ~end & (steps_in_episode(end) >= context) if context else ~end
        return cls(action.astype(np.float32), reward, variation, np.flatnonzero(usable))


def _circular(values: np.ndarray, split: int) -> np.ndarray:
    """Returns ``values`` with its first ``split`` entries appended again, so every
    window of ``split`` consecutive entries from any start is one row of a sliding-window view."""
    return np.concatenate([values, values[:split]])


def _split_rounds(memory: PairMemory, anchors: np.ndarray, fields: tuple[str, ...], rng: np.random.Generator,
                  split_size: int, found: np.ndarray):
    """Yields one round of the scan at a time: (todo [T], row, col) for the anchors not yet ``found``.

    Each anchor starts at its own random place in the memory and moves one split on per round.
    ``row[name]`` [T, split] holds the split's values of each field ("index": the candidates themselves;
    "v", "w": action; "r": reward; "dr": reward variation), ``col[name]`` [T, 1] the anchors' own values.
    The caller marks ``found`` in place; the scan ends when it is all True or the memory is exhausted.
    """
    cands = memory.candidates
    m = len(cands)
    split = min(split_size, m)
    per_sample = {"v": memory.action[:, 0], "w": memory.action[:, 1], "r": memory.reward,
                  "dr": memory.reward_variation}
    # Per-candidate columns, extended circularly: the window of a start is a contiguous row copy.
    views = {"index": np.lib.stride_tricks.sliding_window_view(_circular(cands, split), split)}
    views |= {f: np.lib.stride_tricks.sliding_window_view(_circular(per_sample[f][cands], split), split)
              for f in fields}
    offsets = rng.integers(m, size=len(anchors))
    for k in range(-(-m // split)):
        todo = np.flatnonzero(~found)
        if len(todo) == 0:
            return
        start = (offsets[todo] + k * split) % m
        row = {name: view[start] for name, view in views.items()}
        row["valid"] = row["index"] != anchors[todo, None]  # never the anchor itself
        yield todo, row, {f: per_sample[f][anchors[todo], None] for f in fields}


def _random_pick(ok: np.ndarray, keys: np.ndarray) -> np.ndarray:
    """Returns per row the column of a uniformly random True entry of ``ok`` (the largest key among them)."""
    return np.argmax(np.where(ok, keys, np.float32(-1.0)), axis=1)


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
    partners = cands[rng.integers(len(cands), size=len(anchors))]
    found = np.zeros(len(anchors), dtype=bool)
    if condition == "none":
        return partners, ~found
    fields = {"action": ("v", "w"), "action_reward": ("v", "w", "r"), "reward_variation": ("dr",)}[condition]
    for todo, row, col in _split_rounds(memory, anchors, fields, rng, split_size, found):
        if condition == "reward_variation":
            ok = np.abs(row["dr"] - col["dr"]) < kappa
        else:
            ok = (row["v"] - col["v"]) ** 2 + (row["w"] - col["w"]) ** 2 < eps * eps
            if condition == "action_reward":
                ok &= np.abs(row["r"] - col["r"]) > mu
        ok &= row["valid"]
        rows = np.flatnonzero(ok.any(axis=1))
        pick = _random_pick(ok[rows], rng.random(ok.shape, dtype=np.float32)[rows])
        partners[todo[rows]] = row["index"][rows, pick]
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
    c1 = cands[rng.integers(len(cands), size=len(anchors))]
    c2 = c1.copy()
    found = np.zeros(len(anchors), dtype=bool)
    for todo, row, col in _split_rounds(memory, anchors, ("v", "w", "r"), rng, split_size, found):
        in_c1 = ((row["v"] - col["v"]) ** 2 + (row["w"] - col["w"]) ** 2 < eps * eps) & row["valid"]
        in_c2 = in_c1 & (np.abs(row["r"] - col["r"]) > mu)
        rows = np.flatnonzero(in_c2.any(axis=1))
        if len(rows) == 0:
            continue
        in_c1, in_c2, index = in_c1[rows], in_c2[rows], row["index"][rows]
        keys = rng.random(in_c1.shape, dtype=np.float32)  # disjoint sets: their maxima are independent picks
        pick2 = _random_pick(in_c2, keys)
        only_c1 = in_c1 & ~in_c2
        share = rng.random(len(rows)) * in_c1.sum(axis=1) < in_c2.sum(axis=1)
        pick1 = np.where(share | ~only_c1.any(axis=1), pick2, _random_pick(only_c1, keys))
        hit = todo[rows]
        c2[hit] = index[np.arange(len(rows)), pick2]
        c1[hit] = index[np.arange(len(rows)), pick1]
        found[hit] = True
    return c1, c2, found
