"""Online SRL (algorithm 5): an SRL memory filled during RL, and retraining the encoder from it."""

from __future__ import annotations

import dataclasses

import torch
from torch import nn

from srlcli.schema import PriorSetConfig
from srlcli.srl.memory import SrlMemory
from srlcli.srl.trainer import SrlData, train_encoder

__all__ = ["SrlMemory", "retrain_encoder"]


def retrain_encoder(encoder: nn.Module, memory: SrlMemory, priors: PriorSetConfig, epochs: int, seed: int,
                    device: torch.device, sequence_length: int = 0) -> float:
    """Trains ``encoder`` in place on the memory with the priors for ``epochs`` epochs (on sequences of
    ``sequence_length`` for a recurrent encoder); returns the final loss. Leaves the encoder in eval mode."""
    data = SrlData.from_arrays(memory.arrays(), device, sequence_length)
    history = train_encoder(encoder, data, dataclasses.replace(priors, epochs=epochs), seed)
    encoder.eval()
    return history[-1].total
