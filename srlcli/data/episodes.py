"""Where samples sit in their episodes, from a dataset's or a log's episode ends: shared by SRL training
(srlcli/srl) and the analysis of its states (srlcli/analysis)."""

from __future__ import annotations

import numpy as np


def steps_in_episode(episode_end: np.ndarray) -> np.ndarray:
    """Returns for every sample how many samples of its episode come before it (0 at an episode's start)."""
    end = np.asarray(episode_end, bool)
    n = len(end)
    starts = np.zeros(n, bool)
    if n:
        starts[0] = True
        starts[1:] = end[:-1]
    start_index = np.maximum.accumulate(np.where(starts, np.arange(n), 0))
    return np.arange(n) - start_index
