"""DDPG as the thesis runs it (2.1.3, 4.2.1), in one file: networks, replay memory, noise schedule, update.

Read top to bottom: the actor maps a state to (v, w) inside the room's limits (sigmoid * zeta for v,
tanh * w_max for w), or, in a gym task, to any Box action (tanh onto each dimension's [low, high]); the
critic maps (state, action) to a Q-value; both have target copies moved by
Polyak averaging with rho. The critic loss is eq. 4.2, masking terminal transitions only (a time-out
still bootstraps). The caller takes one minibatch update per environment step, at the end of the episode.

Beside the thesis's DDPG, TD3's three changes (Fujimoto et al. 2018, "Addressing function approximation error
in actor-critic methods"), each off by default: two critics whose smaller target value eq. 4.2 bootstraps from
(``critics=2``), the actor and the targets moved once every ``policy_delay`` critic updates, and clipped
Gaussian noise on the target action (``target_noise``, per unit of half the action range).

The Adam step and the Polyak update call torch's private kernels straight (``FAST_KERNELS``): for networks this
small Optimizer.step's Python costs as much as the kernel. ``DDPG(fast=False)`` takes the plain public path
instead, ``opt.step()`` and one ``lerp_`` per parameter, to the same bits (tests/test_fast_paths.py holds them
equal); the fast path is the default, and refuses to start where torch no longer has its kernels.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import torch
import torch.nn.functional as F
from torch import Tensor, nn


def mlp(sizes: Sequence[int]) -> nn.Sequential:
    """Linear layers of ``sizes`` with ReLU between them (none after the last). The net also keeps its layers'
    (weight, bias) pairs in order as ``linears``, for ``run_mlp``: the same Parameter objects, which moving the
    net to a device and loading a state dict change in place."""
    layers: list[nn.Module] = []
    for i, (n_in, n_out) in enumerate(zip(sizes[:-1], sizes[1:], strict=True)):
        layers.append(nn.Linear(n_in, n_out))
        if i < len(sizes) - 2:
            layers.append(nn.ReLU())
    net = nn.Sequential(*layers)
    net.linears = tuple((layer.weight, layer.bias) for layer in layers if isinstance(layer, nn.Linear))
    return net


def run_mlp(net: nn.Sequential, x: Tensor) -> Tensor:
    """``net(x)`` for an ``mlp``, layer by layer through F.linear and relu: the same kernels, so the same bits,
    without nn.Module's call machinery around every layer (several microseconds each, as much as a one-row
    layer computes) nor its attribute lookups (the pairs of ``net.linears``). The ReLU runs in place on the
    linear's fresh output (which autograd does not keep): one activation less to allocate and pull through the
    cache per layer."""
    *hidden, (weight, bias) = net.linears
    for w, b in hidden:
        x = torch.relu_(F.linear(x, w, b))
    return F.linear(x, weight, bias)


class Actor(nn.Module):
    """pi(s) -> (v, w): v = sigmoid(.) * v_max in [0, v_max], w = tanh(.) * w_max in [-w_max, w_max]."""

    def __init__(self, state_dim: int, hidden: Sequence[int], v_max: float, w_max: float):
        super().__init__()
        self.net = mlp([state_dim, *hidden, 2])
        self.register_buffer("scale", torch.tensor([v_max, w_max], dtype=torch.float32))

    def forward(self, s: Tensor) -> Tensor:
        out = run_mlp(self.net, s)
        return torch.stack([torch.sigmoid(out[:, 0]), torch.tanh(out[:, 1])], dim=1) * self.scale


class BoxActor(nn.Module):
    """pi(s) -> a in a Box: each dimension tanh(.) mapped linearly onto [low, high] (a gym task's actions)."""

    def __init__(self, state_dim: int, hidden: Sequence[int], low: Sequence[float], high: Sequence[float]):
        super().__init__()
        low_t, high_t = torch.tensor(low, dtype=torch.float32), torch.tensor(high, dtype=torch.float32)
        self.net = mlp([state_dim, *hidden, len(low_t)])
        self.register_buffer("centre", (high_t + low_t) / 2)
        self.register_buffer("half_range", (high_t - low_t) / 2)

    def forward(self, s: Tensor) -> Tensor:
        return self.centre + torch.tanh(run_mlp(self.net, s)) * self.half_range


HEADS = ("navigation", "box")  # Actor's (v, w) heads for the rooms; BoxActor's for a gym task


def make_actor(state_dim: int, hidden: Sequence[int], low: Sequence[float], high: Sequence[float],
               heads: str = "navigation") -> nn.Module:
    """The actor for an action space [low, high]: the thesis's (v, w) heads (low = (0, -w_max), high = (v_max,
    w_max)) or tanh heads onto any Box."""
    if heads == "navigation":
        if len(low) != 2 or low[0] != 0 or low[1] != -high[1]:
            raise ValueError(f"the (v, w) heads need low = (0, -w_max), got low {list(low)}, high {list(high)}")
        return Actor(state_dim, hidden, high[0], high[1])
    if heads == "box":
        return BoxActor(state_dim, hidden, low, high)
    raise ValueError(f"heads must be one of {', '.join(HEADS)}, got {heads!r}")


class Critic(nn.Module):
    """Q(s, a) -> one value per row."""

    def __init__(self, state_dim: int, hidden: Sequence[int], action_dim: int = 2):
        super().__init__()
        self.net = mlp([state_dim + action_dim, *hidden, 1])

    def forward(self, s: Tensor, a: Tensor) -> Tensor:
        return run_mlp(self.net, torch.cat([s, a], dim=1)).squeeze(1)


class ReplayMemory:
    """A FIFO of (s, a, r, s', terminal) in a preallocated array; the oldest transition goes first.

    One transition is one row of ``data`` (s, a, r, s', terminal side by side); ``s``, ``a``, ``r``, ``s2`` and
    ``terminal`` are views of its columns. A minibatch is then one gather of rows: drawn at random after an
    update has pushed the memory out of the cache, separate arrays cost five cache misses per transition.
    """

    def __init__(self, capacity: int, state_dim: int, action_dim: int = 2):
        self.capacity = capacity
        d, k = state_dim, action_dim
        self.data = np.zeros((capacity, 2 * d + k + 2), np.float32)
        self.columns = (slice(0, d), slice(d, d + k), d + k, slice(d + k + 1, 2 * d + k + 1), 2 * d + k + 1)
        self.s, self.a, self.r, self.s2, self.terminal = (self.data[:, c] for c in self.columns)
        self.size = 0
        self.next = 0

    def __len__(self) -> int:
        return self.size

    def add(self, s: np.ndarray, a: np.ndarray, r: float, s2: np.ndarray, terminal: bool) -> None:
        i = self.next
        self.s[i], self.a[i], self.r[i], self.s2[i], self.terminal[i] = s, a, r, s2, float(terminal)
        self.next = (i + 1) % self.capacity
        self.size = min(self.size + 1, self.capacity)

    def clear(self) -> None:
        self.size = self.next = 0

    def sample(self, batch: int, rng: np.random.Generator) -> tuple[np.ndarray, ...]:
        """Returns ``batch`` transitions drawn uniformly with replacement: (s, a, r, s', terminal)."""
        return self._split(self.data[rng.integers(0, self.size, size=batch)])

    def batches(self, count: int, batch: int, rng: np.random.Generator) -> Iterator[tuple[np.ndarray, ...]]:
        """``count`` minibatches, the very ones ``count`` calls of ``sample`` would draw, from one draw of indices
        and one gather: numpy's bounded integers come off the generator in order whatever the call's size, and
        an update between two calls of ``sample`` leaves numpy's code and the memory cold (~0.1 ms a call)."""
        for rows in self.data[rng.integers(0, self.size, size=(count, batch))]:
            yield self._split(rows)

    def _split(self, rows: np.ndarray) -> tuple[np.ndarray, ...]:
        return tuple(np.ascontiguousarray(rows[:, c]) for c in self.columns)

    def state_dict(self) -> dict[str, Any]:
        n = self.size
        order = (np.arange(n) + (self.next if n == self.capacity else 0)) % self.capacity  # oldest first
        return {"capacity": self.capacity, "s": self.s[order], "a": self.a[order], "r": self.r[order],
                "s2": self.s2[order], "terminal": self.terminal[order]}

    def load_state_dict(self, d: dict[str, Any]) -> None:
        n = len(d["r"])
        self.clear()
        for name in ("s", "a", "r", "s2", "terminal"):
            getattr(self, name)[:n] = d[name]
        self.size, self.next = n, n % self.capacity


def linear_sigma(episode: int, sigma_max: float, sigma_min: float, decay_episodes: int) -> float:
    """The OU sigma of ``episode`` (0-based, counted from the last restart): sigma_max at episode 0, falling
    linearly to sigma_min at episode decay_episodes - 1, sigma_min after."""
    if decay_episodes <= 1:
        return sigma_min
    frac = min(episode / (decay_episodes - 1), 1.0)
    return sigma_max + frac * (sigma_min - sigma_max)


@dataclass
class UpdateLog:
    critic_loss: float  # eq. 4.2's loss, summed over the critics where there are two
    actor_loss: float | None  # None on an update that left the actor alone (policy_delay > 1)


# The private torch kernels the fast path calls (torch.optim's own fused Adam and foreach ops use them).
FAST_KERNELS = ("_foreach_add_", "_fused_adam_", "_foreach_lerp_")


def check_fast_kernels(fast: bool, learner: str) -> None:
    """Raises RuntimeError where ``fast`` is asked for and torch lacks one of ``FAST_KERNELS``: no quiet fallback,
    since the two paths are only known equal where tests/test_fast_paths.py has run on this torch."""
    missing = [name for name in FAST_KERNELS if not hasattr(torch, name)] if fast else []
    if missing:
        raise RuntimeError(f"torch {torch.__version__} has no {', '.join('torch.' + n for n in missing)}: "
                           f"{learner}'s fast path cannot run; pass {learner}(fast=False) for the plain optimizer "
                           "step and check tests/test_fast_paths.py")


def adam_step(loss: Tensor, opt: torch.optim.Adam, params: list[Tensor], one: Tensor, fast: bool,
              learner: str) -> None:
    """Gradients of ``loss`` for ``params`` only, then one step of ``opt`` (a fused Adam over ``params``) on them.
    ``one``: a float32 scalar 1 on the parameters' device.

    With ``fast`` False: ``opt.step()`` on the gradients put in ``.grad``, torch's public path.

    ``opt.step()`` with fused=True comes down to two calls: add 1 to each parameter's step count, then the fused
    Adam kernel on the optimiser's own state. Making them here skips Optimizer.step's per-call Python (hooks,
    profiler labels, regrouping the tensors, a scalar wrapped per step count), which costs as much as the kernel
    for networks this small; the kernel and its arguments are the same, so are the bits. The gradients go to the
    kernel straight from autograd.grad, never through ``.grad``. ``opt`` keeps the state (its state_dict and
    checkpoints are unchanged) and makes its first step itself, which creates it.
    """
    grads = torch.autograd.grad(loss, params, one)  # d loss / d loss = 1: no new ones tensor
    if not fast or not opt.state:
        for p, g in zip(params, grads, strict=True):
            p.grad = g
        opt.step()
        for p in params:
            p.grad = None
        return
    group, state = opt.param_groups[0], [opt.state[p] for p in params]
    steps = [s["step"] for s in state]
    try:
        torch._foreach_add_(steps, [one] * len(steps))
        torch._fused_adam_(params, list(grads), [s["exp_avg"] for s in state], [s["exp_avg_sq"] for s in state],
                           [], steps, amsgrad=group["amsgrad"], lr=group["lr"], beta1=group["betas"][0],
                           beta2=group["betas"][1], weight_decay=group["weight_decay"], eps=group["eps"],
                           maximize=group["maximize"], grad_scale=None, found_inf=None)
    except TypeError as e:  # a private kernel whose signature changed in a torch upgrade
        raise RuntimeError(f"torch {torch.__version__}'s private Adam kernels changed: {learner}'s fast path "
                           f"cannot run; pass {learner}(fast=False) for the plain optimizer step") from e


@torch.no_grad()
def polyak(targets: list[Tensor], sources: list[Tensor], rho: float, fast: bool) -> None:
    """theta' <- rho * theta' + (1 - rho) * theta for each target parameter: one private foreach lerp over all,
    or with ``fast`` False one public ``lerp_`` per parameter, the same bits."""
    if fast:
        torch._foreach_lerp_(targets, sources, 1.0 - rho)
        return
    for target, source in zip(targets, sources, strict=True):
        target.lerp_(source, 1.0 - rho)


def scalar_adam_step(grad: Tensor, opt: torch.optim.Adam, param: Tensor, fast: bool, learner: str) -> None:
    """One step of ``opt``, torch's default (single-tensor, unfused) Adam over the one scalar ``param``, on its
    gradient ``grad``. With ``fast`` False: ``opt.step()``.

    For one scalar, Optimizer.step's Python (hooks, grouping, the per-group dispatch) costs ten times the
    arithmetic. The fast path makes the same tensor operations as torch.optim.adam._single_tensor_adam does for
    ``opt``'s options (no weight decay, amsgrad, maximize, capturable or differentiable, which ``SAC`` never
    sets: any other is refused), in the same order and with the same Python-float bias corrections, so the bits
    are the same; tests/test_fast_paths.py holds them equal. ``opt`` makes its first step itself."""
    if not fast or not opt.state:
        param.grad = grad
        opt.step()
        param.grad = None
        return
    group, state = opt.param_groups[0], opt.state[param]
    if any(group[k] for k in ("weight_decay", "amsgrad", "maximize", "capturable", "differentiable", "foreach",
                              "fused")):
        raise RuntimeError(f"{learner}'s scalar Adam step follows torch's plain single-tensor Adam only; pass "
                           f"{learner}(fast=False) for an optimiser with other options")
    beta1, beta2 = group["betas"]
    with torch.no_grad():
        state["step"] += 1
        state["exp_avg"].lerp_(grad, 1 - beta1)
        state["exp_avg_sq"].mul_(beta2).addcmul_(grad, grad, value=1 - beta2)
        step = state["step"].item()
        denom = (state["exp_avg_sq"].sqrt() / (1 - beta2 ** step) ** 0.5).add_(group["eps"])
        param.addcdiv_(state["exp_avg"], denom, value=-(group["lr"] / (1 - beta1 ** step)))


class DDPG:
    """Actor, critic, their targets and optimisers; ``update`` is one minibatch step of both."""

    def __init__(self, state_dim: int, hidden: Sequence[int], low: Sequence[float], high: Sequence[float],
                 gamma: float, rho: float, lr_critic: float, lr_actor: float, device: torch.device | str = "cpu",
                 heads: str = "navigation", critics: int = 1, policy_delay: int = 1, target_noise: float = 0.0,
                 target_noise_clip: float = 0.5, fast: bool = True):
        """``low``, ``high``: the action limits, (0, -w_max) and (v_max, w_max) for the thesis's (v, w) heads.
        ``critics``, ``policy_delay``, ``target_noise`` and ``target_noise_clip``: TD3's changes (module doc);
        1, 1 and 0 are the thesis's DDPG. ``fast``: the Adam step and the Polyak update through torch's private
        kernels (``FAST_KERNELS``); False for the plain public ``opt.step()`` and ``lerp_``, the same bits."""
        check_fast_kernels(fast, "DDPG")
        self.fast = fast
        if critics not in (1, 2) or policy_delay < 1 or target_noise < 0 or target_noise_clip < 0:
            raise ValueError(f"critics must be 1 or 2, policy_delay >= 1, target noise and its clip >= 0; got "
                             f"{critics}, {policy_delay}, {target_noise}, {target_noise_clip}")
        self.gamma, self.rho, self.device = gamma, rho, torch.device(device)
        self.policy_delay, self.target_noise, self.target_noise_clip = policy_delay, target_noise, target_noise_clip
        self.updates = 0  # minibatch updates taken; the actor steps on every policy_delay-th, from the first
        k = len(low)
        self.actor = make_actor(state_dim, hidden, low, high, heads).to(self.device)
        self.critic = Critic(state_dim, hidden, k).to(self.device)
        self.actor_target = make_actor(state_dim, hidden, low, high, heads).to(self.device)
        self.critic_target = Critic(state_dim, hidden, k).to(self.device)
        # TD3's second critic and its target, made after the thesis's networks: their initial weights stay as
        # they were for a given seed
        self.critic2 = Critic(state_dim, hidden, k).to(self.device) if critics == 2 else None
        self.critic2_target = Critic(state_dim, hidden, k).to(self.device) if critics == 2 else None
        pairs = [(self.actor, self.actor_target), (self.critic, self.critic_target)]
        if self.critic2 is not None:
            pairs.append((self.critic2, self.critic2_target))
        for net, target in pairs:
            target.load_state_dict(net.state_dict())
            for p in target.parameters():
                p.requires_grad_(False)
        # Parameter lists made once: an update is ~50 small kernels, so rebuilding them each time shows.
        self._critic_params = list(self.critic.parameters())
        if self.critic2 is not None:
            self._critic_params += list(self.critic2.parameters())  # one optimiser: the summed loss splits exactly
        self._actor_params = list(self.actor.parameters())  # the actor step's only gradient targets
        self.critic_opt = torch.optim.Adam(self._critic_params, lr=lr_critic, fused=True)
        self.actor_opt = torch.optim.Adam(self._actor_params, lr=lr_actor, fused=True)
        self._targets = [p for _, target in pairs for p in target.parameters()]
        self._sources = [p for net, _ in pairs for p in net.parameters()]
        self._one = torch.ones((), dtype=torch.float32, device=self.device)  # d loss / d loss; Adam step increment
        self.low = np.asarray(low, np.float32)
        self.high = np.asarray(high, np.float32)
        self._low_t = torch.as_tensor(self.low, device=self.device)
        self._high_t = torch.as_tensor(self.high, device=self.device)
        self._half_range = (self._high_t - self._low_t) / 2

    @torch.inference_mode()  # no autograd bookkeeping at all: cheaper than no_grad for a one-row forward
    def act(self, s: np.ndarray, noise: np.ndarray | None = None) -> tuple[np.ndarray, float]:
        """Returns (clip(pi(s) + noise, limits), Q(s, pi(s))) for one state."""
        st = torch.as_tensor(s, dtype=torch.float32, device=self.device).unsqueeze(0)
        a = self.actor(st)
        q = self.critic(st, a)
        action = a[0].cpu().numpy()
        if noise is not None:
            action = action + noise.astype(np.float32)
        return np.clip(action, self.low, self.high), float(q[0])

    def critic_targets(self, r: Tensor, s2: Tensor, terminal: Tensor) -> Tensor:
        """Eq. 4.2's target y = r + gamma * (1 - d) * Q'(s', pi'(s')); d = 1 only for a terminal s'. With TD3's
        changes: Q' the smaller of the two target critics, and pi'(s') plus clipped noise, kept in the limits."""
        with torch.no_grad():
            a2 = self.target_action(s2)
            q2 = self.critic_target(s2, a2)
            if self.critic2_target is not None:
                q2 = torch.minimum(q2, self.critic2_target(s2, a2))
            return r + self.gamma * (1.0 - terminal) * q2

    def target_action(self, s2: Tensor) -> Tensor:
        """pi'(s'), plus TD3's target policy smoothing where target_noise > 0: Gaussian noise of that sigma,
        clipped at target_noise_clip, times half the action range, the sum kept in the action limits. The noise
        is drawn on the CPU from torch's generator, which checkpoints keep."""
        a2 = self.actor_target(s2)
        if self.target_noise == 0:
            return a2
        eps = (torch.randn(a2.shape) * self.target_noise).clamp_(-self.target_noise_clip, self.target_noise_clip)
        return torch.minimum(torch.maximum(a2 + eps.to(self.device) * self._half_range, self._low_t), self._high_t)

    def update(self, batch: tuple[np.ndarray, ...]) -> UpdateLog:
        """One minibatch step: critic on eq. 4.2, then actor on -Q(s, pi(s)), then both targets (the actor and
        the targets on every policy_delay-th update only)."""
        s, a, r, s2, terminal = (torch.as_tensor(x, device=self.device) for x in batch)
        y = self.critic_targets(r, s2, terminal)
        # mean((Q - y)^2): one autograd node instead of three, the same float32 bits forward and backward.
        critic_loss = F.mse_loss(self.critic(s, a), y)
        if self.critic2 is not None:
            critic_loss = critic_loss + F.mse_loss(self.critic2(s, a), y)
        self._step(critic_loss, self.critic_opt, self._critic_params)

        actor_step = self.updates % self.policy_delay == 0
        self.updates += 1
        if not actor_step:
            return UpdateLog(critic_loss.item(), None)
        actor_loss = -self.critic(s, self.actor(s)).mean()
        self._step(actor_loss, self.actor_opt, self._actor_params)  # the critic's weights get no gradient

        self.soft_update()
        return UpdateLog(critic_loss.item(), actor_loss.item())

    def _step(self, loss: Tensor, opt: torch.optim.Adam, params: list[Tensor]) -> None:
        adam_step(loss, opt, params, self._one, self.fast, "DDPG")

    def soft_update(self) -> None:
        """theta' <- rho * theta' + (1 - rho) * theta, for both target networks."""
        polyak(self._targets, self._sources, self.rho, self.fast)

    def state_dict(self) -> dict[str, Any]:
        names = ["actor", "critic", "actor_target", "critic_target", "critic_opt", "actor_opt"]
        if self.critic2 is not None:
            names += ["critic2", "critic2_target"]
        d: dict[str, Any] = {name: getattr(self, name).state_dict() for name in names}
        if self.policy_delay > 1:  # where the delay counts from (the thesis's DDPG needs no count)
            d["updates"] = self.updates
        return d

    def load_state_dict(self, d: dict[str, Any]) -> None:
        for name, value in d.items():
            if name == "updates":
                self.updates = int(value)
            else:
                getattr(self, name).load_state_dict(value)
