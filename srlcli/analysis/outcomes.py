"""Metrics of an RL run from its episode table (episodes.csv): target hits and rewards over the last episodes,
when the run was solved, and whether it learned to crash (thesis 4.3, 5).

Pure functions on tables, apart from analysis/metrics.py so that a stage that reads only these (train-rl and
report) does not load scikit-learn.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

from srlcli.schema import OUTCOMES as STEP_OUTCOMES

OUTCOMES = STEP_OUTCOMES[1:]  # how an episode ends: all but "running"


def rl_metrics(episodes: pd.DataFrame, last: int = 100, window: int = 10, rate: float = 0.9,
               crash_baseline_steps: float | None = None) -> dict[str, Any]:
    """Target hits and mean rewards over the ``last`` episodes (and the mean reward of the last ``window``, the
    gym tasks' measure), outcome counts, and ``solved_after``: the first episode after which the
    ``window``-episode hit rate stays at or above ``rate`` to the end (None if it never does)."""
    tail = episodes.tail(last)
    hit = (episodes["outcome"] == "target").to_numpy(float)
    solved_after = None
    if len(hit) >= window:
        rates = np.convolve(hit, np.ones(window) / window, mode="valid")  # rates[i]: episodes i+1..i+window
        below = np.flatnonzero(rates < rate - 1e-12)
        first_good = 0 if len(below) == 0 else int(below[-1]) + 1
        if first_good < len(rates):
            solved_after = int(episodes["episode"].iloc[first_good + window - 1])
    counts = episodes["outcome"].value_counts()
    return {"episodes": int(len(episodes)), "last": int(len(tail)),
            "hits_last": int((tail["outcome"] == "target").sum()),
            "mean_reward_last": float(tail["reward"].mean()),
            "mean_reward_last10": float(episodes.tail(window)["reward"].mean()),
            "mean_terminal_reward_last": float(tail["terminal_reward"].mean()),
            "solved_after_episode": solved_after,
            # wrong_target only where a room has it
            "outcomes": {o: int(counts.get(o, 0)) for o in OUTCOMES if o != "wrong_target" or o in counts},
            "crash_optimum": crash_optimum(episodes, baseline_steps=crash_baseline_steps)}


CRASH_WINDOW, CRASH_SHARE, CRASH_LENGTH = 50, 0.8, 0.5


def crash_optimum(episodes: pd.DataFrame, window: int = CRASH_WINDOW, share: float = CRASH_SHARE,
                  length: float = CRASH_LENGTH, baseline_steps: float | None = None) -> dict[str, Any]:
    """Whether DDPG learned to crash: in the last ``window`` episodes at least ``share`` end in a collision
    and they last at most ``length`` times as long as the first ``window`` (eq. 4.3 makes an early collision,
    -r_t, cheaper than a long search, so a room whose target is far along a path invites it). A run shorter
    than two windows uses half its episodes for each.

    ``baseline_steps`` replaces the first episodes' length where those did not start at the room's start (a
    start curriculum's first episodes begin next to the target, so they are short by design): the steps the
    shortest path from the room's start takes at full speed (``rl.curriculum.shortest_drive_steps``), which a
    crash at most half as long cuts short of any way to the target. Returns the verdict and the numbers behind
    it: ``baseline`` names which of the two it compared with."""
    n = min(window, len(episodes) // 2)
    if n < 1:
        return {"detected": False, "window": 0, "collisions_last": 0, "mean_steps_first": None,
                "mean_steps_last": None, "baseline": None, "baseline_steps": None}
    first, last = episodes.head(n), episodes.tail(n)
    collisions = int((last["outcome"] == "collision").sum())
    steps_first, steps_last = float(first["steps"].mean()), float(last["steps"].mean())
    baseline = "shortest path" if baseline_steps is not None else "first episodes"
    reference = float(baseline_steps) if baseline_steps is not None else steps_first
    detected = collisions >= share * n and steps_last <= length * reference
    return {"detected": bool(detected), "window": int(n), "collisions_last": collisions,
            "mean_steps_first": steps_first, "mean_steps_last": steps_last, "baseline": baseline,
            "baseline_steps": reference}


def crash_warning(c: dict[str, Any]) -> str:
    """One line naming a detected crash optimum (empty when there is none)."""
    if not c["detected"]:
        return ""
    against = (f"the shortest path from the start takes {c['baseline_steps']:.0f}"
               if c.get("baseline") == "shortest path" else f"the first {c['window']}: {c['mean_steps_first']:.0f}")
    return (f"the policy learned to crash: {c['collisions_last']} of the last {c['window']} episodes ended in a "
            f"collision after {c['mean_steps_last']:.0f} steps on average ({against}); with eq. 4.3's reward an "
            "early collision is cheaper than a long search: try other seeds, or a room whose target is nearer "
            "along the path")
