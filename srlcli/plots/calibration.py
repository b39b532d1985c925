"""Figures of `srl calibrate`: episode length and outcome per episode, one panel per seed."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
from matplotlib.figure import Figure

from srlcli.plots import save_figure
from srlcli.plots.rewards import OUTCOME_COLORS


def episode_lengths(runs: dict[int, pd.DataFrame], verdicts: dict[int, str], title: str, path: Path) -> None:
    """Per seed: each episode's length, coloured by its outcome, with the seed's verdict (a run learning to
    crash shows collisions getting ever shorter)."""
    if not runs:
        raise ValueError("nothing to plot: no runs")
    fig = Figure(figsize=(4.2 * len(runs), 3.8))
    axes = fig.subplots(1, len(runs), squeeze=False, sharey=True)[0]
    for ax, (seed, episodes) in zip(axes, runs.items(), strict=True):
        for outcome, color in OUTCOME_COLORS.items():
            rows = episodes[episodes["outcome"] == outcome]
            ax.scatter(rows["episode"], rows["steps"], s=7, color=color, label=f"{outcome} ({len(rows)})")
        ax.plot(episodes["episode"], episodes["steps"].rolling(10, min_periods=1).mean(), color="black", lw=1.2,
                label="10-episode mean")
        ax.set_title(f"seed {seed}: {verdicts[seed]}", fontsize=10)
        ax.set_xlabel("episode")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    axes[0].set_ylabel("episode length (steps)")
    fig.suptitle(title)
    save_figure(fig, path)
