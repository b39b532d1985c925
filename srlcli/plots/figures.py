"""Thesis-style figures of datasets, learned states and RL runs: maps coloured by a quantity (5.2, 5.6, E.3),
projections of the states (5.7, 5.15a, 5.21, t-SNE) and seed-averaged learning curves."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.axes import Axes
from matplotlib.colors import Normalize
from matplotlib.figure import Figure

from srlcli.analysis.representation import principal_components
from srlcli.plots import save_figure
from srlcli.plots.room import draw_room
from srlcli.schema import EnvConfig, wall_extent


def _room_map(pose: np.ndarray, values: np.ndarray, room: EnvConfig, label: str, title: str, path: Path,
              cmap: str = "viridis") -> None:
    """Writes a top-down map of ``room`` with the positions pose[:, :2] coloured by ``values`` (colorbar ``label``).
    The figure takes the room's proportions (a wide room gets a low figure, not a band of white above it)."""
    (x_min, x_max), (y_min, y_max) = wall_extent(room)
    width, depth = x_max - x_min, y_max - y_min
    fig = Figure(figsize=(7.0, min(max(5.2 * depth / width + 1.3, 3.0), 9.0)))
    ax = fig.add_subplot()
    points = ax.scatter(pose[:, 0], pose[:, 1], c=values, s=4, cmap=cmap, alpha=0.7, zorder=2)
    draw_room(ax, room)
    fig.colorbar(points, ax=ax, label=label)
    ax.set_title(f"{room.description or room.name}: {len(pose)} samples", fontsize=10)
    fig.suptitle(title)
    save_figure(fig, path)


def _pc_label(i: int, ratios: np.ndarray) -> str:
    return f"PC{i + 1} ({ratios[i]:.0%})"


def positions_by_reward(pose: np.ndarray, reward: np.ndarray, room: EnvConfig, title: str, path: Path) -> None:
    """Writes a PNG of the dataset positions coloured by their reward on the room map (fig. 5.6)."""
    _room_map(pose, reward, room, "reward", title, path)


def visited_positions(pose: np.ndarray, episode: np.ndarray, room: EnvConfig, title: str, path: Path) -> None:
    """Writes a PNG of the positions visited during RL coloured by episode number, i.e. by time (fig. 5.2)."""
    order = np.argsort(episode, kind="stable")  # later episodes drawn on top
    _room_map(pose[order], episode[order], room, "episode", title, path, cmap="plasma")


def q_value_map(pose: np.ndarray, q: np.ndarray, room: EnvConfig, title: str, path: Path) -> None:
    """Writes a PNG of the positions coloured by the critic's Q-value of the action taken there (appendix E.3)."""
    _room_map(pose, q, room, "Q-value", title, path, cmap="coolwarm")


def state_projection(states: np.ndarray, reward: np.ndarray, title: str, path: Path) -> None:
    """Writes a PNG of the states on their first two (2-D) and first three (3-D) principal components, coloured
    by reward (fig. 5.7). With two-dimensional states the 3-D panel is replaced by a note."""
    if states.ndim != 2 or states.shape[1] < 2:
        raise ValueError(f"state_projection needs [N, d >= 2] states, got shape {states.shape}")
    pcs, ratios = principal_components(states.astype(np.float64), 3)
    norm = Normalize(float(reward.min()), float(reward.max()))
    fig = Figure(figsize=(12.0, 5.0))
    ax2 = fig.add_subplot(1, 2, 1)
    points = ax2.scatter(pcs[:, 0], pcs[:, 1], c=reward, norm=norm, s=4, cmap="viridis", alpha=0.7)
    ax2.set_xlabel(_pc_label(0, ratios))
    ax2.set_ylabel(_pc_label(1, ratios))
    ax2.set_title("first two principal components", fontsize=10)
    ax2.grid(alpha=0.3)
    if pcs.shape[1] >= 3:
        ax3 = fig.add_subplot(1, 2, 2, projection="3d")
        ax3.scatter(pcs[:, 0], pcs[:, 1], pcs[:, 2], c=reward, norm=norm, s=4, cmap="viridis", alpha=0.7)
        ax3.set_xlabel(_pc_label(0, ratios))
        ax3.set_ylabel(_pc_label(1, ratios))
        ax3.set_zlabel(_pc_label(2, ratios))
        ax3.set_title("first three principal components", fontsize=10)
    else:
        ax3 = fig.add_subplot(1, 2, 2)
        ax3.text(0.5, 0.5, "the states are two-dimensional:\nno third principal component", ha="center",
                 va="center", transform=ax3.transAxes)
        ax3.axis("off")
    fig.colorbar(points, ax=[ax2, ax3], label="reward", shrink=0.8)
    fig.suptitle(title)
    save_figure(fig, path)


def tsne_embedding(states: np.ndarray, samples: int = 3000, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Returns (indices of a random subsample of at most ``samples`` states, their 2-D t-SNE embedding [n, 2]).

    Deterministic for a given seed: the subsample comes from ``default_rng(seed)`` and t-SNE uses ``random_state=seed``.
    """
    n = min(samples, len(states))
    if n < 2:
        raise ValueError(f"t-SNE needs at least 2 samples, got {n}")
    from sklearn.manifold import TSNE  # scikit-learn loads for the figures that need it, not for a room's map

    picks = np.sort(np.random.default_rng(seed).choice(len(states), size=n, replace=False))
    tsne = TSNE(n_components=2, init="pca", perplexity=min(30.0, n - 1.0), random_state=seed)
    return picks, tsne.fit_transform(states[picks].astype(np.float64))


def state_tsne(states: np.ndarray, reward: np.ndarray, title: str, path: Path, samples: int = 3000,
               seed: int = 0) -> None:
    """Writes a PNG of the 2-D t-SNE embedding of a random subsample of the states, coloured by reward."""
    picks, embedding = tsne_embedding(states, samples, seed)
    fig = Figure(figsize=(7.0, 6.0))
    ax = fig.add_subplot()
    points = ax.scatter(embedding[:, 0], embedding[:, 1], c=reward[picks], s=4, cmap="viridis", alpha=0.7)
    fig.colorbar(points, ax=ax, label="reward")
    ax.set_xlabel("t-SNE 1 [a.u.]")
    ax.set_ylabel("t-SNE 2 [a.u.]")
    ax.set_title(f"t-SNE of {len(picks)} of {len(states)} states (seed {seed})", fontsize=10)
    fig.suptitle(title)
    save_figure(fig, path)


def explained_variance(ratios: np.ndarray, title: str, path: Path) -> None:
    """Writes a PNG with the explained variance ratio of each principal component and their cumulative sum
    (fig. 5.15a)."""
    components = np.arange(1, len(ratios) + 1)
    fig = Figure(figsize=(6.0, 4.0))
    ax = fig.add_subplot()
    ax.bar(components, ratios, color="tab:blue", alpha=0.8, label="per component")
    ax.plot(components, np.cumsum(ratios), "o-", color="tab:orange", label="cumulative", clip_on=False, zorder=3)
    ax.set_xticks(components)
    ax.set_ylim(0.0, 1.0)
    ax.set_xlabel("principal component")
    ax.set_ylabel("explained variance ratio")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, axis="y")
    fig.suptitle(title)
    save_figure(fig, path)


def near_wall_projection(states: np.ndarray, reward: np.ndarray, near_wall: np.ndarray, title: str,
                         path: Path) -> None:
    """Writes a PNG with the states on the first two principal components of the near-wall subset (fig. 5.21):
    the near-wall samples coloured by reward over all samples in grey, beside all samples coloured by reward."""
    mask = np.asarray(near_wall, dtype=bool)
    if not mask.any():
        raise ValueError("no near-wall samples to plot")
    if mask.sum() < 2 or states.shape[1] < 2:
        raise ValueError(f"need at least 2 near-wall samples of d >= 2 states, got {mask.sum()} of {states.shape}")
    from sklearn.decomposition import PCA  # as in tsne_embedding: only the figures that need it load it

    pca = PCA(n_components=2).fit(states[mask].astype(np.float64))
    pcs, ratios = pca.transform(states.astype(np.float64)), pca.explained_variance_ratio_
    norm = Normalize(float(reward.min()), float(reward.max()))
    fig = Figure(figsize=(12.0, 5.0))
    ax_near, ax_all = fig.subplots(1, 2, sharex=True, sharey=True)
    ax_near.scatter(pcs[:, 0], pcs[:, 1], s=3, color="lightgrey", label="all samples", zorder=1)
    points = ax_near.scatter(pcs[mask, 0], pcs[mask, 1], c=reward[mask], norm=norm, s=5, cmap="viridis", zorder=2)
    ax_near.set_title(f"near wall: {mask.sum()} of {len(mask)} samples", fontsize=10)
    ax_near.legend(fontsize=8, loc="upper right")
    ax_all.scatter(pcs[:, 0], pcs[:, 1], c=reward, norm=norm, s=3, cmap="viridis", alpha=0.7)
    ax_all.set_title(f"all {len(mask)} samples", fontsize=10)
    axes: list[Axes] = [ax_near, ax_all]
    for ax in axes:
        ax.set_xlabel(f"near-wall {_pc_label(0, ratios)}")
        ax.set_ylabel(f"near-wall {_pc_label(1, ratios)}")
        ax.grid(alpha=0.3)
    fig.colorbar(points, ax=axes, label="reward", shrink=0.8)
    fig.suptitle(title)
    save_figure(fig, path)


def runs_band(groups: dict[str, list[np.ndarray]], ylabel: str, title: str, path: Path, window: int = 10) -> None:
    """Writes a PNG with, per group of runs (one per seed), the mean over seeds of the ``window``-episode moving
    average and a band of ± one (sample) standard deviation across seeds. Runs of a group are cut to the shortest."""
    if not groups:
        raise ValueError("nothing to plot: no runs given")
    fig = Figure(figsize=(8.0, 4.5))
    ax = fig.add_subplot()
    for label, runs in groups.items():
        length = min((len(run) for run in runs), default=0)
        if length == 0:
            raise ValueError(f"group {label!r} has no runs or an empty run")
        smooth = np.stack([pd.Series(np.asarray(run[:length], dtype=np.float64)).rolling(window, min_periods=1)
                           .mean().to_numpy() for run in runs])
        mean, episodes = smooth.mean(axis=0), np.arange(length)
        (line,) = ax.plot(episodes, mean, lw=2, label=f"{label} ({len(runs)} seed{'s' if len(runs) > 1 else ''})")
        if len(runs) > 1:
            std = smooth.std(axis=0, ddof=1)
            ax.fill_between(episodes, mean - std, mean + std, color=line.get_color(), alpha=0.25, linewidth=0)
    ax.set_xlabel("episode")
    ax.set_ylabel(f"{ylabel} ({window}-episode moving average)")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.suptitle(title)
    save_figure(fig, path)
