"""Writing and reading torch payloads (checkpoints, networks) atomically and safely."""

from __future__ import annotations

import io
from pathlib import Path
from typing import Any

import torch

from srlcli.errors import ArtefactError
from srlcli.paths import atomic_write


def save_payload(path: Path, payload: dict[str, Any]) -> None:
    """Writes ``payload`` with torch.save to a temporary file beside ``path``, then renames it."""
    buffer = io.BytesIO()
    torch.save(payload, buffer)
    with atomic_write(path) as tmp:
        tmp.write_bytes(buffer.getvalue())


def load_payload(path: Path, what: str, fix: str) -> dict[str, Any]:
    """Reads a payload written by ``save_payload`` (weights only: no code runs); raises ArtefactError
    naming ``what`` and ``fix`` if it is missing or unreadable."""
    if not path.exists():
        raise ArtefactError(f"no {what} at {path}; {fix}")
    try:
        return torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # torch raises several kinds for a damaged file
        raise ArtefactError(f"{path} is not a readable {what} ({exc}); {fix}") from None
