"""The summary figure of a sweep: target hits in the last 100 episodes per room and state source."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from srlcli.plots import save_figure


def summary_figure(frame: pd.DataFrame, path: Path) -> None:
    """Writes a PNG of grouped bars: for each room (and target), the mean hits in the last 100 episodes of
    each state source over its seeds, every seed as a dot."""
    suffix = np.where(frame["target"] > 0, " T" + (frame["target"] + 1).astype(str), "")
    frame = frame.assign(room=frame["env"] + suffix)
    rooms = list(dict.fromkeys(frame["room"]))
    states = list(dict.fromkeys(frame["state"]))
    width = 0.8 / len(states)
    fig = Figure(figsize=(max(6.0, 1.8 * len(rooms) * max(1, len(states) / 2)), 4.5))
    ax = fig.subplots()
    for j, state in enumerate(states):
        for i, room in enumerate(rooms):
            hits = frame[(frame["room"] == room) & (frame["state"] == state)]["hits_last100"].dropna()
            if hits.empty:
                continue
            x = i + (j - (len(states) - 1) / 2) * width
            ax.bar(x, hits.mean(), width * 0.9, color=f"C{j}", label=state if i == 0 else None)
            ax.scatter(np.full(len(hits), x), hits, color="black", s=10, zorder=3)
    ax.set_xticks(range(len(rooms)), rooms)
    ax.set_ylabel("target hits in the last 100 episodes")
    ax.set_ylim(0, 105)
    ax.axhline(90, color="gray", lw=0.8, ls="--", label="90 hits: solved")
    ax.legend(title="state", fontsize=8)
    ax.grid(axis="y", alpha=0.3)
    ax.set_title("srl sweep: hits per room and state source (bars: mean over seeds; dots: seeds)")
    save_figure(fig, path)
