"""Robotic priors as loss functions, one per equation of the thesis (3.2.1, 3.2.2, 5.2.2, appendix D).

Notation as in the thesis: s1 = phi(o_t1), s1_next = phi(o_t1+1), likewise s2 for the partner t2;
a1, a2 the actions; r1 = r_t1+1, r2 = r_t2+1 the rewards that followed them; dr1 = Delta r_t1 = r_t1+1 - r_t1.
All tensors have the pair index on axis 0: states [B, d], actions [B, 2], rewards [B].

A conditional prior is an expectation *given* its condition: the function computes the condition
itself and averages over the pairs that satisfy it (zero if none do). Pair sampling (``pairing.py``)
finds partners that satisfy the condition, so almost every pair counts.
"""

from __future__ import annotations

from collections.abc import Callable

import torch
from torch import Tensor


def _norm(x: Tensor) -> Tensor:
    """||x|| over the last axis, with a zero-safe gradient (sqrt'(0) is infinite)."""
    return torch.sqrt((x * x).sum(dim=-1) + 1e-12)


def _sq_norm(x: Tensor) -> Tensor:
    return (x * x).sum(dim=-1)


def _masked_mean(values: Tensor, mask: Tensor) -> Tensor:
    """E[values | mask]: the mean over pairs where mask holds, 0 (with a gradient path) if none do."""
    mask = mask.to(values.dtype)
    return (values * mask).sum() / mask.sum().clamp(min=1.0)


def _similarity(s1: Tensor, s2: Tensor) -> Tensor:
    """e^{-||s2 - s1||^2}: near 1 for pairs that are close in state space."""
    return torch.exp(-_sq_norm(s2 - s1))


# -- temporal coherence --------------------------------------------------------------------------------
def temporal_coherence(s1: Tensor, s1_next: Tensor) -> Tensor:
    """Eq. 3.1 (also D.1): E[||Delta s_t||^2]."""
    return _sq_norm(s1_next - s1).mean()


def temporal_coherence_continuous(s1: Tensor, s1_next: Tensor, a1: Tensor, alpha: float) -> Tensor:
    """Eq. 3.11: E[(||Delta s_t|| e^{-alpha ||a_t||})^2]."""
    return ((_norm(s1_next - s1) * torch.exp(-alpha * _norm(a1))) ** 2).mean()


# -- proportionality -----------------------------------------------------------------------------------
def _proportionality_terms(s1: Tensor, s1_next: Tensor, s2: Tensor, s2_next: Tensor) -> Tensor:
    return (_norm(s2_next - s2) - _norm(s1_next - s1)) ** 2


def proportionality_action(s1: Tensor, s1_next: Tensor, s2: Tensor, s2_next: Tensor, a1: Tensor, a2: Tensor,
                           eps: float) -> Tensor:
    """Eq. 3.8: E[(||Delta s_t2|| - ||Delta s_t1||)^2 | ||a_t1 - a_t2|| < eps]."""
    return _masked_mean(_proportionality_terms(s1, s1_next, s2, s2_next), _norm(a1 - a2) < eps)


def proportionality_reward(s1: Tensor, s1_next: Tensor, s2: Tensor, s2_next: Tensor, dr1: Tensor, dr2: Tensor,
                           kappa: float) -> Tensor:
    """Eq. 3.5: E[(||Delta s_t2|| - ||Delta s_t1||)^2 | |Delta r_t1 - Delta r_t2| < kappa]."""
    return _masked_mean(_proportionality_terms(s1, s1_next, s2, s2_next), (dr1 - dr2).abs() < kappa)


def proportionality_continuous(s1: Tensor, s1_next: Tensor, s2: Tensor, s2_next: Tensor, a1: Tensor, a2: Tensor,
                               beta: float) -> Tensor:
    """Eq. 3.12: E[(||Delta s_t2|| - ||Delta s_t1||)^2 e^{-beta ||a_t1 - a_t2||^2}]."""
    return (_proportionality_terms(s1, s1_next, s2, s2_next) * torch.exp(-beta * _sq_norm(a1 - a2))).mean()


def proportionality_continuous_reward(s1: Tensor, s1_next: Tensor, s2: Tensor, s2_next: Tensor, dr1: Tensor,
                                      dr2: Tensor, beta: float) -> Tensor:
    """Set 4 (4.1.1): eq. 3.12 with e^{-beta ||Delta r_t1 - Delta r_t2||^2} as the weight."""
    return (_proportionality_terms(s1, s1_next, s2, s2_next) * torch.exp(-beta * (dr1 - dr2) ** 2)).mean()


def proportionality_unconditioned(s1: Tensor, s1_next: Tensor, s2: Tensor, s2_next: Tensor) -> Tensor:
    """Eq. D.2: E[(||Delta s_t2|| - ||Delta s_t1||)^2] over any pairs."""
    return _proportionality_terms(s1, s1_next, s2, s2_next).mean()


# -- causality -----------------------------------------------------------------------------------------
def causality_action_reward(s1: Tensor, s2: Tensor, a1: Tensor, a2: Tensor, r1: Tensor, r2: Tensor, eps: float,
                            mu: float) -> Tensor:
    """Eq. 3.9: E[e^{-||s_t2 - s_t1||^2} | ||a_t1 - a_t2|| < eps, |r_t1+1 - r_t2+1| > mu]."""
    return _masked_mean(_similarity(s1, s2), (_norm(a1 - a2) < eps) & ((r1 - r2).abs() > mu))


def causality_continuous_reward(s1: Tensor, s2: Tensor, a1: Tensor, a2: Tensor, r1: Tensor, r2: Tensor,
                                beta: float) -> Tensor:
    """Eq. 3.14: E[e^{-||s_t2 - s_t1||^2} e^{-beta ||a_t1 - a_t2||^2} |r_t1+1 - r_t2+1|]."""
    return (_similarity(s1, s2) * torch.exp(-beta * _sq_norm(a1 - a2)) * (r1 - r2).abs()).mean()


def causality_continuous(s1: Tensor, s2: Tensor, a1: Tensor, a2: Tensor, beta: float) -> Tensor:
    """Eq. 5.1 (sets 3 and 4): E[e^{-||s_t2 - s_t1||^2} e^{-beta ||a_t1 - a_t2||^2}]."""
    return (_similarity(s1, s2) * torch.exp(-beta * _sq_norm(a1 - a2))).mean()


def causality_unconditioned(s1: Tensor, s2: Tensor) -> Tensor:
    """Eq. D.4: E[e^{-||s_t2 - s_t1||^2}] over any pairs."""
    return _similarity(s1, s2).mean()


# -- repeatability -------------------------------------------------------------------------------------
def _repeatability_terms(s1: Tensor, s1_next: Tensor, s2: Tensor, s2_next: Tensor) -> Tensor:
    return _similarity(s1, s2) * _sq_norm((s2_next - s2) - (s1_next - s1))


def repeatability_action(s1: Tensor, s1_next: Tensor, s2: Tensor, s2_next: Tensor, a1: Tensor, a2: Tensor,
                         eps: float) -> Tensor:
    """Eq. 3.10: E[e^{-||s_t2 - s_t1||^2} ||Delta s_t2 - Delta s_t1||^2 | ||a_t1 - a_t2|| < eps]."""
    return _masked_mean(_repeatability_terms(s1, s1_next, s2, s2_next), _norm(a1 - a2) < eps)


def repeatability_reward(s1: Tensor, s1_next: Tensor, s2: Tensor, s2_next: Tensor, dr1: Tensor, dr2: Tensor,
                         kappa: float) -> Tensor:
    """Eq. 3.6: E[e^{-||s_t2 - s_t1||^2} ||Delta s_t2 - Delta s_t1||^2 | |Delta r_t1 - Delta r_t2| < kappa]."""
    return _masked_mean(_repeatability_terms(s1, s1_next, s2, s2_next), (dr1 - dr2).abs() < kappa)


def repeatability_continuous(s1: Tensor, s1_next: Tensor, s2: Tensor, s2_next: Tensor, a1: Tensor, a2: Tensor,
                             beta: float) -> Tensor:
    """Eq. 3.13: E[e^{-||s_t2 - s_t1||^2} ||Delta s_t2 - Delta s_t1||^2 e^{-beta ||a_t1 - a_t2||^2}]."""
    return (_repeatability_terms(s1, s1_next, s2, s2_next) * torch.exp(-beta * _sq_norm(a1 - a2))).mean()


def repeatability_continuous_reward(s1: Tensor, s1_next: Tensor, s2: Tensor, s2_next: Tensor, dr1: Tensor,
                                    dr2: Tensor, beta: float) -> Tensor:
    """Set 4 (4.1.1): eq. 3.13 with e^{-beta ||Delta r_t1 - Delta r_t2||^2} as the weight."""
    return (_repeatability_terms(s1, s1_next, s2, s2_next) * torch.exp(-beta * (dr1 - dr2) ** 2)).mean()


def repeatability_unconditioned(s1: Tensor, s1_next: Tensor, s2: Tensor, s2_next: Tensor) -> Tensor:
    """Eq. D.3: E[e^{-||s_t2 - s_t1||^2} ||Delta s_t2 - Delta s_t1||^2] over any pairs."""
    return _repeatability_terms(s1, s1_next, s2, s2_next).mean()


# Which partner each prior needs: the condition its pairs are sampled under (``pairing.CONDITIONS``).
# Keyed on srlcli.schema.PRIOR_NAMES, in its order (tests/test_layout.py).
PRIORS: dict[str, tuple[Callable[..., Tensor], str]] = {
    "temporal_coherence": (temporal_coherence, "none"),
    "temporal_coherence_continuous": (temporal_coherence_continuous, "none"),
    "proportionality_action": (proportionality_action, "action"),
    "proportionality_reward": (proportionality_reward, "reward_variation"),
    "proportionality_continuous": (proportionality_continuous, "none"),
    "proportionality_continuous_reward": (proportionality_continuous_reward, "none"),
    "proportionality_unconditioned": (proportionality_unconditioned, "none"),
    "causality_action_reward": (causality_action_reward, "action_reward"),
    "causality_continuous_reward": (causality_continuous_reward, "none"),
    "causality_continuous": (causality_continuous, "none"),
    "causality_unconditioned": (causality_unconditioned, "none"),
    "repeatability_action": (repeatability_action, "action"),
    "repeatability_reward": (repeatability_reward, "reward_variation"),
    "repeatability_continuous": (repeatability_continuous, "none"),
    "repeatability_continuous_reward": (repeatability_continuous_reward, "none"),
    "repeatability_unconditioned": (repeatability_unconditioned, "none"),
}
