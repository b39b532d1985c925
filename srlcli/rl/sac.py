"""Soft Actor-Critic with automatic entropy tuning (Haarnoja et al. 2018, "Soft Actor-Critic Algorithms and
Applications", algorithm 1), in one file beside DDPG: not the thesis's learner (``rl=sac``).

Read top to bottom: the actor is a Gaussian over pre-squash actions, squashed by tanh onto the action Box
(appendix C: the log-likelihood of the squashed action corrects for tanh); two critics Q1, Q2 and their Polyak
targets; the soft Bellman target eq. 3 with the smaller target value (clipped double Q, section 4) minus
alpha * log pi; the policy loss eq. 7 (the reparameterised action, alpha * log pi - min Q); the temperature
loss eq. 18 with the target entropy -dim(A). The caller takes its updates at the end of each episode, as for
DDPG, and acts with ``act(s, explore=True)``: a sample of the policy (its noise from torch's generator, which
checkpoints keep); ``explore=False`` is the deterministic policy tanh(mean) used by evaluation episodes.

The critics' and the actor's Adam steps and the Polyak update take DDPG's fast path (``rl.ddpg.adam_step``:
torch's private fused Adam kernel and foreach lerp called straight), and the temperature's the same arithmetic
as torch's single-tensor Adam without Optimizer.step's Python (``rl.ddpg.scalar_adam_step``) on its gradient
written down instead of taken by autograd; ``SAC(fast=False)`` takes autograd's gradient, the plain public
``opt.step()`` and one ``lerp_`` per parameter, to the same bits (tests/test_fast_paths.py).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
import torch
import torch.nn.functional as F
from torch import Tensor, nn

from srlcli.rl.ddpg import Critic, UpdateLog, adam_step, check_fast_kernels, mlp, polyak, run_mlp, scalar_adam_step

LOG_STD_MIN, LOG_STD_MAX = -20.0, 2.0  # the clamp of the policy's log standard deviation


class GaussianActor(nn.Module):
    """pi(.|s): a = centre + tanh(u) * half_range with u ~ N(mu(s), sigma(s)); one MLP gives mu and log sigma."""

    def __init__(self, state_dim: int, hidden: Sequence[int], low: Sequence[float], high: Sequence[float]):
        super().__init__()
        low_t, high_t = torch.tensor(low, dtype=torch.float32), torch.tensor(high, dtype=torch.float32)
        self.action_dim = len(low_t)
        self.net = mlp([state_dim, *hidden, 2 * self.action_dim])
        self.register_buffer("centre", (high_t + low_t) / 2)
        self.register_buffer("half_range", (high_t - low_t) / 2)

    def forward(self, s: Tensor) -> Tensor:
        """The deterministic action: centre + tanh(mu(s)) * half_range [B, A]."""
        mu, _ = run_mlp(self.net, s).chunk(2, dim=1)
        return self.centre + torch.tanh(mu) * self.half_range

    def sample(self, s: Tensor, log_prob: bool = True) -> tuple[Tensor, Tensor | None]:
        """A reparameterised sample of the policy and its log-likelihood: (a [B, A], log pi(a|s) [B]), with
        appendix C's correction for the squash. The likelihood is that of the normalised action tanh(u) in
        [-1, 1]^A, the action space of the paper's benchmarks (and of Stable-Baselines3's SAC), where its target
        entropy -dim(A) was chosen: in the rooms' own units (v in [0, 0.2], w in [-0.2, 0.2]) every entropy is
        log(0.1) + log(0.2) = -3.9 lower, the largest a squashed Gaussian can have is about 2 log 2 - 3.9 = -2.5,
        and a target of -2 could never be met: the temperature would grow without bound."""
        mu, log_std = run_mlp(self.net, s).chunk(2, dim=1)
        std = log_std.clamp(LOG_STD_MIN, LOG_STD_MAX).exp()
        eps = torch.randn(mu.shape).to(mu.device)  # torch's CPU generator: checkpoints keep its state
        u = mu + std * eps
        squashed = torch.tanh(u)
        if not log_prob:
            return self.centre + squashed * self.half_range, None
        # log N(u; mu, std) - sum log(d tanh(u) / d u), with d tanh(u) / d u = 1 - tanh(u)^2
        log_p = (-0.5 * eps.pow(2) - std.log() - 0.5 * math.log(2 * math.pi)).sum(dim=1)
        log_p = log_p - (2 * (math.log(2.0) - u - F.softplus(-2 * u))).sum(dim=1)
        return self.centre + squashed * self.half_range, log_p


class SAC:
    """The actor, two critics and their targets, the temperature alpha and their optimisers; ``update`` is one
    minibatch step of all four (eq. 5 for the critics, eq. 7 for the actor, eq. 18 for alpha, then the
    targets)."""

    explores_itself = True  # the loop adds no OU noise: exploration is the policy's own sampling

    def __init__(self, state_dim: int, hidden: Sequence[int], low: Sequence[float], high: Sequence[float],
                 gamma: float, rho: float, lr_critic: float, lr_actor: float, lr_alpha: float, alpha_init: float,
                 target_entropy: float | None = None, device: torch.device | str = "cpu", fast: bool = True):
        """``rho``: Polyak (tau = 1 - rho; the paper's tau 0.005 is rho 0.995). ``target_entropy``: None for the
        paper's -dim(A). ``fast``: as DDPG's (module doc)."""
        check_fast_kernels(fast, "SAC")
        self.fast = fast
        if alpha_init <= 0 or lr_alpha <= 0:
            raise ValueError(f"alpha_init and lr_alpha must be > 0, got {alpha_init}, {lr_alpha}")
        self.gamma, self.rho, self.device = gamma, rho, torch.device(device)
        k = len(low)
        self.target_entropy = float(-k if target_entropy is None else target_entropy)
        self.actor = GaussianActor(state_dim, hidden, low, high).to(self.device)
        self.critic = Critic(state_dim, hidden, k).to(self.device)
        self.critic2 = Critic(state_dim, hidden, k).to(self.device)
        self.critic_target = Critic(state_dim, hidden, k).to(self.device)
        self.critic2_target = Critic(state_dim, hidden, k).to(self.device)
        for net, target in ((self.critic, self.critic_target), (self.critic2, self.critic2_target)):
            target.load_state_dict(net.state_dict())
            for p in target.parameters():
                p.requires_grad_(False)
        self.log_alpha = torch.tensor(math.log(alpha_init), dtype=torch.float32, device=self.device,
                                      requires_grad=True)
        self._critic_params = [*self.critic.parameters(), *self.critic2.parameters()]
        self._actor_params = list(self.actor.parameters())
        self.critic_opt = torch.optim.Adam(self._critic_params, lr=lr_critic, fused=True)
        self.actor_opt = torch.optim.Adam(self._actor_params, lr=lr_actor, fused=True)
        self.alpha_opt = torch.optim.Adam([self.log_alpha], lr=lr_alpha)
        self._targets = [*self.critic_target.parameters(), *self.critic2_target.parameters()]
        self._sources = [*self.critic.parameters(), *self.critic2.parameters()]
        self._one = torch.ones((), dtype=torch.float32, device=self.device)  # d loss / d loss; Adam step increment
        self.low = np.asarray(low, np.float32)
        self.high = np.asarray(high, np.float32)

    @property
    def alpha(self) -> float:
        return float(self.log_alpha.detach().exp())

    @torch.inference_mode()
    def act(self, s: np.ndarray, noise: np.ndarray | None = None, explore: bool = True) -> tuple[np.ndarray, float]:
        """Returns (a, min(Q1, Q2)(s, a)) for one state: a sample of the policy, or with ``explore=False`` its
        deterministic action. ``noise`` is DDPG's argument and is refused here (SAC explores by sampling)."""
        if noise is not None:
            raise ValueError("SAC explores by sampling its policy: it takes no action noise")
        st = torch.as_tensor(s, dtype=torch.float32, device=self.device).unsqueeze(0)
        a = self.actor.sample(st, log_prob=False)[0] if explore else self.actor(st)
        q = torch.minimum(self.critic(st, a), self.critic2(st, a))
        return np.clip(a[0].cpu().numpy(), self.low, self.high), float(q[0])

    def update(self, batch: tuple[np.ndarray, ...]) -> UpdateLog:
        """One minibatch step: both critics on the soft Bellman residual, the actor on alpha * log pi - min Q,
        alpha on eq. 18, then the targets."""
        s, a, r, s2, terminal = (torch.as_tensor(x, device=self.device) for x in batch)
        alpha = self.log_alpha.detach().exp()
        with torch.no_grad():
            a2, log_p2 = self.actor.sample(s2)
            q2 = torch.minimum(self.critic_target(s2, a2), self.critic2_target(s2, a2)) - alpha * log_p2
            y = r + self.gamma * (1.0 - terminal) * q2
        critic_loss = F.mse_loss(self.critic(s, a), y) + F.mse_loss(self.critic2(s, a), y)
        adam_step(critic_loss, self.critic_opt, self._critic_params, self._one, self.fast, "SAC")

        a_new, log_p = self.actor.sample(s)
        q_new = torch.minimum(self.critic(s, a_new), self.critic2(s, a_new))
        actor_loss = (alpha * log_p - q_new).mean()
        adam_step(actor_loss, self.actor_opt, self._actor_params, self._one, self.fast, "SAC")  # critics: none

        # eq. 18, J(alpha) = E[-alpha (log pi + H)], with log alpha as the variable (alpha stays positive): its
        # gradient -(E[log pi] + H), written down on the fast path, autograd's on the plain one (the same bits)
        entropy_gap = log_p.detach().mean() + self.target_entropy
        if self.fast:
            alpha_grad = -entropy_gap
        else:
            (alpha_grad,) = torch.autograd.grad(-self.log_alpha * entropy_gap, [self.log_alpha])
        scalar_adam_step(alpha_grad, self.alpha_opt, self.log_alpha, self.fast, "SAC")

        self.soft_update()
        return UpdateLog(critic_loss.item(), actor_loss.item())

    def soft_update(self) -> None:
        """theta' <- rho * theta' + (1 - rho) * theta, for both target critics."""
        polyak(self._targets, self._sources, self.rho, self.fast)

    def state_dict(self) -> dict[str, Any]:
        names = ("actor", "critic", "critic2", "critic_target", "critic2_target", "critic_opt", "actor_opt",
                 "alpha_opt")
        return {**{name: getattr(self, name).state_dict() for name in names}, "log_alpha": self.log_alpha.detach()}

    def load_state_dict(self, d: dict[str, Any]) -> None:
        for name, value in d.items():
            if name == "log_alpha":
                with torch.no_grad():
                    self.log_alpha.copy_(value)
            else:
                getattr(self, name).load_state_dict(value)

