"""State encoders phi(o) -> s (thesis 4.2.2, figs. 4.5-4.7, 5.5).

Every encoder takes the raw observation dict (camera uint8 [B, H, W, 3], lidar metres [B, beams]),
scales it to [0, 1] itself (camera / 255, lidar / max range), and returns the state [B, state_dim].
While training, Gaussian noise (sigma 1e-6) is added to the output (4.2.2).

The recurrent encoder (fig. 4.8) adds a time axis: it takes observations [B, T, ...] and an LSTM hidden
state and returns (states [B, T, state_dim], hidden state); ``recurrent = True`` tells the trainer to feed
it sequences and the RL state source to keep a memory of the episode. Its ``context`` says what that memory
is when a state is computed (rollout, evaluation): ``episode`` carries the hidden state through the whole
episode (the thesis), ``window`` runs the LSTM from the zero state over the last L observations only, which
is what every training sample saw.
"""

from __future__ import annotations

import inspect
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import torch
from torch import Tensor, nn
from torch.nn.utils.rnn import pack_padded_sequence, pad_packed_sequence

from srlcli.schema import CONTEXTS


@dataclass(frozen=True)
class ObservationSpec:
    """Shapes the encoder is built for; stored in checkpoints so a mismatch can be refused."""

    camera_shape: tuple[int, int, int] | None  # (H, W, 3)
    lidar_beams: int | None
    lidar_max_range_m: float = 3.5


def _conv2d_stream(channels: Sequence[int], in_channels: int = 3, pool: bool = False) -> nn.Sequential:
    """Conv 3x3, batch norm and ReLU per width, with 2x2 max pooling after the ReLU where ``pool``.

    The pooling runs before the ReLU instead: ReLU is monotone, so max(relu(x)) = relu(max(x)) exactly, and the
    gradients are the same too (a window whose maximum is not positive passes none either way), while the ReLU
    and its backward touch a quarter of the values. The layers keep their places (conv, norm, then the two), so
    state dicts are as they were."""
    layers: list[nn.Module] = []
    for out in channels:
        layers += [nn.Conv2d(in_channels, out, kernel_size=3, stride=1), nn.BatchNorm2d(out)]
        layers += [nn.MaxPool2d(2), nn.ReLU(inplace=True)] if pool else [nn.ReLU()]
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

    def __init__(self, spec: ObservationSpec, state_dim: int, output_noise_std: float, channels_last: bool = False):
        super().__init__()
        self.spec, self.state_dim, self.output_noise_std = spec, state_dim, output_noise_std
        # The camera stream computes on channels-last (NHWC) tensors instead of NCHW ones: the frames arrive so,
        # and on 100 x 100 frames oneDNN's convolutions, batch norm and pooling run about 1.6 times as fast on
        # a CPU (bench/bench_gym.py). Other kernels, so other roundings: an option (encoder.channels_last).
        self.channels_last = channels_last
        # Autocast dtype of the conv streams (torch.bfloat16), or None for float32 throughout. Not a weight:
        # set by ``set_precision`` for each use (training, rollout), never stored in the state dict.
        self.stream_dtype: torch.dtype | None = None

    def set_precision(self, dtype: torch.dtype | None) -> _Encoder:
        """Runs the conv streams (and their heads) under autocast to ``dtype`` from now on, None: float32.

        Only the streams: their convolutions and the wide camera head are nearly all the cost. The layers
        after them, the state itself, its training noise (sigma 1e-6) and everything the priors compute stay
        float32, since bfloat16's 8-bit mantissa cannot hold the small state differences the priors work on.
        Returns the encoder.
        """
        self.stream_dtype = dtype
        return self

    def _reduced(self, fn: Callable[..., Tensor], *args) -> Tensor:
        """``fn(*args)`` under autocast to ``stream_dtype``, returned as float32; plain ``fn`` without one."""
        if self.stream_dtype is None:
            return fn(*args)
        device_type = next(self.parameters()).device.type
        with torch.autocast(device_type, dtype=self.stream_dtype):
            out = fn(*args)
        return out.float()

    def _camera(self, obs: dict[str, Tensor]) -> Tensor:
        # Contiguous NCHW by default: on the rooms' 32 x 24 frames channels-last is no faster, and the default
        # keeps the kernels (and so the bits) every artefact was made with. Made contiguous while still uint8 (a
        # quarter of the bytes to move), scaled in place. With channels_last the permuted view's NHWC strides
        # are kept, and every layer of the stream follows them (its Flatten still reads in NCHW order).
        camera = obs["camera"].permute(0, 3, 1, 2)
        return (camera if self.channels_last else camera.contiguous()).float().div_(255.0)

    def _lidar(self, obs: dict[str, Tensor]) -> Tensor:
        return (obs["lidar"].float() / self.spec.lidar_max_range_m).unsqueeze(1)

    def _noisy(self, s: Tensor) -> Tensor:
        if self.training and self.output_noise_std > 0:
            s = s + self.output_noise_std * torch.randn_like(s)
        return s


def _late_heads(encoder: _Encoder, spec: ObservationSpec, camera_channels, lidar_channels) -> int:
    """Fig. 4.5's streams on ``encoder``: each conv stream reduced to the state size (tanh); returns their
    concatenated width."""
    h, w, c = spec.camera_shape
    encoder.camera_stream = _conv2d_stream(camera_channels, c)
    encoder.camera_head = nn.Sequential(nn.Linear(_flat_size(encoder.camera_stream, (c, h, w)), encoder.state_dim),
                                        nn.Tanh())
    encoder.lidar_stream = _conv1d_stream(lidar_channels)
    encoder.lidar_head = nn.Sequential(nn.Linear(_flat_size(encoder.lidar_stream, (1, spec.lidar_beams)),
                                                 encoder.state_dim), nn.Tanh())
    return 2 * encoder.state_dim


def _early_heads(encoder: _Encoder, spec: ObservationSpec, camera_channels, lidar_channels, width: int) -> int:
    """Fig. 4.7's streams on ``encoder``: each conv stream to ``width`` units (ReLU); returns their
    concatenated width."""
    h, w, c = spec.camera_shape
    encoder.camera_stream = _conv2d_stream(camera_channels, c)
    encoder.camera_head = nn.Sequential(nn.Linear(_flat_size(encoder.camera_stream, (c, h, w)), width), nn.ReLU())
    encoder.lidar_stream = _conv1d_stream(lidar_channels)
    encoder.lidar_head = nn.Sequential(nn.Linear(_flat_size(encoder.lidar_stream, (1, spec.lidar_beams)), width),
                                       nn.ReLU())
    return 2 * width


def _streams(encoder: _Encoder, obs: dict[str, Tensor]) -> Tensor:
    camera = encoder.camera_head(encoder.camera_stream(encoder._camera(obs)))
    lidar = encoder.lidar_head(encoder.lidar_stream(encoder._lidar(obs)))
    return torch.cat([camera, lidar], dim=1)


class LateFusionEncoder(_Encoder):
    """Fig. 4.5: each stream is reduced to the state size, concatenated, then one linear layer."""

    def __init__(self, spec: ObservationSpec, state_dim: int = 5, camera_channels: Sequence[int] = (8, 16),
                 lidar_channels: Sequence[int] = (8,), output_noise_std: float = 1e-6, channels_last: bool = False):
        super().__init__(spec, state_dim, output_noise_std, channels_last)
        self.fusion = nn.Linear(_late_heads(self, spec, camera_channels, lidar_channels), state_dim)

    def forward(self, obs: dict[str, Tensor]) -> Tensor:
        return self._noisy(self.fusion(self._reduced(_streams, self, obs)))


class EarlyFusionEncoder(_Encoder):
    """Fig. 4.7: the streams fuse at a higher width, two non-linear layers, then linear to the state."""

    def __init__(self, spec: ObservationSpec, state_dim: int = 5, camera_channels: Sequence[int] = (16, 32),
                 lidar_channels: Sequence[int] = (32,), stream_width: int = 64, hidden: Sequence[int] = (64, 32),
                 output_noise_std: float = 1e-6, channels_last: bool = False):
        super().__init__(spec, state_dim, output_noise_std, channels_last)
        width = _early_heads(self, spec, camera_channels, lidar_channels, stream_width)
        layers: list[nn.Module] = []
        for size in hidden:
            layers += [nn.Linear(width, size), nn.ReLU()]
            width = size
        self.fusion = nn.Sequential(*layers, nn.Linear(width, state_dim))

    def forward(self, obs: dict[str, Tensor]) -> Tensor:
        return self._noisy(self.fusion(self._reduced(_streams, self, obs)))


class RgbPooledEncoder(_Encoder):
    """Fig. 4.6: camera only (e.g. 100x100 RGB of the gym tasks), conv + batch norm + max pooling."""

    def __init__(self, spec: ObservationSpec, state_dim: int = 5, camera_channels: Sequence[int] = (16, 32, 32),
                 hidden: Sequence[int] = (64,), output_noise_std: float = 1e-6, channels_last: bool = False):
        super().__init__(spec, state_dim, output_noise_std, channels_last)
        h, w, c = spec.camera_shape
        self.camera_stream = _conv2d_stream(camera_channels, c, pool=True)
        layers: list[nn.Module] = []
        width = _flat_size(self.camera_stream, (c, h, w))
        for size in hidden:
            layers += [nn.Linear(width, size), nn.ReLU()]
            width = size
        self.head = nn.Sequential(*layers, nn.Linear(width, state_dim))

    def forward(self, obs: dict[str, Tensor]) -> Tensor:
        return self._noisy(self.head(self._reduced(lambda o: self.camera_stream(self._camera(o)), obs)))


Hidden = tuple[Tensor, Tensor]  # the LSTM's (h, c), each [layers, B, lstm_hidden]


class RecurrentEncoder(_Encoder):
    """Fig. 4.8: the conv streams of the late- or early-fusion encoder feed two LSTM layers (256 units) with
    dropout between and after them, then a linear layer to the state (4.2.3).

    ``forward(obs, hidden)`` takes observations [B, T, ...] and returns (states [B, T, state_dim], hidden);
    ``hidden=None`` is the zero state of an episode's start.
    """

    recurrent = True

    def __init__(self, spec: ObservationSpec, state_dim: int = 5, base: str = "early_fusion",
                 camera_channels: Sequence[int] = (4, 8), lidar_channels: Sequence[int] = (32,),
                 stream_width: int = 64, lstm_hidden: int = 256, lstm_layers: int = 2, dropout: float = 0.2,
                 sequence_length: int = 8, context: str = "episode", output_noise_std: float = 1e-6,
                 channels_last: bool = False):
        super().__init__(spec, state_dim, output_noise_std, channels_last)
        if context not in CONTEXTS:
            raise ValueError(f"unknown recurrent context '{context}'; known: {', '.join(CONTEXTS)}")
        self.sequence_length, self.context = int(sequence_length), context
        if base == "late_fusion":
            width = _late_heads(self, spec, camera_channels, lidar_channels)
        elif base == "early_fusion":
            width = _early_heads(self, spec, camera_channels, lidar_channels, stream_width)
        else:
            raise ValueError(f"unknown recurrent encoder base '{base}'; known: late_fusion, early_fusion")
        self.base = base
        self.lstm = nn.LSTM(width, lstm_hidden, lstm_layers, batch_first=True,
                            dropout=dropout if lstm_layers > 1 else 0.0)
        self.dropout = nn.Dropout(dropout)
        self.out = nn.Linear(lstm_hidden, state_dim)

    def features(self, obs: dict[str, Tensor]) -> Tensor:
        """The conv streams' output for observations without a time axis: [N, ...] -> [N, width] float32
        (the LSTM after them always runs in float32: its state is carried over a whole episode)."""
        return self._reduced(_streams, self, obs)

    def recur(self, features: Tensor, hidden: Hidden | None = None) -> tuple[Tensor, Hidden]:
        """The LSTM and output layer over features [B, T, width]: (states [B, T, state_dim], hidden)."""
        out, hidden = self.lstm(features, hidden)
        return self._noisy(self.out(self.dropout(out))), hidden

    def recur_episodes(self, features: Tensor, lengths: Tensor, tbptt: int = 0) -> Tensor:
        """The LSTM and output layer over whole sequences of different lengths, each from the zero state:
        ``features`` [E, T, width] padded after each sequence's end, ``lengths`` [E] (on the CPU, longest first,
        T the first). The LSTM runs packed, so padding costs nothing; with ``tbptt`` k the gradient is cut every
        k steps (the hidden state is carried on, detached). Returns states [E, T, state_dim] (past a sequence's end:
        meaningless)."""
        e, t = features.shape[:2]
        chunk = tbptt or t
        parts, hidden = [], None
        for start in range(0, t, chunk):
            alive = int((lengths > start).sum())  # sorted: the sequences still running are the first ones
            steps = min(chunk, t - start)
            packed = pack_padded_sequence(features[:alive, start:start + steps],
                                          (lengths[:alive] - start).clamp(max=steps), batch_first=True)
            if hidden is not None:
                hidden = tuple(h[:, :alive].detach() for h in hidden)
            out, hidden = self.lstm(packed, hidden)
            out, _ = pad_packed_sequence(out, batch_first=True, total_length=steps)
            parts.append(torch.cat([out, out.new_zeros(e - alive, steps, out.shape[2])]) if alive < e else out)
        return self._noisy(self.out(self.dropout(torch.cat(parts, dim=1))))

    def windows(self, features: Tensor, episode_start: Tensor) -> Tensor:
        """States with window context: sample i's state is the LSTM's, from the zero state, over the
        features of samples max(episode_start[i], i - L + 1) .. i. ``features`` [N, width] in order,
        ``episode_start`` [N] the index of each sample's episode's first sample; returns [N, state_dim]."""
        n = features.shape[0]
        index = torch.arange(n, device=features.device)
        context = (index - episode_start + 1).clamp(max=self.sequence_length)
        states = features.new_zeros(n, self.state_dim)
        for length in torch.unique(context).tolist():
            rows = index[context == length]
            for part in rows.split(4096):
                window = part[:, None] - torch.arange(length - 1, -1, -1, device=features.device)
                states[part] = self.recur(features[window])[0][:, -1]
        return states

    def forward(self, obs: dict[str, Tensor], hidden: Hidden | None = None) -> tuple[Tensor, Hidden]:
        b, t = obs["lidar"].shape[:2]
        flat = {k: v.reshape(b * t, *v.shape[2:]) for k, v in obs.items()}
        return self.recur(self.features(flat).reshape(b, t, -1), hidden)


class PcaEncoder(_Encoder):
    """The PCA baseline (docs/methods.md): s = (x - mean) @ components^T, x the raw observation flattened
    (camera / 255, then the lidar in metres), sklearn's PCA projection. ``mean`` [D] and ``components``
    [state_dim, D] are buffers fitted by srl.methods.fit_pca, never by gradient; no training noise."""

    def __init__(self, spec: ObservationSpec, state_dim: int = 5):
        super().__init__(spec, state_dim, 0.0)
        size = (math.prod(spec.camera_shape) if spec.camera_shape else 0) + (spec.lidar_beams or 0)
        self.register_buffer("mean", torch.zeros(size))
        self.register_buffer("components", torch.zeros(state_dim, size))

    def flatten(self, obs: dict[str, Tensor]) -> Tensor:
        """The raw observations as PCA sees them: [B, H * W * 3 + beams] float32."""
        parts = [obs["camera"].reshape(obs["camera"].shape[0], -1).float() / 255.0] if self.spec.camera_shape else []
        if self.spec.lidar_beams:
            parts.append(obs["lidar"].float())
        return torch.cat(parts, dim=1)

    def forward(self, obs: dict[str, Tensor]) -> Tensor:
        return (self.flatten(obs) - self.mean) @ self.components.T


# Keyed on srlcli.schema.ARCHITECTURE_NAMES, in its order (tests/test_layout.py).
ARCHITECTURES = {"late_fusion": LateFusionEncoder, "early_fusion": EarlyFusionEncoder,
                 "rgb_pooled": RgbPooledEncoder, "recurrent": RecurrentEncoder, "pca": PcaEncoder}


def encoder_options(config: dict) -> dict:
    """An encoder config (conf/encoder/, as a dict) without its name, arch and unset (None) keys: the
    options ``build_encoder`` takes and a checkpoint stores."""
    return {k: v for k, v in config.items() if k not in ("name", "arch") and v is not None}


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
