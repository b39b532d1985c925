"""The figure of a hyperparameter study: each trial's objective and the best so far."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator

from srlcli.plots import save_figure


def study_figure(trials: pd.DataFrame, objective: str, direction: str, path: Path) -> None:
    """Writes a PNG of the objective of every finished trial against its number, with the best value so far
    as a step line (``direction``: maximize or minimize); trials that failed are marked on the axis."""
    fig = Figure(figsize=(7.0, 4.0))
    ax = fig.subplots()
    done = trials[trials["state"] == "COMPLETE"].sort_values("trial")
    if len(done):
        values = done["value"].to_numpy(float)
        best = np.maximum.accumulate(values) if direction == "maximize" else np.minimum.accumulate(values)
        ax.scatter(done["trial"], values, s=18, color="C0", label="trial", zorder=3)
        ax.step(done["trial"], best, where="post", color="C1", label="best so far")
        top = int(np.argmax(values) if direction == "maximize" else np.argmin(values))
        ax.annotate(f"best: trial {int(done['trial'].iloc[top])}, {values[top]:.3g}",
                    (done["trial"].iloc[top], values[top]), textcoords="offset points", xytext=(6, 6), fontsize=8)
    failed = trials[trials["state"] == "FAIL"]
    if len(failed):
        ax.scatter(failed["trial"], np.full(len(failed), ax.get_ylim()[0]), marker="x", color="C3",
                   label="failed", clip_on=False)
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_xlabel("trial")
    ax.set_ylabel(objective)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(f"prior-weight search: {objective} per trial ({direction})")
    save_figure(fig, path)
