"""Several learned representations of one room side by side (5.3: figs. 5.18, 5.19, 5.21, 5.22, 5.24)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.colors import Normalize
from matplotlib.figure import Figure
from sklearn.decomposition import PCA

from srlcli.plots import save_figure
from srlcli.plots.figures import tsne_embedding


def _panels(n: int, title: str) -> tuple[Figure, list]:
    fig = Figure(figsize=(5.5 * n + 1.0, 5.4))
    axes = fig.subplots(1, n, squeeze=False)[0]
    fig.subplots_adjust(top=0.84)  # room for the title above the two-line panel titles
    fig.suptitle(title)
    return fig, list(axes)


def _finish(fig: Figure, axes: list, points, path: Path) -> None:
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.colorbar(points, ax=axes, label="reward", shrink=0.85)
    save_figure(fig, path)


def side_by_side_pca(sets: dict[str, tuple[np.ndarray, np.ndarray]], title: str, path: Path,
                     mask: dict[str, np.ndarray] | None = None) -> None:
    """Writes one panel per labelled (states, reward): the first two principal components coloured by reward,
    on one colour scale. With ``mask`` (label -> bool), the PCA is fitted on and shows that subset only (the
    near-wall samples of fig. 5.21), over the other samples in grey."""
    rewards = np.concatenate([r for _, r in sets.values()])
    norm = Normalize(float(rewards.min()), float(rewards.max()))
    fig, axes = _panels(len(sets), title)
    points = None
    for ax, (label, (states, reward)) in zip(axes, sets.items(), strict=True):
        keep = np.ones(len(states), bool) if mask is None else np.asarray(mask[label], bool)
        pca = PCA(n_components=2).fit(states[keep].astype(np.float64))
        pcs, ratios = pca.transform(states.astype(np.float64)), pca.explained_variance_ratio_
        if mask is not None:
            ax.scatter(pcs[~keep, 0], pcs[~keep, 1], s=3, color="lightgrey", zorder=1)
        points = ax.scatter(pcs[keep, 0], pcs[keep, 1], c=reward[keep], norm=norm, s=4, cmap="viridis", alpha=0.8,
                            zorder=2)
        ax.set_xlabel(f"PC1 ({ratios[0]:.0%})")
        ax.set_ylabel(f"PC2 ({ratios[1]:.0%})")
        ax.set_title(f"{label}\n{int(keep.sum())} samples", fontsize=10)
    _finish(fig, axes, points, path)


def side_by_side_tsne(sets: dict[str, tuple[np.ndarray, np.ndarray]], title: str, path: Path,
                      samples: int = 3000, seed: int = 0) -> None:
    """Writes one t-SNE panel per labelled (states, reward), each of the same random subsample size."""
    rewards = np.concatenate([r for _, r in sets.values()])
    norm = Normalize(float(rewards.min()), float(rewards.max()))
    fig, axes = _panels(len(sets), title)
    points = None
    for ax, (label, (states, reward)) in zip(axes, sets.items(), strict=True):
        picks, embedding = tsne_embedding(states, samples, seed)
        points = ax.scatter(embedding[:, 0], embedding[:, 1], c=reward[picks], norm=norm, s=4, cmap="viridis",
                            alpha=0.8)
        ax.set_xlabel("t-SNE 1 [a.u.]")
        ax.set_ylabel("t-SNE 2 [a.u.]")
        ax.set_title(f"{label}\n{len(picks)} of {len(states)} states", fontsize=10)
    _finish(fig, axes, points, path)


def rewards_and_hits(runs: dict[str, pd.DataFrame], title: str, path: Path, window: int = 10) -> None:
    """Writes the episode reward (``window``-episode moving average, fig. 5.22/5.24a) and the cumulative target
    hits (fig. 5.24b) of each labelled RL run."""
    fig = Figure(figsize=(13.0, 4.5))
    ax_reward, ax_hits = fig.subplots(1, 2)
    for label, episodes in runs.items():
        reward = episodes["reward"].rolling(window, min_periods=1).mean()
        hits = (episodes["outcome"] == "target").cumsum()
        last = (episodes["outcome"].tail(100) == "target").sum()
        ax_reward.plot(episodes["episode"], reward, lw=1.8, label=label)
        ax_hits.plot(episodes["episode"], hits, lw=1.8, label=f"{label} ({last} in the last 100)")
    ax_reward.set_ylabel(f"episode reward ({window}-episode moving average)")
    ax_hits.set_ylabel("target hits so far")
    for ax in (ax_reward, ax_hits):
        ax.set_xlabel("episode")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(title)
    save_figure(fig, path)
