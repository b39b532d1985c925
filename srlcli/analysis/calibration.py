"""Whether DDPG on the ground-truth state solves a room, and if not, how it fails (srl calibrate).

A room is data, and a room nobody calibrated can defeat DDPG with the thesis's reward (eq. 4.3) in ways that
say nothing about state representations. Each seed's run gets one verdict from its episodes:

- ``solved``: at least ``solved_hits`` target hits in the last 100 episodes, or, where the run played
  evaluation episodes, the deterministic policy's success after the last training episode at least
  ``solved_hits`` / 100 (a start curriculum's training episodes begin near the target: the evaluation does not);
- ``learning to crash``: the crash optimum (``crash_optimum``: the last 50 episodes mostly collisions, and
  at most half as long as the first 50, or under a start curriculum as the shortest drive from the start);
- ``timing out``: at least half of the last 50 episodes end in a time-out (the target is seldom found);
- ``still improving``: the last 50 episodes hit the target at least 10 times more than the 50 before them, or,
  with evaluations along the run, the last evaluation's success is at least 0.2 above the one before it;
- ``unreliable``: the way is learned (at least half the last 100 episodes hit) but not held;
- ``not learned``: none of these.

The room's verdict is judged over seeds as a method is: solved when the interquartile mean of the seeds' scores
(hits in the last 100, or the last evaluation's success in percent, whichever is higher) is at least
``solved_hits``; otherwise the failure most seeds show.
"""

from __future__ import annotations

from collections import Counter
from typing import Any

import numpy as np
import pandas as pd

from srlcli.analysis.outcomes import crash_optimum
from srlcli.analysis.statistics import Estimate, iqm_interval

VERDICTS = ("solved", "learning to crash", "timing out", "still improving", "unreliable", "not learned")
# What fixed comparable rooms (the room YAMLs record each case), per failing verdict.
SUGGESTIONS = {
    "learning to crash": "an early collision costs less than the search: try a gated reverse start curriculum on "
                         "the path distance over more episodes (rl.episodes=2000 rl.start_curriculum=1000 "
                         "rl.curriculum_gate=0.8 rl.reward.distance=path), or resize the room as the shipped "
                         "l_shape was (wider, shorter arms, a larger target, start and target off the centre lines)",
    "timing out": "the target is seldom found: a gated reverse start curriculum (rl.episodes=2000 "
                  "rl.start_curriculum=1000 rl.curriculum_gate=0.8 rl.reward.distance=path), a larger "
                  "env.target_radius_m or rl.reward.shaping=1",
    "still improving": "still learning at the end: more episodes (rl.episodes), the noise schedule with them",
    "unreliable": "the way is learned but not held: other seeds, more episodes, or rl.reward.shaping=1",
    "not learned": "neither crashing nor timing out: check that the start and target are reachable; try "
                   "rl.reward.shaping=1 or other seeds",
}


def seed_verdict(episodes: pd.DataFrame, solved_hits: int = 90, crash_baseline_steps: float | None = None,
                 evaluation: pd.DataFrame | None = None) -> dict[str, Any]:
    """The verdict of one run and the numbers behind it; ``crash_baseline_steps``: the crash check's baseline
    under a start curriculum (``crash_optimum``'s ``baseline_steps``); ``evaluation``: the run's evaluation.csv,
    if it played evaluation episodes."""
    last100, last50, before = episodes.tail(100), episodes.tail(50), episodes.iloc[-100:-50]
    hits = int((last100["outcome"] == "target").sum())
    crash = crash_optimum(episodes, baseline_steps=crash_baseline_steps)
    timeouts = float((last50["outcome"] == "timeout").mean()) if len(last50) else 0.0
    trend = int((last50["outcome"] == "target").sum()) - int((before["outcome"] == "target").sum())
    success = float(evaluation["success"].iloc[-1]) if evaluation is not None and len(evaluation) else None
    rising = (evaluation is not None and len(evaluation) >= 2
              and float(evaluation["success"].iloc[-1] - evaluation["success"].iloc[-2]) >= 0.2)
    if hits >= solved_hits or (success is not None and success >= solved_hits / 100):
        verdict = "solved"
    elif crash["detected"]:
        verdict = "learning to crash"
    elif timeouts >= 0.5:
        verdict = "timing out"
    elif trend >= 10 or rising:
        verdict = "still improving"
    elif hits >= 50:
        verdict = "unreliable"
    else:
        verdict = "not learned"
    counts = episodes["outcome"].value_counts()
    return {"verdict": verdict, "hits_last100": hits, "eval_success": success, "episodes": int(len(episodes)),
            "collisions": int(counts.get("collision", 0)), "timeouts": int(counts.get("timeout", 0)),
            "targets": int(counts.get("target", 0)), "timeout_share_last50": timeouts, "hit_trend_last50": trend,
            "mean_steps_first50": crash["mean_steps_first"], "mean_steps_last50": crash["mean_steps_last"],
            "crash_baseline": crash["baseline"], "crash_baseline_steps": crash["baseline_steps"]}


def seed_score(result: dict[str, Any]) -> float:
    """A seed's score out of 100 for the room's verdict: its hits in the last 100 training episodes or its last
    evaluation's success in percent, whichever is higher (either one is how ``seed_verdict`` calls it solved)."""
    success = result.get("eval_success")
    return float(max(result["hits_last100"], 100 * success if success is not None else 0))


def overall_verdict(verdicts: list[str], scores: list[float], solved_hits: int = 90) -> tuple[str, Estimate]:
    """The room's verdict over seeds and the IQM of their scores (``seed_score``) with its 95% bootstrap interval:
    solved when that IQM is at least ``solved_hits``, as the statistics over seeds judge a method, not when every
    seed is; otherwise the most common failure among the seeds not solved (ties: the order of VERDICTS)."""
    if not verdicts or len(verdicts) != len(scores):
        raise ValueError(f"need a verdict and a score per seed, got {len(verdicts)} and {len(scores)}")
    estimate = iqm_interval(np.asarray(scores, dtype=np.float64))
    if estimate.point >= solved_hits:
        return "solved", estimate
    failures = Counter(v for v in verdicts if v != "solved")
    overall = max(failures, key=lambda v: (failures[v], -VERDICTS.index(v))) if failures else "unreliable"
    return overall, estimate
