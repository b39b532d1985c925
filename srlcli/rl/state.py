"""What DDPG sees: the ground-truth state or the state an encoder computes from the observation.

A state source is called once per step of an episode, in order, and ``reset`` at every episode start: a
recurrent encoder starts each episode from zero and then either carries its LSTM hidden state from step to
step (``context`` episode) or runs the LSTM from zero over the episode's last L observations (window).
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any, Protocol

import numpy as np
import torch
from torch import nn

from srlcli.runtime import stream_dtype
from srlcli.schema import ROOM_GROUND_TRUTH
from srlcli.srl.checkpoint import load_encoder

GT_STATE = ROOM_GROUND_TRUTH["angle"]
# state.heading=sincos: the heading as (cos, sin), continuous where the angle jumps from pi to -pi
GT_STATE_SINCOS = ROOM_GROUND_TRUTH["sincos"]
# What state.append can add after a state source's own state, from the env's info; keyed on
# srlcli.schema.APPENDABLE_NAMES, in its order (tests/test_layout.py).
APPENDABLE = {"target": ("x_t", "y_t"), "previous_action": ("v_prev", "w_prev")}


class StateProvider(Protocol):
    """What the RL loop asks of a state source."""

    dim: int
    needs_camera: bool

    def reset(self) -> None: ...

    def __call__(self, obs: dict[str, np.ndarray], info: dict[str, Any]) -> np.ndarray: ...


class GroundTruthState:
    """s = (x_r, y_r, theta_r, x_t, y_t) from the env's info: the thesis's baseline. Needs no camera.

    ``heading="sincos"`` gives (x_r, y_r, cos theta_r, sin theta_r, x_t, y_t) instead: the angle in (-pi, pi]
    jumps where the robot faces the -x direction, so a policy that must drive that way sees two far-apart
    states for one heading; cos and sin are continuous there.

    In a gym task (``task_names``: its ground-truth names) s is the task's own observation vector. In either,
    ``keep`` chooses entries: the pose alone (x_r, y_r, theta_r) is the state of a policy that never learns the
    target, the limit of a single observation in a room that draws its target per episode."""

    needs_camera = False

    def __init__(self, heading: str = "angle", task_names: tuple[str, ...] | None = None,
                 keep: tuple[str, ...] | None = None):
        """``keep``: the entries of the ground truth to give, in its order (None: all); in a room, names of
        GT_STATE or GT_STATE_SINCOS as ``heading`` says."""
        if heading not in ("angle", "sincos") or (task_names is not None and heading != "angle"):
            raise ValueError(f"heading must be angle or sincos (a gym task: angle), got {heading!r}")
        names = task_names if task_names is not None else ROOM_GROUND_TRUTH[heading]
        if keep is not None and (not keep or not set(keep) <= set(names)):
            raise ValueError(f"keep must name entries of the ground truth {names}, got {keep}")
        self.heading, self.task = heading, task_names is not None
        self.entries = None if keep is None else np.array([i for i, n in enumerate(names) if n in keep])
        self.dim = len(names) if self.entries is None else len(self.entries)

    def reset(self) -> None:
        """Nothing to forget between episodes."""

    def __call__(self, obs: dict[str, np.ndarray], info: dict[str, Any]) -> np.ndarray:
        if self.task:
            state = np.asarray(info["pose"], np.float32)
        else:
            x, y, theta = (float(v) for v in info["pose"])
            pose = [x, y, theta] if self.heading == "angle" else [x, y, math.cos(theta), math.sin(theta)]
            state = np.concatenate([pose, info["target"]]).astype(np.float32)
        return state if self.entries is None else state[self.entries]


class EncoderState:
    """s = phi(o) from a state encoder, in eval mode and without gradients, one observation at a time; a
    recurrent encoder's memory (hidden state, or last L conv features) is kept through the episode and
    forgotten at its start."""

    def __init__(self, encoder: nn.Module, device: torch.device | str = "cpu"):
        self.encoder, self.device = encoder, torch.device(device)
        self.dim = int(encoder.state_dim)
        self.needs_camera = encoder.spec.camera_shape is not None
        self.hidden = None  # the LSTM's (h, c) after the episode's steps so far; None at an episode start
        self.window: list = []  # context window: the conv features of the episode's last L observations
        self._modules = tuple(encoder.modules())

    def reset(self) -> None:
        self.hidden, self.window = None, []

    @torch.no_grad()
    def __call__(self, obs: dict[str, np.ndarray], info: dict[str, Any]) -> np.ndarray:
        if any(m.training for m in self._modules):  # eval() sets every module's flag: ~50 us, so only when needed
            self.encoder.eval()
        batch = {k: torch.from_numpy(np.ascontiguousarray(v)).unsqueeze(0).to(self.device) for k, v in obs.items()}
        if not self.encoder.recurrent:
            return self.encoder(batch)[0].float().cpu().numpy()
        if self.encoder.context == "window":
            self.window = [*self.window, self.encoder.features(batch)][-self.encoder.sequence_length:]
            states, _ = self.encoder.recur(torch.stack(self.window, dim=1))  # [1, <= L, state_dim], from zero
            return states[0, -1].float().cpu().numpy()
        states, self.hidden = self.encoder({k: v.unsqueeze(1) for k, v in batch.items()}, self.hidden)  # T = 1
        return states[0, 0].float().cpu().numpy()


class JoinedState:
    """The states of several sources side by side, [s_1, s_2, ...], each source reset at an episode start: a
    second encoder's state beside the first (``state.beside``), e.g. a single observation's pose beside a
    recurrent encoder's memory of the episode."""

    def __init__(self, sources: list[StateProvider]):
        if len(sources) < 2:
            raise ValueError(f"joining states needs at least two sources, got {len(sources)}")
        self.sources = list(sources)
        self.dim = sum(source.dim for source in self.sources)
        self.needs_camera = any(source.needs_camera for source in self.sources)

    def reset(self) -> None:
        for source in self.sources:
            source.reset()

    def __call__(self, obs: dict[str, np.ndarray], info: dict[str, Any]) -> np.ndarray:
        return np.concatenate([np.asarray(source(obs, info), np.float32) for source in self.sources])


class StandardizedState:
    """(s - mean) / std of another state source, per dimension: the encoder's states put on one scale before
    the actor and critic see them (``state.standardize``; the statistics come from its training states)."""

    def __init__(self, source: StateProvider, mean: np.ndarray, std: np.ndarray):
        self.source = source
        self.mean = np.asarray(mean, np.float32)
        self.std = np.asarray(std, np.float32)
        if self.mean.shape != (source.dim,) or self.std.shape != (source.dim,) or not (self.std > 0).all():
            raise ValueError(f"need a mean and a positive std per state dimension ({source.dim}), got "
                             f"{self.mean.shape} and {self.std.shape}")
        self.dim, self.needs_camera = source.dim, source.needs_camera

    def reset(self) -> None:
        self.source.reset()

    def __call__(self, obs: dict[str, np.ndarray], info: dict[str, Any]) -> np.ndarray:
        return (self.source(obs, info) - self.mean) / self.std


def training_statistics(states: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The per-dimension mean and std of an encoder's training states (a constant dimension gets std 1)."""
    s = np.asarray(states, np.float64)
    std = s.std(axis=0)
    return s.mean(axis=0).astype(np.float32), np.where(std > 1e-8, std, 1.0).astype(np.float32)


class VelocityState:
    """[s_t, scale * (s_t - s_{t-k}) / k] of another state source: zeros for the difference at an episode's first
    step, then the mean step over the steps there are until k of them are (thesis 5.4.3: the pendulum's learned
    state holds its position, and balancing needs its speed too). ``scale`` 1 and ``lag`` k = 1 are the thesis's
    s_t - s_{t-1}; scale 1 / dt makes it a rate per second; k > 1 the mean step over the last k, less of a
    learned state's frame-to-frame jitter in a slow motion's difference, k - 1 steps late."""

    def __init__(self, source: StateProvider, scale: float = 1.0, lag: int = 1):
        if not (math.isfinite(scale) and scale > 0):
            raise ValueError(f"scale must be a finite number > 0, got {scale}")
        if int(lag) != lag or lag < 1:
            raise ValueError(f"lag must be a whole number of steps >= 1, got {lag}")
        self.source, self.scale, self.lag = source, np.float32(scale), int(lag)
        self.dim, self.needs_camera = 2 * source.dim, source.needs_camera
        self.history: deque[np.ndarray] = deque(maxlen=self.lag)

    def reset(self) -> None:
        self.source.reset()
        self.history.clear()

    def __call__(self, obs: dict[str, np.ndarray], info: dict[str, Any]) -> np.ndarray:
        s = np.asarray(self.source(obs, info), np.float32)
        steps = len(self.history)  # the oldest kept state is this many steps back
        velocity = np.zeros_like(s) if not steps else (s - self.history[0]) * (self.scale / np.float32(steps))
        self.history.append(s)
        return np.concatenate([s, velocity]).astype(np.float32)


class AugmentedState:
    """Another state source's state followed by ``extras`` from the env's info: the target position (x_t, y_t)
    and the previous action (v, w), zeros at an episode's start (``state.append``). The thesis's public code
    gave its DDPG the learned state with these; the thesis's text gives it the learned state alone."""

    def __init__(self, source: StateProvider, extras: list[str]):
        unknown = [x for x in extras if x not in APPENDABLE]
        if unknown or len(set(extras)) != len(extras):
            raise ValueError(f"extras must be distinct names among {', '.join(APPENDABLE)}, got {extras}")
        self.source, self.extras = source, list(extras)
        self.dim = source.dim + sum(len(APPENDABLE[x]) for x in extras)
        self.needs_camera = source.needs_camera

    def reset(self) -> None:
        self.source.reset()

    def __call__(self, obs: dict[str, np.ndarray], info: dict[str, Any]) -> np.ndarray:
        parts = [self.source(obs, info)]
        parts += [np.asarray(info["target"] if x == "target" else info["action"], np.float32) for x in self.extras]
        return np.concatenate(parts).astype(np.float32)


def wrapped_state(source: StateProvider, standardize: tuple[np.ndarray, np.ndarray] | None = None,
                  velocity: bool = False, velocity_scale: float = 1.0, velocity_lag: int = 1,
                  append: list[str] | None = None) -> StateProvider:
    """``source`` as DDPG sees it, in the one order train-rl and a replayed actor both use: standardised by
    (mean, std), then [s, scale * (s_t - s_{t-lag}) / lag] with ``velocity``, then the ``append`` extras."""
    state = source if standardize is None else StandardizedState(source, *standardize)
    if velocity:
        state = VelocityState(state, velocity_scale, velocity_lag)
    return AugmentedState(state, list(append)) if append else state


@dataclass(frozen=True)
class EncoderRecord:
    """An encoder as an RL run read it: its encoder.pt and that file's hash, a recurrent one's ``context``
    (episode or window) and the precision it computed in at rollout (None: its training precision)."""

    path: str
    sha256: str = ""
    context: str | None = None
    precision: str | None = None


@dataclass(frozen=True)
class StateSpec:
    """Everything that says which state DDPG sees, saved in actor.pt (``state``) so a replayed actor sees it too.

    ``source`` "gt": the ground truth (``heading``, a gym task's ``task_names``, the ``ground_truth`` entries kept);
    "srl": the ``encoder``'s state, with the ``beside`` encoder's state after it. Then, in this order: standardised
    by ``standardize`` (mean, std per dimension), [s, velocity_scale * (s_t - s_{t-lag}) / lag] with ``velocity``,
    the ``append`` extras."""

    source: str = "gt"
    heading: str = "angle"
    task_names: tuple[str, ...] | None = None
    ground_truth: tuple[str, ...] | None = None
    append: tuple[str, ...] = ()
    velocity: bool = False
    velocity_scale: float = 1.0
    velocity_lag: int = 1
    standardize: tuple[tuple[float, ...], tuple[float, ...]] | None = None
    encoder: EncoderRecord | None = None
    beside: EncoderRecord | None = None

    def to_dict(self) -> dict[str, Any]:
        """The spec in plain types (lists, dicts), as actor.pt holds it."""
        plain = {f.name: getattr(self, f.name) for f in fields(self)}
        for key in ("task_names", "ground_truth", "append"):
            plain[key] = None if plain[key] is None else list(plain[key])
        if self.standardize is not None:
            plain["standardize"] = [list(self.standardize[0]), list(self.standardize[1])]
        for key in ("encoder", "beside"):
            record = plain[key]
            plain[key] = None if record is None else {f.name: getattr(record, f.name) for f in fields(record)}
        return plain

    @classmethod
    def from_dict(cls, plain: dict[str, Any]) -> StateSpec:
        """The spec ``to_dict`` gave."""
        tupled = {k: None if plain[k] is None else tuple(plain[k]) for k in ("task_names", "ground_truth")}
        z = plain["standardize"]
        return cls(**{**plain, **tupled, "append": tuple(plain["append"]),
                      "standardize": None if z is None else (tuple(z[0]), tuple(z[1])),
                      "encoder": None if plain["encoder"] is None else EncoderRecord(**plain["encoder"]),
                      "beside": None if plain["beside"] is None else EncoderRecord(**plain["beside"])})


def build_state(spec: StateSpec, encoder: nn.Module | None = None, beside: nn.Module | None = None,
                device: torch.device | str = "cpu") -> StateProvider:
    """The state ``spec`` describes, computed by ``encoder`` (and ``beside``) as they are (their context and
    precision set): the one place the state's parts are put together, for train-rl, a replayed actor and the
    SB3 wrapper alike."""
    if spec.source == "gt":
        source: StateProvider = GroundTruthState(spec.heading, spec.task_names, spec.ground_truth)
    else:
        source = EncoderState(encoder, device)
    if beside is not None:
        source = JoinedState([source, EncoderState(beside, device)])
    z = None if spec.standardize is None else (np.asarray(spec.standardize[0]), np.asarray(spec.standardize[1]))
    return wrapped_state(source, z, spec.velocity, spec.velocity_scale, spec.velocity_lag, list(spec.append))


def recorded_encoder(record: EncoderRecord, device: torch.device | str = "cpu") -> nn.Module:
    """The encoder ``record`` names, as its RL run computed with it: a recurrent one with the run's context,
    in the precision it ran in at rollout."""
    encoder, _ = load_encoder(Path(record.path), device)
    if record.context is not None:
        encoder.context = record.context
    if record.precision is not None:
        encoder.set_precision(stream_dtype(record.precision))
    return encoder


def load_state(spec: StateSpec, device: torch.device | str = "cpu") -> StateProvider:
    """The state ``spec`` describes, its encoders read from the files it names (``build_state``)."""
    encoder = None if spec.source == "gt" else recorded_encoder(spec.encoder, device)
    beside = None if spec.beside is None else recorded_encoder(spec.beside, device)
    return build_state(spec, encoder, beside, device)
