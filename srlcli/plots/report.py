"""Figures of `srl report`: target hits per room and state source over seeds, reward curves with bands."""

from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.figure import Figure
from matplotlib.transforms import ScaledTranslation

from srlcli.plots import save_figure

LABEL_WIDTH = 48  # characters a line of a row's label holds in the hits figure


def hits_figure(rows: pd.DataFrame, solved_hits: int, confidence: float, path: Path) -> None:
    """One panel per room and target, one line per state source (labelled with its n: seeds, or encoders x
    learner runs): its IQM of target hits in the last 100 episodes with its interval, every run as a dot, the
    thesis's number as a star, the solved bar dashed."""
    rows = rows[rows["seeds"] > 0]
    rooms = list(dict.fromkeys(zip(rows["env"], rows["target"], strict=True)))
    if not rooms:
        raise ValueError("nothing to plot: no finished runs")
    labels = [_label(r) for _, r in rows.iterrows()]
    # a panel's height: its rows, each as tall as its label's lines need (a variant's label wraps)
    tall = max(1.0, max(label.count("\n") + 1 for label in labels) / 2)
    sizes = [int(((rows["env"] == env) & (rows["target"] == target)).sum()) for env, target in rooms]
    fig = Figure(figsize=(8.0, 1.0 + sum(0.42 * tall * n + 0.7 for n in sizes)))
    space = 0.25 + 0.35 / min(sizes)  # room for each panel's title above it, more where a panel is one row high
    axes = fig.subplots(len(rooms), 1, squeeze=False, sharex=True,
                        gridspec_kw={"height_ratios": sizes, "hspace": space})[:, 0]
    for ax, (env, target) in zip(axes, rooms, strict=True):
        g = rows[(rows["env"] == env) & (rows["target"] == target)].reset_index(drop=True)
        y = np.arange(len(g))[::-1]  # the first row on top
        err = np.stack([g["hits_iqm"] - g["ci_low"], g["ci_high"] - g["hits_iqm"]])
        ax.errorbar(g["hits_iqm"], y, xerr=err, fmt="o", ms=7, capsize=4, lw=2, color="C0",
                    label=f"IQM, {confidence:.0%} interval")
        for i, seeds in enumerate(g["hits"]):
            values = [float(v) for v in str(seeds).split()]
            ax.scatter(values, np.full(len(values), y[i] - 0.22), s=12, color="0.45", zorder=3,
                       label="one run" if i == 0 else None)
        known = g["thesis_hits"].notna().to_numpy()
        if known.any():
            ax.scatter(g.loc[known, "thesis_hits"], y[known], marker="*", s=150, color="C3", zorder=4, label="thesis")
        ax.axvline(solved_hits, ls="--", color="0.5", lw=1, label=f"{solved_hits} hits: solved")
        ax.set_yticks(y, [_label(r) for _, r in g.iterrows()], fontsize=8)
        ax.set_ylim(-0.7, len(g) - 0.4)
        ax.set_title(f"{env}, target {target}", fontsize=10, loc="left")
        ax.grid(alpha=0.3, axis="x")
    axes[-1].set_xlim(-3, 103)
    axes[-1].set_xlabel("target hits in the last 100 episodes")
    legend: dict[str, object] = {}  # below the panels, clear of every dot and interval
    for ax in axes:
        for handle, label in zip(*ax.get_legend_handles_labels(), strict=True):
            legend.setdefault(label, handle)
    below = axes[-1].transAxes + ScaledTranslation(0, -40 / 72, fig.dpi_scale_trans)  # 40 pt under the last panel
    axes[-1].legend(list(legend.values()), list(legend), fontsize=7, loc="upper center", ncol=len(legend),
                    bbox_to_anchor=(0.5, 0.0), bbox_transform=below)  # clear of the x label at any panel height
    fig.suptitle(f"Target hits over seeds (dashed: {solved_hits}, counted as solved; star: the thesis)")
    save_figure(fig, path)


def _label(row: pd.Series) -> str:
    """A row's label: its state source (with its variant) and its n, in lines of at most LABEL_WIDTH characters,
    so that a long variant does not squeeze the panels."""
    n = _runs(row).replace(" ", "\u00a0")  # its n kept on one line
    return textwrap.fill(f"{row['source']} ({n})", LABEL_WIDTH)


def _runs(row: pd.Series) -> str:
    """What a row's n counts: its seeds, or its encoders times the learner runs of each."""
    runs = str(row.get("learner_runs", "1"))
    return f"{row['encoders']} x {runs} runs" if runs != "1" else f"{row['seeds']} seeds"


def probe_figure(probes: pd.DataFrame, path: Path) -> None:
    """One line per room and state source: the target probe's accuracy of every seed as a dot and their mean
    as a bar, the pose alone's accuracy as a cross and chance dotted (srl.analysis.seeds.probe_rows)."""
    if not len(probes):
        raise ValueError("nothing to plot: no probed states")
    fig = Figure(figsize=(8.0, 2.0 + 0.45 * len(probes)))
    ax = fig.subplots()
    y = np.arange(len(probes))[::-1]
    ax.barh(y, probes["probe_mean"], height=0.5, color="C0", alpha=0.5, label="probe, mean over seeds")
    for i, seeds in enumerate(probes["probe"]):
        values = [float(v) for v in str(seeds).split()]
        ax.scatter(values, np.full(len(values), y[i]), s=14, color="0.3", zorder=3,
                   label="one seed" if i == 0 else None)
    ax.scatter(probes["pose_mean"], y, marker="x", s=50, color="C3", zorder=4, label="the pose alone")
    ax.scatter(probes["chance_mean"], y, marker="|", s=200, color="0.5", zorder=4, label="chance")
    ax.set_yticks(y, [f"{env}: {src} ({n} seeds)" for env, src, n in
                      zip(probes["env"], probes["source"], probes["seeds"], strict=True)], fontsize=8)
    ax.set_xlim(0, 1.02)
    ax.set_xlabel("accuracy of a linear probe reading the active target from the state, once the cue is hidden")
    ax.grid(alpha=0.3, axis="x")
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.3), ncol=4)  # below: clear of the dots
    fig.suptitle("What the state remembers of the active target")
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
    # below the axes, one row a curve: clear of the curves however many variants a room or task holds
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=1, frameon=False)
    ax.grid(alpha=0.3)
    fig.suptitle(f"{title}: mean over seeds, {confidence:.0%} bootstrap band")
    save_figure(fig, path)
