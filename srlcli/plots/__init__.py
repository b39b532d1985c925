"""Figures. Every function draws from arrays and configs it is given and writes a PNG; nothing here computes metrics."""

from __future__ import annotations

import io
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

from matplotlib.figure import Figure  # noqa: E402

from srlcli.runs import atomic_write  # noqa: E402


def save_figure(fig: Figure, path: Path, dpi: int = 120) -> None:
    """Writes ``fig`` to ``path`` as PNG atomically and releases it."""
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=dpi, bbox_inches="tight")
    with atomic_write(path) as tmp:
        tmp.write_bytes(buffer.getvalue())
