"""Figures of `srl report`: target hits per room and state source over seeds, reward curves with bands."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from srlcli.plots import save_figure


def hits_figure(rows: pd.DataFrame, solved_hits: int, confidence: float, path: Path) -> None:
    """One panel per room and target: each state source's IQM of target hits in the last 100 episodes with its
    interval, every seed as a dot, the thesis's number as a star and the solved bar as a dashed line."""
    rows = rows[rows["seeds"] > 0]
    rooms = list(dict.fromkeys(zip(rows["env"], rows["target"], strict=True)))
    if not rooms:
        raise ValueError("nothing to plot: no finished runs")
    fig = Figure(figsize=(max(4.5, 3.2 * len(rooms)), 4.8))
    axes = fig.subplots(1, len(rooms), squeeze=False, sharey=True)[0]
    for ax, (env, target) in zip(axes, rooms, strict=True):
        g = rows[(rows["env"] == env) & (rows["target"] == target)].reset_index(drop=True)
        x = np.arange(len(g))
        err = np.stack([g["hits_iqm"] - g["ci_low"], g["ci_high"] - g["hits_iqm"]])
        ax.errorbar(x, g["hits_iqm"], yerr=err, fmt="o", ms=7, capsize=5, lw=2, color="C0",
                    label=f"IQM, {confidence:.0%} interval")
        for i, seeds in enumerate(g["hits"]):
            values = [float(v) for v in str(seeds).split()]
            ax.scatter(np.full(len(values), i + 0.18), values, s=12, color="0.45", zorder=3,
                       label="one seed" if i == 0 else None)
        known = g["thesis_hits"].notna()
        if known.any():
            ax.scatter(x[known], g.loc[known, "thesis_hits"], marker="*", s=140, color="C3", zorder=4,
                       label="thesis")
        ax.axhline(solved_hits, ls="--", color="0.5", lw=1)
        ax.set_xticks(x, [f"{s}\n({n} seeds)" for s, n in zip(g["source"], g["seeds"], strict=True)],
                      fontsize=7, rotation=30, ha="right")
        ax.set_title(f"{env}, target {target}", fontsize=10)
        ax.set_ylim(-3, 103)
        ax.set_xlim(-0.6, len(g) - 0.4)
        ax.grid(alpha=0.3, axis="y")
    axes[0].set_ylabel("target hits in the last 100 episodes")
    axes[0].legend(fontsize=7, loc="lower left")
    fig.suptitle(f"Target hits over seeds (dashed: {solved_hits}, counted as solved)")
    save_figure(fig, path)


def reward_bands(curves: dict[str, tuple[np.ndarray, np.ndarray, np.ndarray, int]], window: int,
                 confidence: float, title: str, path: Path) -> None:
    """Per state source, the mean over seeds of the ``window``-episode moving average of the episode reward
    and its bootstrap band: curves maps label -> (mean, low, high, seeds)."""
    if not curves:
        raise ValueError("nothing to plot: no reward curves")
    fig = Figure(figsize=(8.0, 4.5))
    ax = fig.add_subplot()
    for label, (mean, low, high, seeds) in curves.items():
        episodes = np.arange(1, len(mean) + 1)
        (line,) = ax.plot(episodes, mean, lw=2, label=f"{label} ({seeds} seed{'s' if seeds != 1 else ''})")
        ax.fill_between(episodes, low, high, color=line.get_color(), alpha=0.2, linewidth=0)
    ax.set_xlabel("episode")
    ax.set_ylabel(f"episode reward ({window}-episode moving average)")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.suptitle(f"{title}: mean over seeds, {confidence:.0%} bootstrap band")
    save_figure(fig, path)
