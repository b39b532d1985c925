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
                    device: torch.device, sequence_length: int = 0,
                    stream_dtype: torch.dtype | None = None) -> float:
    """Trains ``encoder`` in place on the memory with the priors for ``epochs`` epochs (on sequences of
    ``sequence_length`` for a recurrent encoder), its conv streams in ``stream_dtype`` (None: float32);
    returns the final loss. Leaves the encoder in eval mode, in the precision it had (rollout's)."""
    data = SrlData.from_arrays(memory.arrays(), device, sequence_length, priors.reward_variation,
                               sequences=priors.sequences, burn_in=priors.burn_in)
    rollout_dtype = encoder.stream_dtype
    encoder.set_precision(stream_dtype)
    try:
        history = train_encoder(encoder, data, dataclasses.replace(priors, epochs=epochs), seed)
    finally:
        encoder.set_precision(rollout_dtype)
    encoder.eval()
    return history[-1].total
