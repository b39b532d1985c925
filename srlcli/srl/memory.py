"""The SRL memory and the sequences a recurrent encoder trains on (thesis 4.2.2, 4.2.3).

Tuples (o_t, a_t, r_{t+1}) sit in flat preallocated arrays, with a second array holding the length of
every stored episode, oldest first; the start and end of each episode follow from the lengths. When the
memory is full, the oldest whole episode is purged, so every stored episode is complete from its start.

A recurrent encoder trains on sequences of training length L: the sample t of a sequence is judged by its
state after L steps (o_{t-L+1} .. o_t) and its next state (one more step). The first L-1 steps of an
episode are therefore only context for later samples: no sequence is padded (zero padding distorts the
state, 4.2.3) and none crosses an episode's boundary.
"""

from __future__ import annotations

import math
from collections import deque
from typing import Any

import numpy as np
import torch

from srlcli.data.episodes import steps_in_episode
from srlcli.errors import SrlError

DEFAULT_SEQUENCE_LENGTH = 8  # where neither the encoder nor the room sets one


class SequenceError(SrlError):
    """The data cannot give a batch of sequences of the asked length."""


def training_length(encoder_length: int | None, room_length: int | None) -> int:
    """The recurrent encoder's training length L: the encoder config's, else the room's, else 8."""
    return int(encoder_length or room_length or DEFAULT_SEQUENCE_LENGTH)


def sequence_schedule(length: int, batch_size: int, lr: float) -> tuple[int, float]:
    """Returns (batch, lr) for training length ``length`` (4.2.3): as given up to 16, halved for each doubling
    of the length beyond 16 (32: half, 64: a quarter; lengths between round down to the last doubling)."""
    halvings = int(math.floor(math.log2(length / 16))) if length > 16 else 0
    return max(1, batch_size >> halvings), lr / 2 ** halvings


def head_context(length: int, sequences: str = "window", burn_in: int = 0) -> int:
    """How many earlier steps of its episode a sample needs to head a training sequence: L - 1 + B for a
    window of L with a burn-in of B, none for a sequence from the episode's start (``sequences`` episode)."""
    return 0 if sequences == "episode" else length - 1 + burn_in


def sequence_windows(heads: np.ndarray, length: int) -> np.ndarray:
    """Returns the sample indices [B, L + 1] of each head's sequence: o_{t-L+1} .. o_t and o_{t+1}."""
    return np.asarray(heads)[:, None] + np.arange(-(length - 1), 2)


def check_sequences(episode_end: np.ndarray, length: int, batch_size: int, source: str = "the data") -> int:
    """Returns how many samples can head a sequence of ``length`` (L-1 earlier steps and a next one in their
    episode); raises SequenceError if none can, or too few for one batch of ``batch_size``."""
    end = np.asarray(episode_end, bool).copy()
    if len(end):
        end[-1] = True
    steps = steps_in_episode(end)
    heads = int(((steps >= length - 1) & ~end).sum())
    longest = int(steps.max()) + 1 if len(steps) else 0
    if heads == 0:
        raise SequenceError(
            f"sequence length {length} is longer than every episode of {source} (the longest has {longest} "
            f"steps; a sample needs {length - 1} steps of context and a next step); lower "
            f"encoder.sequence_length to at most {max(1, longest - 1)}")
    if heads < batch_size:
        raise SequenceError(
            f"{source} has {int(end.sum())} episodes with only {heads} samples that have {length - 1} steps of "
            f"context, fewer than one batch of {batch_size} sequences; collect more (collect.samples), or lower "
            f"encoder.sequence_length or priors.batch_size")
    return heads


class SrlMemory:
    """The SRL memory (4.2.3): flat preallocated arrays of (o_t, a_t, r_{t+1}) plus the episode lengths,
    oldest first. When full, the oldest whole episode is purged to make room. An episode still being added
    counts as the newest; one longer than the whole memory is refused."""

    def __init__(self, capacity: int, camera_shape: tuple[int, ...] | None, beams: int):
        if capacity < 1:
            raise ValueError(f"SRL memory capacity must be >= 1, got {capacity}")
        self.capacity = capacity
        self.camera = np.zeros((capacity, *camera_shape), np.uint8) if camera_shape else None
        self.lidar = np.zeros((capacity, beams), np.float32)
        self.action = np.zeros((capacity, 2), np.float32)
        self.reward = np.zeros(capacity, np.float32)
        self.lengths: deque[int] = deque()  # complete episodes, oldest first
        self.open = 0  # samples of the episode being added
        self.start = 0  # array index of the oldest sample
        self.size = 0

    def __len__(self) -> int:
        return self.size

    @property
    def episodes(self) -> int:
        """Complete episodes held."""
        return len(self.lengths)

    def _purge_oldest(self) -> None:
        if not self.lengths:
            raise ValueError(f"an episode longer than the SRL memory ({self.capacity} samples) cannot be stored")
        n = self.lengths.popleft()
        self.start = (self.start + n) % self.capacity
        self.size -= n

    def add(self, obs: dict[str, np.ndarray], action: np.ndarray, reward: float, last: bool) -> None:
        """Stores one tuple; ``last`` closes its episode. Purges the oldest whole episode when full."""
        if self.size == self.capacity:
            self._purge_oldest()
        i = (self.start + self.size) % self.capacity
        if self.camera is not None:
            self.camera[i] = obs["camera"]
        self.lidar[i], self.action[i], self.reward[i] = obs["lidar"], action, reward
        self.size += 1
        self.open += 1
        if last:
            self.lengths.append(self.open)
            self.open = 0

    def episode_end(self) -> np.ndarray:
        """[size] True at the last sample of every complete episode, oldest first."""
        end = np.zeros(self.size, bool)
        if self.lengths:
            end[np.cumsum(np.fromiter(self.lengths, int)) - 1] = True
        return end

    def arrays(self) -> dict[str, np.ndarray]:
        """The memory oldest first, as dataset fields (camera, lidar, action, reward, episode_end)."""
        order = (self.start + np.arange(self.size)) % self.capacity
        out = {"lidar": self.lidar[order], "action": self.action[order], "reward": self.reward[order],
               "episode_end": self.episode_end()}
        if self.camera is not None:
            out["camera"] = self.camera[order]
        return out

    def state_dict(self) -> dict[str, Any]:
        arrays = {k: torch.from_numpy(np.ascontiguousarray(v)) for k, v in self.arrays().items()}
        return {"capacity": self.capacity, "lengths": torch.tensor(list(self.lengths), dtype=torch.int64),
                "open": self.open, **arrays}

    def load_state_dict(self, d: dict[str, Any]) -> None:
        n = len(d["reward"])
        for name in ("camera", "lidar", "action", "reward"):
            if name in d and getattr(self, name) is not None:
                getattr(self, name)[:n] = d[name].numpy()
        self.start, self.size = 0, n
        self.lengths = deque(int(x) for x in d["lengths"].tolist())
        self.open = int(d["open"])
