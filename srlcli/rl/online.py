"""Online SRL (algorithm 5): an SRL memory filled during RL, and retraining the encoder from it."""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np
import torch
from torch import nn

from srlcli.schema import PriorSetConfig
from srlcli.srl.trainer import SrlData, train_encoder


class SrlMemory:
    """A FIFO of SRL tuples (o_t, a_t, r_{t+1}, d) in preallocated arrays (4.2.2); d marks an episode's
    last sample. When full, the oldest sample is overwritten."""

    def __init__(self, capacity: int, camera_shape: tuple[int, ...] | None, beams: int):
        self.capacity = capacity
        self.camera = np.zeros((capacity, *camera_shape), np.uint8) if camera_shape else None
        self.lidar = np.zeros((capacity, beams), np.float32)
        self.action = np.zeros((capacity, 2), np.float32)
        self.reward = np.zeros(capacity, np.float32)
        self.episode_end = np.zeros(capacity, bool)
        self.size = 0
        self.next = 0

    def __len__(self) -> int:
        return self.size

    def add(self, obs: dict[str, np.ndarray], action: np.ndarray, reward: float, last: bool) -> None:
        i = self.next
        if self.camera is not None:
            self.camera[i] = obs["camera"]
        self.lidar[i], self.action[i], self.reward[i], self.episode_end[i] = obs["lidar"], action, reward, last
        self.next = (i + 1) % self.capacity
        self.size = min(self.size + 1, self.capacity)

    def _order(self) -> np.ndarray:
        return (np.arange(self.size) + (self.next if self.size == self.capacity else 0)) % self.capacity

    def arrays(self) -> dict[str, np.ndarray]:
        """The memory oldest first, as dataset fields (camera, lidar, action, reward, episode_end)."""
        order = self._order()
        out = {"lidar": self.lidar[order], "action": self.action[order], "reward": self.reward[order],
               "episode_end": self.episode_end[order]}
        if self.camera is not None:
            out["camera"] = self.camera[order]
        return out

    def state_dict(self) -> dict[str, Any]:
        return {"capacity": self.capacity, **{k: torch.from_numpy(np.ascontiguousarray(v))
                                              for k, v in self.arrays().items()}}

    def load_state_dict(self, d: dict[str, Any]) -> None:
        n = len(d["reward"])
        for name in ("camera", "lidar", "action", "reward", "episode_end"):
            if name in d:
                getattr(self, name)[:n] = d[name].numpy()
        self.size, self.next = n, n % self.capacity


def retrain_encoder(encoder: nn.Module, memory: SrlMemory, priors: PriorSetConfig, epochs: int, seed: int,
                    device: torch.device) -> float:
    """Trains ``encoder`` in place on the memory with the priors for ``epochs`` epochs; returns the final loss.
    Leaves the encoder in eval mode."""
    data = SrlData.from_arrays(memory.arrays(), device)
    history = train_encoder(encoder, data, dataclasses.replace(priors, epochs=epochs), seed)
    encoder.eval()
    return history[-1].total
