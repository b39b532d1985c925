"""Writing and reading torch payloads (checkpoints, networks) atomically and safely."""

from __future__ import annotations

import hashlib
import io
from pathlib import Path
from typing import Any

import torch

from srlcli.errors import ArtefactError
from srlcli.files import atomic_write


def weights_sha256(state_dict: dict[str, torch.Tensor]) -> str:
    """Returns the hex SHA-256 of a state dict's names and tensor bytes, in order: what a network is."""
    digest = hashlib.sha256()
    for name, tensor in state_dict.items():
        digest.update(name.encode())
        digest.update(tensor.detach().cpu().contiguous().reshape(-1).view(torch.uint8).numpy().tobytes())
    return digest.hexdigest()


def save_payload(path: Path, payload: dict[str, Any]) -> None:
    """Writes ``payload`` with torch.save to a temporary file beside ``path``, then renames it. A payload
    with a ``state_dict`` gets the checksum of its weights, which ``load_payload`` checks."""
    if "state_dict" in payload:
        payload = {**payload, "weights_sha256": weights_sha256(payload["state_dict"])}
    buffer = io.BytesIO()
    torch.save(payload, buffer)
    with atomic_write(path) as tmp:
        tmp.write_bytes(buffer.getvalue())


def load_payload(path: Path, what: str, fix: str) -> dict[str, Any]:
    """Reads a payload written by ``save_payload`` (weights only: no code runs); raises ArtefactError
    naming ``what`` and ``fix`` if it is missing, unreadable, or its weights fail their checksum."""
    if not path.exists():
        raise ArtefactError(f"no {what} at {path}; {fix}")
    try:
        payload = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # torch raises several kinds for a damaged file
        raise ArtefactError(f"{path} is not a readable {what} ({exc}); {fix}") from None
    stored = payload.get("weights_sha256") if isinstance(payload, dict) else None
    if stored is not None and weights_sha256(payload["state_dict"]) != stored:
        raise ArtefactError(f"the weights in {path} do not match their checksum (the file is damaged); {fix}")
    return payload
