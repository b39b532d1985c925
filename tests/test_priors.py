"""Each prior against a tiny batch worked out by hand (2 pairs, 2-D states)."""

from __future__ import annotations

import math

import pytest
import torch

from srlcli.srl import priors as P

# Pair 0: Delta s1 = (3, 4), |.| = 5; Delta s2 = (0, 1), |.| = 1; s2 - s1 = 0; a1 - a2 = (0, -0.005).
# Pair 1: Delta s1 = (0, 1), |.| = 1; Delta s2 = (0, 2), |.| = 2; s2 - s1 = (0, 1); a1 - a2 = (0.2, 0.1).
S1 = torch.tensor([[0.0, 0.0], [1.0, 0.0]])
S1_NEXT = torch.tensor([[3.0, 4.0], [1.0, 1.0]])
S2 = torch.tensor([[0.0, 0.0], [1.0, 1.0]])
S2_NEXT = torch.tensor([[0.0, 1.0], [1.0, 3.0]])
A1 = torch.tensor([[0.1, 0.0], [0.2, 0.1]])
A2 = torch.tensor([[0.1, 0.005], [0.0, 0.0]])
R1 = torch.tensor([1.0, -0.5])  # |r1 - r2| = 0.5, 0.05
R2 = torch.tensor([0.5, -0.45])
DR1 = torch.tensor([0.0, 0.5])  # |dr1 - dr2| = 0.005, 0.4
DR2 = torch.tensor([0.005, 0.1])
PAIR = dict(s1=S1, s1_next=S1_NEXT, s2=S2, s2_next=S2_NEXT)
BETA = 10.0
W_A = (math.exp(-BETA * 0.005**2), math.exp(-BETA * 0.05))  # e^{-beta ||a1 - a2||^2}
W_DR = (math.exp(-BETA * 0.005**2), math.exp(-BETA * 0.4**2))  # e^{-beta (dr1 - dr2)^2}
SIM = (1.0, math.exp(-1.0))  # e^{-||s2 - s1||^2}
PROP = (16.0, 1.0)  # (|Delta s2| - |Delta s1|)^2
REP = (18.0 * SIM[0], 1.0 * SIM[1])  # SIM * ||Delta s2 - Delta s1||^2 with Delta s2 - Delta s1 = (-3, -3), (0, 1)


def close(value: torch.Tensor, expected: float):
    assert float(value) == pytest.approx(expected, rel=1e-5, abs=1e-7)


def test_temporal_coherence_eq_3_1():
    close(P.temporal_coherence(S1, S1_NEXT), (25 + 1) / 2)


def test_temporal_coherence_continuous_eq_3_11():
    alpha = 2.0
    norm_a1 = (0.1, math.sqrt(0.2**2 + 0.1**2))
    expected = ((5 * math.exp(-alpha * norm_a1[0])) ** 2 + (1 * math.exp(-alpha * norm_a1[1])) ** 2) / 2
    close(P.temporal_coherence_continuous(S1, S1_NEXT, A1, alpha=alpha), expected)


def test_proportionality_priors_eqs_3_8_3_5_3_12_set4_D2():
    close(P.proportionality_action(**PAIR, a1=A1, a2=A2, eps=0.01), 16.0)  # only pair 0 has ||da|| < eps
    close(P.proportionality_reward(**PAIR, dr1=DR1, dr2=DR2, kappa=0.01), 16.0)  # only pair 0 has |ddr| < kappa
    close(P.proportionality_continuous(**PAIR, a1=A1, a2=A2, beta=BETA), (PROP[0] * W_A[0] + PROP[1] * W_A[1]) / 2)
    close(P.proportionality_continuous_reward(**PAIR, dr1=DR1, dr2=DR2, beta=BETA),
          (PROP[0] * W_DR[0] + PROP[1] * W_DR[1]) / 2)
    close(P.proportionality_unconditioned(**PAIR), (16 + 1) / 2)


def test_causality_priors_eqs_3_9_3_14_5_1_D4():
    pair = dict(s1=S1, s2=S2, a1=A1, a2=A2)
    # Pair 0: ||da|| = 0.005 < eps and |dr| = 0.5 > mu; pair 1 fails the action condition.
    close(P.causality_action_reward(**pair, r1=R1, r2=R2, eps=0.01, mu=0.1), SIM[0])
    close(P.causality_action_reward(**pair, r1=R1, r2=R2, eps=0.01, mu=0.6), 0.0)  # now pair 0 fails |dr| > mu
    close(P.causality_continuous_reward(**pair, r1=R1, r2=R2, beta=BETA),
          (SIM[0] * W_A[0] * 0.5 + SIM[1] * W_A[1] * 0.05) / 2)
    close(P.causality_continuous(**pair, beta=BETA), (SIM[0] * W_A[0] + SIM[1] * W_A[1]) / 2)
    close(P.causality_unconditioned(S1, S2), (SIM[0] + SIM[1]) / 2)


def test_repeatability_priors_eqs_3_10_3_6_3_13_set4_D3():
    close(P.repeatability_action(**PAIR, a1=A1, a2=A2, eps=0.01), REP[0])
    close(P.repeatability_reward(**PAIR, dr1=DR1, dr2=DR2, kappa=0.01), REP[0])
    close(P.repeatability_continuous(**PAIR, a1=A1, a2=A2, beta=BETA), (REP[0] * W_A[0] + REP[1] * W_A[1]) / 2)
    close(P.repeatability_continuous_reward(**PAIR, dr1=DR1, dr2=DR2, beta=BETA),
          (REP[0] * W_DR[0] + REP[1] * W_DR[1]) / 2)
    close(P.repeatability_unconditioned(**PAIR), (REP[0] + REP[1]) / 2)


def test_conditional_prior_with_no_satisfying_pair_is_zero_not_nan():
    value = P.proportionality_action(**PAIR, a1=A1, a2=A2 + 1.0, eps=0.01)
    assert float(value) == 0.0


def test_continuous_priors_match_conditional_ones_where_the_weight_saturates():
    torch.manual_seed(0)
    s = {k: torch.randn(64, 5) for k in ("s1", "s1_next", "s2", "s2_next")}
    a1 = torch.rand(64, 2)
    same = torch.arange(64) % 2 == 0  # half the pairs share their action exactly, half are far apart
    a2 = torch.where(same[:, None], a1, a1 + 1.0)
    share = same.float().mean()
    # Identical actions: weight e^0 = 1, the pair counts fully; far actions with a huge beta: weight -> 0,
    # the pair drops out as if it failed the condition. Mean over all pairs = share x conditional mean.
    for continuous, conditional in ((P.proportionality_continuous, P.proportionality_action),
                                    (P.repeatability_continuous, P.repeatability_action)):
        cont = continuous(**s, a1=a1, a2=a2, beta=1e6)
        cond = conditional(**s, a1=a1, a2=a2, eps=0.01)
        assert float(cont) == pytest.approx(float(share * cond), rel=1e-5)
    cont = P.causality_continuous(s["s1"], s["s2"], a1, a2, beta=1e6)
    r1, r2 = torch.zeros(64), torch.ones(64)  # every pair satisfies |r1 - r2| > mu
    cond = P.causality_action_reward(s["s1"], s["s2"], a1, a2, r1, r2, eps=0.01, mu=0.1)
    assert float(cont) == pytest.approx(float(share * cond), rel=1e-5)
    # With all actions equal, the continuous priors are the unconditioned ones (appendix D).
    assert float(P.proportionality_continuous(**s, a1=a1, a2=a1, beta=BETA)) == pytest.approx(
        float(P.proportionality_unconditioned(**s)), rel=1e-6)
    assert float(P.temporal_coherence_continuous(s["s1"], s["s1_next"], a1, alpha=0.0)) == pytest.approx(
        float(P.temporal_coherence(s["s1"], s["s1_next"])), rel=1e-5)


def test_priors_have_finite_gradients_when_the_state_does_not_move():
    s1 = torch.zeros(4, 5, requires_grad=True)
    a = torch.zeros(4, 2)
    loss = (P.temporal_coherence_continuous(s1, s1 * 1.0, a, alpha=2.0)
            + P.proportionality_continuous(s1, s1 * 1.0, s1, s1 * 1.0, a, a, beta=BETA)
            + P.repeatability_continuous(s1, s1 * 1.0, s1, s1 * 1.0, a, a, beta=BETA))
    loss.backward()
    assert torch.isfinite(s1.grad).all()


def test_every_prior_names_its_equation_and_uses_thesis_argument_names():
    allowed = {"s1", "s1_next", "s2", "s2_next", "a1", "a2", "r1", "r2", "dr1", "dr2",
               "eps", "kappa", "mu", "alpha", "beta"}
    for name, (fn, condition) in P.PRIORS.items():
        assert fn.__name__ == name
        assert "Eq." in fn.__doc__ or "Set 4" in fn.__doc__, name
        assert set(fn.__code__.co_varnames[: fn.__code__.co_argcount]) <= allowed, name
        assert condition in ("none", "action", "action_reward", "reward_variation")
