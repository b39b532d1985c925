"""The SRL dataset file: arrays of (o_t, a_t, r_{t+1}, d) plus ground truth, in one .npz (4.2.2).

Ground truth (pose, target) is stored for evaluation only; the encoder never trains on it. A gym pixel task
(5.4.3) has no lidar (0 beams) and no target (0 columns), and its "pose" is the task's own state vector, named
by its config's ``env.gym.ground_truth``.
"""

from __future__ import annotations

import json
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from srlcli.errors import ArtefactError
from srlcli.files import atomic_write

SCHEMA_VERSION = 1

# name -> (dtype, per-sample shape description); every array has the samples on axis 0.
FIELDS: dict[str, tuple[str, str]] = {
    "camera": ("uint8", "[N, H, W, 3] camera image o_t"),
    "lidar": ("float32", "[N, beams] lidar ranges o_t in metres (beams 0: a gym task)"),
    "action": ("float32", "[N, A] action a_t: (v, w) in a room, the task's action in a gym task"),
    "reward": ("float32", "[N] reward r_{t+1} received after a_t"),
    "episode_end": ("bool", "[N] d: the last sample of its episode"),
    "terminal": ("bool", "[N] s_{t+1} is terminal (collision or target), not a time-out"),
    "outcome": ("int8", "[N] how the step ended: 0 running, 1 collision, 2 target, 3 time-out, 4 wrong target"),
    "pose": ("float32", "[N, 3] ground-truth (x, y, theta) at o_t; [N, K] a gym task's state at o_t"),
    "target": ("float32", "[N, 2] target (x, y); [N, 0] in a gym task"),
    "episode": ("int32", "[N] episode index"),
}


@dataclass
class Dataset:
    arrays: dict[str, np.ndarray]
    meta: dict[str, Any]

    def __len__(self) -> int:
        return int(self.arrays["reward"].shape[0])

    def __getitem__(self, name: str) -> np.ndarray:
        return self.arrays[name]


def save_dataset(path: Path, arrays: dict[str, np.ndarray], meta: dict[str, Any]) -> None:
    """Writes arrays and JSON metadata to ``path`` atomically (a temporary file, then a rename)."""
    missing = set(FIELDS) - set(arrays)
    if missing:
        raise ValueError(f"dataset is missing fields {sorted(missing)}")
    payload = {name: np.asarray(arrays[name], dtype=FIELDS[name][0]) for name in FIELDS}
    payload["schema_version"] = np.array(SCHEMA_VERSION)
    payload["meta"] = np.array(json.dumps({**meta, "schema_version": SCHEMA_VERSION}, sort_keys=True))
    with atomic_write(path) as tmp, open(tmp, "wb") as f:
        np.savez_compressed(f, **payload)


def read_meta(path: Path) -> dict[str, Any]:
    """Returns the JSON metadata of a dataset without loading its arrays."""
    try:
        with np.load(path) as npz:
            return json.loads(str(npz["meta"]))
    except (OSError, EOFError, KeyError, ValueError, zipfile.BadZipFile) as exc:  # EOFError: an empty file
        raise ArtefactError(f"{path} is not a readable srl dataset ({exc}); delete it and run srl collect again") \
            from None


def load_dataset(path: Path) -> Dataset:
    """Returns the dataset at ``path``; raises ArtefactError if it is missing, unreadable or of another schema."""
    if not path.exists():
        raise ArtefactError(f"no dataset at {path}; run `srl collect` for that room first")
    try:
        with np.load(path) as npz:
            version = int(npz["schema_version"]) if "schema_version" in npz else 0
            if version != SCHEMA_VERSION:
                raise ArtefactError(
                    f"{path} has dataset schema {version}, this srl reads schema {SCHEMA_VERSION}; "
                    "collect it again with `srl collect ... overwrite=true`")
            arrays = {name: npz[name] for name in FIELDS}
            meta = json.loads(str(npz["meta"]))
    except (OSError, EOFError, KeyError, ValueError, zipfile.BadZipFile) as exc:  # EOFError: an empty file
        raise ArtefactError(f"{path} is not a readable srl dataset ({exc}); delete it and run srl collect again") \
            from None
    return Dataset(arrays, meta)


def first_samples(arrays: dict[str, np.ndarray], n: int) -> dict[str, np.ndarray]:
    """The first ``n`` samples of a dataset's arrays (a ``max_samples`` run's data); the cut makes the last
    kept sample an episode's last."""
    out = {k: v[:n] for k, v in arrays.items()}
    out["episode_end"] = out["episode_end"].copy()
    out["episode_end"][-1] = True
    return out
