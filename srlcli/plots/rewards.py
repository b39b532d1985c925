"""Training curves of an RL run: episode reward with its 10-episode moving average, terminal reward (5.1)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from srlcli.plots import save_figure

OUTCOME_COLORS = {"target": "tab:green", "collision": "tab:red", "timeout": "tab:gray", "wrong_target": "tab:orange"}


def episode_rewards(episodes: pd.DataFrame, title: str, path: Path, window: int = 10) -> None:
    """Writes a PNG: cumulative reward per episode with its moving average (fig. 5.1a) and the terminal
    reward per episode coloured by outcome (fig. 5.1b)."""
    fig = Figure(figsize=(10, 4))
    ax_reward, ax_terminal = fig.subplots(1, 2)
    ax_reward.plot(episodes["episode"], episodes["reward"], lw=0.8, alpha=0.6, label="episode")
    ax_reward.plot(episodes["episode"], episodes["reward"].rolling(window, min_periods=1).mean(), lw=2,
                   label=f"{window}-episode moving average")
    ax_reward.set_ylabel("cumulative reward")
    ax_reward.legend(fontsize=8)
    for outcome, color in OUTCOME_COLORS.items():
        rows = episodes[episodes["outcome"] == outcome]
        ax_terminal.scatter(rows["episode"], rows["terminal_reward"], s=8, color=color,
                            label=f"{outcome} ({len(rows)})")
    ax_terminal.set_ylabel("terminal reward")
    ax_terminal.legend(fontsize=8)
    for ax in (ax_reward, ax_terminal):
        ax.set_xlabel("episode")
        ax.grid(alpha=0.3)
    fig.suptitle(title)
    save_figure(fig, path)


def neighbour_reward_difference(differences: dict[str, np.ndarray], title: str, path: Path) -> None:
    """Writes a PNG histogram of |r_i - r_j| between state-space neighbours, one curve per sample set (all,
    near wall): a smooth representation keeps neighbours' rewards close (thesis 5.20)."""
    fig = Figure(figsize=(6, 4))
    ax = fig.subplots()
    top = max(float(np.quantile(d, 0.99)) for d in differences.values() if len(d)) or 1.0
    bins = np.linspace(0, top, 40)
    for name, d in differences.items():
        ax.hist(d, bins=bins, histtype="step", density=True, lw=1.5, label=f"{name} (mean {d.mean():.3f})")
    ax.set_xlabel("|reward difference| to a state-space neighbour (k = 5)")
    ax.set_ylabel("density")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.suptitle(title)
    save_figure(fig, path)
