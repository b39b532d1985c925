"""State encoders phi(o) -> s (thesis 4.2.2, figs. 4.5-4.7, 5.5).

Every encoder takes the raw observation dict (camera uint8 [B, H, W, 3], lidar metres [B, beams]),
scales it to [0, 1] itself (camera / 255, lidar / max range), and returns the state [B, state_dim].
While training, Gaussian noise (sigma 1e-6) is added to the output (4.2.2).

A recurrent encoder (a later stage) keeps this call and adds a time axis: ``recurrent = True`` tells
the trainer to feed it sequences.
"""

from __future__ import annotations

import inspect
from collections.abc import Sequence
from dataclasses import dataclass

import torch
from torch import Tensor, nn


@dataclass(frozen=True)
class ObservationSpec:
    """Shapes the encoder is built for; stored in checkpoints so a mismatch can be refused."""

    camera_shape: tuple[int, int, int] | None  # (H, W, 3)
    lidar_beams: int | None
    lidar_max_range_m: float = 3.5


def _conv2d_stream(channels: Sequence[int], in_channels: int = 3, pool: bool = False) -> nn.Sequential:
    layers: list[nn.Module] = []
    for out in channels:
        layers += [nn.Conv2d(in_channels, out, kernel_size=3, stride=1), nn.BatchNorm2d(out), nn.ReLU()]
        if pool:
            layers.append(nn.MaxPool2d(2))
        in_channels = out
    return nn.Sequential(*layers, nn.Flatten())


def _conv1d_stream(channels: Sequence[int]) -> nn.Sequential:
    layers: list[nn.Module] = []
    in_channels = 1
    for out in channels:
        # Circular padding: beam 0 and beam 39 are neighbours on a 360-degree scan.
        layers += [nn.Conv1d(in_channels, out, kernel_size=3, stride=1, padding=1, padding_mode="circular"),
                   nn.BatchNorm1d(out), nn.ReLU()]
        in_channels = out
    return nn.Sequential(*layers, nn.Flatten())


def _flat_size(stream: nn.Module, shape: tuple[int, ...]) -> int:
    with torch.no_grad():
        was_training = stream.training
        stream.eval()
        size = stream(torch.zeros(1, *shape)).shape[1]
        stream.train(was_training)
    return int(size)


class _Encoder(nn.Module):
    recurrent = False

    def __init__(self, spec: ObservationSpec, state_dim: int, output_noise_std: float):
        super().__init__()
        self.spec, self.state_dim, self.output_noise_std = spec, state_dim, output_noise_std

    def _camera(self, obs: dict[str, Tensor]) -> Tensor:
        return obs["camera"].permute(0, 3, 1, 2).float() / 255.0

    def _lidar(self, obs: dict[str, Tensor]) -> Tensor:
        return (obs["lidar"].float() / self.spec.lidar_max_range_m).unsqueeze(1)

    def _noisy(self, s: Tensor) -> Tensor:
        if self.training and self.output_noise_std > 0:
            s = s + self.output_noise_std * torch.randn_like(s)
        return s


class LateFusionEncoder(_Encoder):
    """Fig. 4.5: each stream is reduced to the state size, concatenated, then one linear layer."""

    def __init__(self, spec: ObservationSpec, state_dim: int = 5, camera_channels: Sequence[int] = (8, 16),
                 lidar_channels: Sequence[int] = (8,), output_noise_std: float = 1e-6):
        super().__init__(spec, state_dim, output_noise_std)
        h, w, c = spec.camera_shape
        self.camera_stream = _conv2d_stream(camera_channels, c)
        self.camera_head = nn.Sequential(nn.Linear(_flat_size(self.camera_stream, (c, h, w)), state_dim), nn.Tanh())
        self.lidar_stream = _conv1d_stream(lidar_channels)
        self.lidar_head = nn.Sequential(nn.Linear(_flat_size(self.lidar_stream, (1, spec.lidar_beams)), state_dim),
                                        nn.Tanh())
        self.fusion = nn.Linear(2 * state_dim, state_dim)

    def forward(self, obs: dict[str, Tensor]) -> Tensor:
        camera = self.camera_head(self.camera_stream(self._camera(obs)))
        lidar = self.lidar_head(self.lidar_stream(self._lidar(obs)))
        return self._noisy(self.fusion(torch.cat([camera, lidar], dim=1)))


class EarlyFusionEncoder(_Encoder):
    """Fig. 4.7: the streams fuse at a higher width, two non-linear layers, then linear to the state."""

    def __init__(self, spec: ObservationSpec, state_dim: int = 5, camera_channels: Sequence[int] = (16, 32),
                 lidar_channels: Sequence[int] = (32,), stream_width: int = 64, hidden: Sequence[int] = (64, 32),
                 output_noise_std: float = 1e-6):
        super().__init__(spec, state_dim, output_noise_std)
        h, w, c = spec.camera_shape
        self.camera_stream = _conv2d_stream(camera_channels, c)
        self.camera_head = nn.Sequential(nn.Linear(_flat_size(self.camera_stream, (c, h, w)), stream_width),
                                         nn.ReLU())
        self.lidar_stream = _conv1d_stream(lidar_channels)
        self.lidar_head = nn.Sequential(nn.Linear(_flat_size(self.lidar_stream, (1, spec.lidar_beams)),
                                                  stream_width), nn.ReLU())
        layers: list[nn.Module] = []
        width = 2 * stream_width
        for size in hidden:
            layers += [nn.Linear(width, size), nn.ReLU()]
            width = size
        self.fusion = nn.Sequential(*layers, nn.Linear(width, state_dim))

    def forward(self, obs: dict[str, Tensor]) -> Tensor:
        camera = self.camera_head(self.camera_stream(self._camera(obs)))
        lidar = self.lidar_head(self.lidar_stream(self._lidar(obs)))
        return self._noisy(self.fusion(torch.cat([camera, lidar], dim=1)))


class RgbPooledEncoder(_Encoder):
    """Fig. 4.6: camera only (e.g. 100x100 RGB of the gym tasks), conv + batch norm + max pooling."""

    def __init__(self, spec: ObservationSpec, state_dim: int = 5, camera_channels: Sequence[int] = (16, 32, 32),
                 hidden: Sequence[int] = (64,), output_noise_std: float = 1e-6):
        super().__init__(spec, state_dim, output_noise_std)
        h, w, c = spec.camera_shape
        self.camera_stream = _conv2d_stream(camera_channels, c, pool=True)
        layers: list[nn.Module] = []
        width = _flat_size(self.camera_stream, (c, h, w))
        for size in hidden:
            layers += [nn.Linear(width, size), nn.ReLU()]
            width = size
        self.head = nn.Sequential(*layers, nn.Linear(width, state_dim))

    def forward(self, obs: dict[str, Tensor]) -> Tensor:
        return self._noisy(self.head(self.camera_stream(self._camera(obs))))


ARCHITECTURES = {"late_fusion": LateFusionEncoder, "early_fusion": EarlyFusionEncoder,
                 "rgb_pooled": RgbPooledEncoder}


def build_encoder(arch: str, spec: ObservationSpec, **options) -> nn.Module:
    """Returns a fresh encoder of architecture ``arch`` for observations of ``spec``.

    ``options`` is an encoder config (conf/encoder/); keys an architecture has no use for (a late-fusion
    encoder has no ``hidden`` layers) are left out, so one config schema serves every architecture.
    """
    try:
        cls = ARCHITECTURES[arch]
    except KeyError:
        raise ValueError(f"unknown encoder architecture '{arch}'; known: {', '.join(ARCHITECTURES)}") from None
    accepted = inspect.signature(cls.__init__).parameters
    return cls(spec, **{k: v for k, v in options.items() if k in accepted})
