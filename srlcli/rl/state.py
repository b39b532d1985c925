"""What DDPG sees: the ground-truth state or the state an encoder computes from the observation."""

from __future__ import annotations

from typing import Any

import numpy as np
import torch
from torch import nn

GT_STATE = ("x_r", "y_r", "theta_r", "x_t", "y_t")


class GroundTruthState:
    """s = (x_r, y_r, theta_r, x_t, y_t) from the env's info: the thesis's baseline. Needs no camera."""

    dim = len(GT_STATE)
    needs_camera = False

    def __call__(self, obs: dict[str, np.ndarray], info: dict[str, Any]) -> np.ndarray:
        return np.concatenate([info["pose"], info["target"]]).astype(np.float32)


class EncoderState:
    """s = phi(o) from a state encoder, in eval mode and without gradients, one observation at a time."""

    def __init__(self, encoder: nn.Module, device: torch.device | str = "cpu"):
        self.encoder, self.device = encoder, torch.device(device)
        self.dim = int(encoder.state_dim)
        self.needs_camera = encoder.spec.camera_shape is not None

    @torch.no_grad()
    def __call__(self, obs: dict[str, np.ndarray], info: dict[str, Any]) -> np.ndarray:
        self.encoder.eval()
        batch = {k: torch.from_numpy(np.ascontiguousarray(v)).unsqueeze(0).to(self.device) for k, v in obs.items()}
        return self.encoder(batch)[0].float().cpu().numpy()
