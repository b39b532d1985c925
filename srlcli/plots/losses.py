"""Training curves of an SRL run: each prior's loss and the total per epoch."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
from matplotlib.figure import Figure

from srlcli.plots import save_figure


def loss_curves(losses: pd.DataFrame, priors: list[str], title: str, path: Path) -> None:
    """Writes a PNG with the total loss and each prior's (unweighted) loss against the epoch."""
    fig = Figure(figsize=(9, 4))
    ax_total, ax_priors = fig.subplots(1, 2)
    ax_total.plot(losses["epoch"], losses["total"], marker="o")
    ax_total.set_title("total (weighted, with L2)")
    for name in priors:
        ax_priors.plot(losses["epoch"], losses[name], marker=".", label=name)
    ax_priors.set_title("each prior (unweighted)")
    if priors:
        ax_priors.legend(fontsize=7)
    else:  # a run fitted without a loss term (random)
        ax_priors.text(0.5, 0.5, "no loss terms", ha="center", va="center", transform=ax_priors.transAxes)
    for ax in (ax_total, ax_priors):
        ax.set_xlabel("epoch")
        ax.grid(alpha=0.3)
    fig.suptitle(title)
    save_figure(fig, path)
