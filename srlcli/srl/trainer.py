"""Training an encoder with a weighted sum of robotic priors (thesis 4.2.2, algorithm 5's inner loop).

Each step takes B anchors t1 (samples that do not end their episode), finds one partner t2 per anchor
for every pair condition the prior set uses, encodes all needed observations in one forward pass
(o_t1, o_t1+1, o_t2, o_t2+1), and minimises

    L = sum_k w_k L_k + w5 * sum ||W||^2       (L2 over the weight matrices and kernels)

with Adam. A recurrent encoder (4.2.3) gets each anchor and partner as its sequence of training length L,
o_{t-L+1} .. o_{t+1}, and is judged on the states after L and L + 1 steps. Nothing here touches files: the
caller gets a callback after every epoch.

A prior set's ``objective`` adds the other SRL methods' losses (srl.methods: autoencoder, VAE, inverse, forward
and reward models, supervised), computed on the anchors' own transitions by heads trained alongside; its
``fit`` pca or random fits the encoder without gradient (a PCA of the observations) or leaves it untrained.
"""

from __future__ import annotations

import dataclasses
import inspect
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import torch
from torch import Tensor, nn
from torch.profiler import record_function

from srlcli.data.episodes import steps_in_episode
from srlcli.errors import SrlError
from srlcli.schema import PriorSetConfig
from srlcli.srl.memory import check_sequences, head_context, sequence_schedule, sequence_windows
from srlcli.srl.methods import MethodHeads, fit_pca
from srlcli.srl.pairing import CONDITIONS, PairMemory, find_action_partners, find_partners
from srlcli.srl.priors import PRIORS

PARAMETERS = ("eps", "kappa", "mu", "alpha", "beta")


class DivergedError(SrlError):
    """The loss became NaN or infinite; names the prior that went first."""


@dataclass
class SrlData:
    """A dataset's observations as tensors on the training device, plus what pairing looks at."""

    camera: Tensor  # [N, H, W, 3] uint8
    lidar: Tensor  # [N, beams] float32, metres
    action: Tensor  # [N, 2]
    reward: Tensor  # [N] r_{t+1}
    reward_variation: Tensor  # [N]
    memory: PairMemory
    episode_end: np.ndarray  # [N] bool, the last sample forced True
    sequence_length: int = 0  # L for a recurrent encoder; 0: single observations
    sequences: str = "window"  # recurrent sequences: the last L (+ burn_in) steps, or from the episode's start
    burn_in: int = 0
    # [N, P] the ground truth, standardised per dimension (each weighs the same in a regression onto it), only for
    # the one method that trains on it (supervised); None otherwise
    pose: Tensor | None = None

    @classmethod
    def from_arrays(cls, arrays: dict[str, np.ndarray], device: torch.device, sequence_length: int = 0,
                    reward_variation: str = "next", ground_truth: bool = False, sequences: str = "window",
                    burn_in: int = 0) -> SrlData:
        """The dataset fields as tensors on ``device``; with ``sequence_length`` L, only samples with the context
        their sequence needs (L - 1 + ``burn_in`` earlier steps in their episode; none for ``sequences``
        episode) are anchors or partners; ``reward_variation``: which Delta r the reward-variation priors see
        (PairMemory.from_arrays); ``ground_truth``: the pose too (else None)."""
        end = np.asarray(arrays["episode_end"], bool).copy()
        end[-1] = True
        context = head_context(sequence_length, sequences, burn_in) if sequence_length else 0
        memory = PairMemory.from_arrays(arrays["action"], arrays["reward"], end, context, reward_variation)
        as_tensor = lambda a: torch.as_tensor(a).to(device)  # noqa: E731
        return cls(as_tensor(arrays["camera"]), as_tensor(arrays["lidar"].astype(np.float32)),
                   as_tensor(memory.action), as_tensor(memory.reward), as_tensor(memory.reward_variation), memory,
                   end, sequence_length, sequences, burn_in,
                   as_tensor(_standardized(arrays["pose"])) if ground_truth else None)

    def observations(self, index: Tensor) -> dict[str, Tensor]:
        """Observations at ``index`` of any shape ([B] or [B, T]), keeping that shape in front."""
        # index_select on the flat index: the same rows as advanced indexing, several times faster on a CPU
        flat = index.reshape(-1)
        return {name: torch.index_select(field, 0, flat).reshape(*index.shape, *field.shape[1:])
                for name, field in (("camera", self.camera), ("lidar", self.lidar))}

    def batch_size(self, requested: int) -> int:
        """The anchors per step: ``requested``, or fewer on a memory that small (single observations)."""
        if self.sequence_length:
            return requested
        return min(requested, len(self.memory.candidates))

    def steps_per_epoch(self, requested_batch: int) -> int:
        return len(self.memory.candidates) // self.batch_size(requested_batch)


def _standardized(values: np.ndarray) -> np.ndarray:
    """(values - mean) / std per column, float32 [N, P] (a constant column only centred)."""
    v = np.asarray(values, np.float64)
    std = v.std(axis=0)
    return ((v - v.mean(axis=0)) / np.where(std > 0, std, 1.0)).astype(np.float32)


@dataclass
class EpochLog:
    epoch: int
    total: float
    priors: dict[str, float]
    partner_yield: dict[str, float]  # condition -> share of anchors that found a partner
    seconds: float
    steps: int

    def row(self) -> dict[str, float]:
        """The epoch as one flat CSV row: total, each prior, each condition's yield, seconds."""
        return {"epoch": self.epoch, "total": self.total, **self.priors,
                **{f"yield_{c}": y for c, y in self.partner_yield.items()}, "seconds": self.seconds}


@dataclass
class _Term:
    name: str
    weight: float
    fn: Callable[..., Tensor]
    condition: str
    args: tuple[str, ...]


def _terms(priors: PriorSetConfig) -> list[_Term]:
    terms = []
    for name, weight in priors.weights.items():
        fn, condition = PRIORS[name]
        terms.append(_Term(name, float(weight), fn, condition, tuple(inspect.signature(fn).parameters)))
    return terms


def l2_penalty(model: nn.Module) -> Tensor:
    """Returns sum ||W||^2 over the weight matrices and kernels (biases and batch-norm scales excluded)."""
    return sum((p * p).sum() for p in model.parameters() if p.dim() > 1)


class PriorLoss:
    """Computes the prior set's loss for one batch of anchors; remembers which conditions it needs."""

    def __init__(self, priors: PriorSetConfig, data: SrlData, rng: np.random.Generator,
                 methods: MethodHeads | None = None):
        self.cfg, self.data, self.rng, self.methods = priors, data, rng, methods
        self._steps: np.ndarray | None = None  # steps since the episode start per sample, for episode sequences
        self.terms = _terms(priors)
        # Only priors over pairs need partners (temporal coherence looks at t1 alone).
        self.conditions = sorted({t.condition for t in self.terms if "s2" in t.args}, key=list(CONDITIONS).index)
        # Partners whose o_{t2+1} some prior needs (proportionality, repeatability) get it encoded too.
        self.needs_next = {c for c in self.conditions
                           if any(t.condition == c and "s2_next" in t.args for t in self.terms)}
        self.params = {p: float(getattr(priors, p)) for p in PARAMETERS}

    def partners(self, anchors: np.ndarray) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
        partners, found = {}, {}
        if {"action", "action_reward"} <= set(self.conditions):  # set 1: algorithm 3 finds both in one scan
            partners["action"], partners["action_reward"], hit = find_action_partners(
                self.data.memory, anchors, self.rng, eps=self.cfg.eps, mu=self.cfg.mu, split_size=self.cfg.split_size)
            found["action"] = found["action_reward"] = hit
        for c in self.conditions:
            if c in partners:
                continue
            partners[c], found[c] = find_partners(self.data.memory, anchors, c, self.rng, eps=self.cfg.eps,
                                                  kappa=self.cfg.kappa, mu=self.cfg.mu,
                                                  split_size=self.cfg.split_size)
        return partners, found

    def __call__(self, encoder: nn.Module, anchors: np.ndarray,
                 partners: dict[str, np.ndarray]) -> tuple[Tensor, dict[str, Tensor]]:
        """Returns (weighted prior and method loss without L2, {prior or method term: unweighted loss}) for
        anchors [B]."""
        heads = [anchors] + [partners[c] for c in self.conditions]
        nexts = [True] + [c in self.needs_next for c in self.conditions]
        encoded = self.encode(encoder, heads, nexts)
        with record_function("srl.priors"):
            total, values = self._priors(anchors, partners, iter(encoded))
        if self.methods is None:
            return total, values
        with record_function("srl.methods"):
            terms = self.methods.losses(*encoded[0], **self._transitions(anchors))
        return total + sum(self.methods.weights[k] * v for k, v in terms.items()), {**values, **terms}

    def _transitions(self, anchors: np.ndarray) -> dict[str, Tensor | dict[str, Tensor]]:
        """What the methods read of the anchors' transitions: a_t, r_{t+1}, and o_t, o_{t+1} or the pose at
        t and t+1 where a method needs them."""
        index = torch.as_tensor(anchors, device=self.data.camera.device)
        batch = {"a1": self.data.action[index], "r1": self.data.reward[index]}
        if self.methods.needs_observations:
            batch["o1"], batch["o1_next"] = self.data.observations(index), self.data.observations(index + 1)
        if self.methods.needs_pose and self.data.pose is not None:
            batch["pose1"], batch["pose1_next"] = self.data.pose[index], self.data.pose[index + 1]
        return batch

    def _priors(self, anchors: np.ndarray, partners: dict[str, np.ndarray],
                encoded) -> tuple[Tensor, dict[str, Tensor]]:
        device = self.data.camera.device
        s1, s1_next = next(encoded)
        a_index = torch.as_tensor(anchors, device=device)
        base = {"s1": s1, "s1_next": s1_next, "a1": self.data.action[a_index], "r1": self.data.reward[a_index],
                "dr1": self.data.reward_variation[a_index]}
        per_condition = {}
        for c in self.conditions:
            p_index = torch.as_tensor(partners[c], device=device)
            s2, s2_next = next(encoded)
            pair = {"s2": s2, "a2": self.data.action[p_index], "r2": self.data.reward[p_index],
                    "dr2": self.data.reward_variation[p_index]}
            if s2_next is not None:
                pair["s2_next"] = s2_next
            per_condition[c] = pair
        values = {}
        for t in self.terms:
            bound = {**base, **per_condition.get(t.condition, {}), **self.params}
            values[t.name] = t.fn(**{a: bound[a] for a in t.args})
        total = sum(t.weight * values[t.name] for t in self.terms)
        return total, values

    def encode(self, encoder: nn.Module, heads: list[np.ndarray],
               nexts: list[bool]) -> list[tuple[Tensor, Tensor | None]]:
        """Returns (s_t, s_{t+1} or None) for every group of sample indices in ``heads``, in one forward pass.

        Single observations: each distinct observation is encoded once (coupled partners of set 1 often
        coincide). Recurrent: each head's sequence o_{t-L+1} .. o_{t+1} from the zero hidden state, s_t the
        state after L steps and s_{t+1} after L + 1.
        """
        device = self.data.camera.device
        if self.data.sequence_length:
            if self.data.sequences == "episode":
                s_t, s_next = self._encode_from_episode_start(encoder, np.concatenate(heads))
            else:
                s_t, s_next = self._encode_windows(encoder, np.concatenate(heads))
            sizes = [len(h) for h in heads]
            return [(a, b if want_next else None)
                    for a, b, want_next in zip(torch.split(s_t, sizes), torch.split(s_next, sizes), nexts, strict=True)]
        groups = []
        for h, want_next in zip(heads, nexts, strict=True):
            groups += [h, h + 1] if want_next else [h]
        unique, inverse = np.unique(np.concatenate(groups), return_inverse=True)
        with record_function("srl.gather"):
            obs = self.data.observations(torch.as_tensor(unique, device=device))
        with record_function("srl.encode"):
            states = encoder(obs)
        chunks = iter(torch.split(states[torch.as_tensor(inverse, device=device)], [len(g) for g in groups]))
        return [(next(chunks), next(chunks) if want_next else None) for want_next in nexts]


    def _encode_windows(self, encoder: nn.Module, heads: np.ndarray) -> tuple[Tensor, Tensor]:
        """(s_t, s_{t+1}) of each head t from its window o_{t-L+1} .. o_{t+1}, the LSTM starting from zero or,
        with a burn-in of B, from the hidden state it reaches over o_{t-L-B+1} .. o_{t-L} without gradient."""
        length, burn_in = self.data.sequence_length, self.data.burn_in
        windows = torch.as_tensor(sequence_windows(heads, length + burn_in), device=self.data.camera.device)
        with record_function("srl.gather"):
            obs = self.data.observations(windows)
        with record_function("srl.encode"):
            hidden = None
            if burn_in:
                with torch.no_grad():
                    _, hidden = encoder({k: v[:, :burn_in] for k, v in obs.items()})
                obs = {k: v[:, burn_in:] for k, v in obs.items()}
            states, _ = encoder(obs, hidden)
        return states[:, length - 1], states[:, length]

    def _encode_from_episode_start(self, encoder: nn.Module, heads: np.ndarray) -> tuple[Tensor, Tensor]:
        """(s_t, s_{t+1}) of each head t from its episode's first observation o_0 .. o_{t+1}, the gradient cut
        every ``tbptt`` steps. Heads of one episode share its sequence, run as far as the latest of them needs:
        each observation goes through the conv streams once and the LSTM runs packed, without padding."""
        if self._steps is None:
            self._steps = steps_in_episode(self.data.episode_end)
        before = self._steps[heads]  # t - (its episode's start)
        episodes, row = np.unique(heads - before, return_inverse=True)  # each head's episode, by its first sample
        need = np.zeros(len(episodes), np.int64)
        np.maximum.at(need, row, before + 2)  # o_0 .. o_{t+1} of the episode's latest head
        order = np.argsort(-need, kind="stable")  # longest first, as a packed LSTM takes them
        rank = np.empty_like(order)
        rank[order] = np.arange(len(order))
        episodes, need, row = episodes[order], need[order], rank[row]
        offset = np.concatenate([[0], np.cumsum(need)[:-1]])
        samples = np.repeat(episodes - offset, need) + np.arange(int(need.sum()))  # every needed sample, once
        device = self.data.camera.device
        with record_function("srl.gather"):
            obs = self.data.observations(torch.as_tensor(samples, device=device))
        with record_function("srl.encode"):
            features = encoder.features(obs)
            padded = offset[:, None] + np.minimum(np.arange(need[0])[None, :], need[:, None] - 1)
            states = encoder.recur_episodes(features[torch.as_tensor(padded, device=device)],
                                            torch.as_tensor(need), self.cfg.tbptt)
        rows, at = torch.as_tensor(row, device=device), torch.as_tensor(before, device=device)
        return states[rows, at], states[rows, at + 1]


def check_partners(priors: PriorSetConfig, data: SrlData, seed: int, batches: int = 10) -> dict[str, float]:
    """Returns each pair condition's partner yield over ``batches`` trial batches; raises SrlError if a
    condition finds no partner at all (the prior set cannot train on this data)."""
    probe = PriorLoss(priors, data, np.random.default_rng([seed, 1]))
    batch = data.batch_size(priors.batch_size)
    found = {c: 0 for c in probe.conditions}
    for _ in range(batches):
        anchors = probe.rng.choice(data.memory.candidates, size=batch, replace=False)
        for c, ok in probe.partners(anchors)[1].items():
            found[c] += int(ok.sum())
    for condition, count in found.items():
        if count == 0:
            raise SrlError(f"prior set '{priors.name}': no anchor found a partner under condition '{condition}' "
                           f"({CONDITIONS[condition]}, eps={priors.eps}, kappa={priors.kappa}, mu={priors.mu}); "
                           "relax priors.eps/kappa/mu or use a continuous set such as priors=set3")
    return {c: n / (batches * batch) for c, n in found.items()}


def training_priors(priors: PriorSetConfig, sequence_length: int) -> PriorSetConfig:
    """The prior set with the batch size and lr actually trained with: for sequences longer than 16, both
    halved per doubling of the length (4.2.3)."""
    if not sequence_length:
        return priors
    batch, lr = sequence_schedule(sequence_length, priors.batch_size, priors.lr)
    return dataclasses.replace(priors, batch_size=batch, lr=lr)


def train_encoder(encoder: nn.Module, data: SrlData, priors: PriorSetConfig, seed: int,
                  on_epoch: Callable[[EpochLog], None] | None = None,
                  on_step: Callable[[int, int, dict[str, float]], None] | None = None,
                  on_state: Callable[[dict[str, Any]], None] | None = None,
                  resume: dict[str, Any] | None = None) -> list[EpochLog]:
    """Trains ``encoder`` in place for ``priors.epochs`` epochs; returns one EpochLog per epoch trained.

    After every epoch ``on_state`` gets what continuing needs besides the weights (the epoch, Adam's state,
    the NumPy and torch random states); given back as ``resume`` with the weights of that epoch loaded, the
    training goes on from the next epoch exactly as it would have without the stop.

    An epoch visits every sample with an o_{t+1} (and, for a recurrent encoder, its L-1 steps of context)
    once as anchor (in random order, last partial batch dropped). Sequences longer than 16 train with the
    smaller batch and lr of ``training_priors``; SequenceError if the data holds too few sequences. Raises
    SrlError before training if a pair condition finds no partner (``check_partners``),
    and DivergedError if the loss turns NaN or infinite (naming the prior that went first).
    """
    if encoder.recurrent != bool(data.sequence_length):
        raise ValueError("a recurrent encoder trains on SrlData with a sequence_length, any other without one")
    if priors.fit != "gradient":
        return _fit_without_gradient(encoder, data, priors, seed, on_epoch)
    if encoder.recurrent and priors.objective:
        raise ValueError("the other SRL methods (priors.objective) train non-recurrent encoders only")
    priors = training_priors(priors, data.sequence_length)
    if data.sequence_length:
        check_sequences(data.episode_end, head_context(data.sequence_length, data.sequences, data.burn_in) + 1,
                        priors.batch_size)
    check_partners(priors, data, seed)
    rng = np.random.default_rng(seed)
    methods = _method_heads(encoder, data, priors, resume)
    loss_fn = PriorLoss(priors, data, rng, methods)
    # foreach: one multi-tensor kernel per Adam operation instead of one per parameter; bit-identical.
    parameters = encoder.parameters() if methods is None else [*encoder.parameters(), *methods.parameters()]
    optimizer = torch.optim.Adam(parameters, lr=priors.lr, foreach=True)
    first = 1
    if resume is not None:
        optimizer.load_state_dict(resume["optimizer"])
        rng.bit_generator.state = resume["rng"]
        torch.set_rng_state(resume["torch_rng"])
        first = int(resume["epoch"]) + 1
    history: list[EpochLog] = []
    for epoch in range(first, priors.epochs + 1):
        log = _train_epoch(epoch, encoder, loss_fn, optimizer, on_step)
        history.append(log)
        if on_state is not None:
            heads = {} if methods is None else {"methods": {k: v.cpu() for k, v in methods.state_dict().items()}}
            on_state({"epoch": epoch, "optimizer": optimizer.state_dict(), "rng": rng.bit_generator.state,
                      "torch_rng": torch.get_rng_state(), **heads})
        if on_epoch is not None:
            on_epoch(log)
    return history


def _method_heads(encoder: nn.Module, data: SrlData, priors: PriorSetConfig,
                  resume: dict[str, Any] | None) -> MethodHeads | None:
    """Returns the other SRL methods' training-only heads (trained with the encoder, not in encoder.pt), with
    the weights of ``resume`` where given; None for a prior set without ``objective``."""
    if not priors.objective:
        return None
    methods = MethodHeads(priors.objective, encoder.spec, encoder.state_dim, int(data.action.shape[1]),
                          priors.vae_beta, priors.decoder_hidden, priors.model_hidden).to(data.camera.device)
    if resume is not None:
        methods.load_state_dict(resume["methods"])
    return methods


def _train_epoch(epoch: int, encoder: nn.Module, loss_fn: PriorLoss, optimizer: torch.optim.Optimizer,
                 on_step: Callable[[int, int, dict[str, float]], None] | None) -> EpochLog:
    """Returns the EpochLog of one epoch: every candidate once as anchor, in the order of ``loss_fn.rng``'s
    permutation, one Adam step per batch; ``on_step`` gets the running mean of each term after each step."""
    priors, data, methods = loss_fn.cfg, loss_fn.data, loss_fn.methods
    batch, steps_per_epoch = data.batch_size(priors.batch_size), data.steps_per_epoch(priors.batch_size)
    encoder.train()
    start = time.perf_counter()
    order = loss_fn.rng.permutation(data.memory.candidates)
    sums = {t.name: 0.0 for t in loss_fn.terms} | {term: 0.0 for term in (methods.weights if methods else {})}
    sums["total"] = 0.0
    found_epoch = {c: 0 for c in loss_fn.conditions}
    for step in range(steps_per_epoch):
        loss, values, found = _train_step(epoch, step, encoder, loss_fn, optimizer,
                                          order[step * batch:(step + 1) * batch])
        for c in loss_fn.conditions:
            found_epoch[c] += int(found[c].sum())
        for name, value in values.items():
            sums[name] += float(value.detach())
        sums["total"] += float(loss.detach())
        if on_step is not None:
            on_step(epoch, step + 1, {k: v / (step + 1) for k, v in sums.items()})
    return EpochLog(epoch, sums.pop("total") / steps_per_epoch, {k: v / steps_per_epoch for k, v in sums.items()},
                    {c: found_epoch[c] / (steps_per_epoch * batch) for c in loss_fn.conditions if c != "none"},
                    time.perf_counter() - start, steps_per_epoch)


def _train_step(epoch: int, step: int, encoder: nn.Module, loss_fn: PriorLoss, optimizer: torch.optim.Optimizer,
                anchors: np.ndarray) -> tuple[Tensor, dict[str, Tensor], dict[str, np.ndarray]]:
    """One Adam step on the batch ``anchors`` [B]: finds their partners, minimises the prior set's loss plus
    the L2 term; returns (that loss, {term: unweighted loss}, {condition: [B] bool, partner found})."""
    priors = loss_fn.cfg
    with record_function("srl.partners"):
        partners, found = loss_fn.partners(anchors)
    prior_loss, values = loss_fn(encoder, anchors, partners)
    with record_function("srl.l2"):
        loss = prior_loss + priors.l2_weight * l2_penalty(encoder) if priors.l2_weight else prior_loss
    if not torch.isfinite(loss):
        bad = next((n for n, v in values.items() if not torch.isfinite(v)), "the L2 term")
        raise DivergedError(f"the loss turned {loss.item()} at epoch {epoch}, step {step + 1}: prior "
                            f"'{bad}' diverged first; lower priors.lr (now {priors.lr}) or its weight")
    optimizer.zero_grad(set_to_none=True)
    with record_function("srl.backward"):
        loss.backward()
    with record_function("srl.optimizer"):
        optimizer.step()
    return loss, values, found


def _fit_without_gradient(encoder: nn.Module, data: SrlData, priors: PriorSetConfig, seed: int,
                          on_epoch: Callable[[EpochLog], None] | None) -> list[EpochLog]:
    """``fit`` pca: fits the PCA encoder to all of ``data``'s observations; random: leaves the encoder as
    initialised. Returns one EpochLog, numbered as the last epoch (the run is complete): the PCA's left-out
    variance per observation value as its loss, or no loss (NaN) for random weights."""
    start = time.perf_counter()
    terms = {}
    if priors.fit == "pca":
        terms["pca_residual_variance"] = fit_pca(encoder, data.observations, int(data.camera.shape[0]), seed)
    log = EpochLog(priors.epochs, sum(terms.values()) if terms else float("nan"), terms, {},
                   time.perf_counter() - start, 0)
    if on_epoch is not None:
        on_epoch(log)
    return [log]


@torch.no_grad()
def encode_dataset(encoder: nn.Module, data: SrlData, batch_size: int = 2048,
                   episodes_per_batch: int = 256) -> np.ndarray:
    """Returns the learned state of every sample, [N, state_dim] float32, in eval mode (no noise).

    A recurrent encoder computes each sample's state as at rollout: with ``context`` ``episode`` it runs
    through every episode from its start with the hidden state carried from step to step (each state has
    seen its whole episode so far); with ``window`` from the zero state over the sample's last L steps.
    """
    encoder.eval()
    n = data.camera.shape[0]
    if n == 0:
        return np.zeros((0, 0), np.float32)
    device = data.camera.device
    if not encoder.recurrent:
        out = []
        for start in range(0, n, batch_size):
            index = torch.arange(start, min(n, start + batch_size), device=device)
            out.append(encoder(data.observations(index)).float().cpu())
        return torch.cat(out).numpy()
    features = torch.cat([encoder.features(data.observations(torch.arange(a, min(n, a + batch_size), device=device)))
                          for a in range(0, n, batch_size)])
    ends = np.flatnonzero(data.episode_end)
    starts = np.concatenate([[0], ends[:-1] + 1])
    if encoder.context == "window":
        first = np.repeat(starts, ends - starts + 1)  # each sample's episode start
        return encoder.windows(features, torch.as_tensor(first, device=device)).float().cpu().numpy()
    states = torch.zeros(n, encoder.state_dim, device=device)
    for first in range(0, len(starts), episodes_per_batch):
        begin, stop = starts[first:first + episodes_per_batch], ends[first:first + episodes_per_batch] + 1
        lengths = stop - begin
        steps = np.arange(lengths.max())
        index = begin[:, None] + np.minimum(steps, lengths[:, None] - 1)  # past an episode's end: repeat (unused)
        out, _ = encoder.recur(features[torch.as_tensor(index, device=device)])
        valid = steps < lengths[:, None]
        states[torch.as_tensor(index[valid], device=device)] = out[torch.as_tensor(valid, device=device)]
    return states.float().cpu().numpy()
