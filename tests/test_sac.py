"""Soft Actor-Critic (rl=sac; Haarnoja et al. 2018, "Soft Actor-Critic Algorithms and Applications"): the squashed
Gaussian's likelihood (appendix C), the temperature's loss (eq. 18), the soft Bellman target (eq. 3 with the
smaller of two target critics), and evaluation episodes that leave training as it was."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
import torch
from conftest import ok
from torch import distributions as D

from srlcli.config import compose_config
from srlcli.rl.sac import SAC, GaussianActor
from srlcli.schema import TrainRlConfig, to_object, validate_train_rl

LOW, HIGH = [0.0, -1.0], [0.2, 1.0]  # the rooms' (v, w) limits: v in [0, v_max], w in [-w_max, w_max]


def test_the_squashed_gaussians_likelihood_is_appendix_cs():
    # appendix C: log pi(a|s) = log mu(u|s) - sum log(1 - tanh(u)^2), the density of the normalised action tanh(u)
    # in [-1, 1]^A (the paper's action space, where its target entropy -dim(A) is meant); torch's own transformed
    # distribution computes the same density
    torch.manual_seed(0)
    actor = GaussianActor(5, [16], LOW, HIGH)
    s = torch.randn(64, 5)
    torch.manual_seed(1)
    a, log_p = actor.sample(s)
    mu, log_std = actor.net(s).chunk(2, dim=1)
    dist = D.TransformedDistribution(D.Independent(D.Normal(mu, log_std.clamp(-20, 2).exp()), 1),
                                     [D.TanhTransform()])
    normalised = (a - actor.centre) / actor.half_range
    expected = dist.log_prob(normalised.clamp(-1 + 1e-6, 1 - 1e-6))
    ok_rows = ((a > torch.tensor(LOW) + 1e-4) & (a < torch.tensor(HIGH) - 1e-4)).all(dim=1)  # tanh's atanh is exact
    torch.testing.assert_close(log_p[ok_rows], expected[ok_rows], rtol=1e-3, atol=1e-3)
    assert ((a >= torch.tensor(LOW)) & (a <= torch.tensor(HIGH))).all()
    assert torch.allclose(actor(s), actor.centre + torch.tanh(mu) * actor.half_range)  # the deterministic action


def _agent(**kw) -> SAC:
    torch.manual_seed(0)
    args = dict(gamma=0.99, rho=0.995, lr_critic=3e-4, lr_actor=3e-4, lr_alpha=1e-2, alpha_init=1.0)
    return SAC(4, [32, 32], LOW, HIGH, **(args | kw))


def _batch(n: int = 64) -> tuple[np.ndarray, ...]:
    rng = np.random.default_rng(0)
    s = rng.standard_normal((n, 4)).astype(np.float32)
    a = rng.uniform(LOW, HIGH, (n, 2)).astype(np.float32)
    return s, a, rng.standard_normal(n).astype(np.float32), rng.standard_normal((n, 4)).astype(np.float32), \
        (rng.random(n) < 0.1).astype(np.float32)


@pytest.mark.parametrize("target, direction", [(50.0, 1), (-50.0, -1)])
def test_the_temperature_follows_eq_18_towards_the_target_entropy(target, direction):
    # J(alpha) = E[-alpha (log pi + H_target)]: an entropy below the target raises alpha, above it lowers alpha
    agent = _agent(target_entropy=target)
    for _ in range(20):
        agent.update(_batch())
    assert np.sign(np.log(agent.alpha)) == direction


def test_the_critics_learn_the_soft_bellman_target_of_the_smaller_target_critic():
    agent = _agent()
    s, a, r, s2, terminal = (torch.as_tensor(x) for x in _batch())
    torch.manual_seed(5)
    a2, log_p2 = agent.actor.sample(s2)
    with torch.no_grad():
        q_next = torch.minimum(agent.critic_target(s2, a2), agent.critic2_target(s2, a2)) - agent.alpha * log_p2
        y = r + 0.99 * (1 - terminal) * q_next
        expected = ((agent.critic(s, a) - y) ** 2).mean() + ((agent.critic2(s, a) - y) ** 2).mean()
    torch.manual_seed(5)  # the update draws the same a' first
    log = agent.update(tuple(x.numpy() for x in (s, a, r, s2, terminal)))
    assert log.critic_loss == pytest.approx(float(expected), rel=1e-5)
    assert log.actor_loss is not None and np.isfinite(log.actor_loss)


def test_sac_takes_no_action_noise_and_acts_deterministically_when_asked():
    agent = _agent()
    s = np.zeros(4, np.float32)
    with pytest.raises(ValueError, match="takes no action noise"):
        agent.act(s, np.zeros(2))
    a1, a2 = agent.act(s, explore=False)[0], agent.act(s, explore=False)[0]
    assert np.array_equal(a1, a2) and (a1 >= LOW).all() and (a1 <= HIGH).all()
    torch.manual_seed(0)
    assert not np.array_equal(agent.act(s)[0], agent.act(s)[0])  # a sample of the policy


def test_rl_sac_is_the_papers_defaults_beside_the_thesiss_ddpg():
    sac = to_object(compose_config("train_rl", ["state=gt", "rl=sac"]), TrainRlConfig).rl
    assert (sac.algorithm, sac.batch_size, sac.replay_size, sac.lr_actor, sac.lr_critic, sac.lr_alpha) == \
        ("sac", 256, 1_000_000, 3e-4, 3e-4, 3e-4)
    assert (sac.rho, sac.gamma, sac.hidden, sac.target_entropy, sac.critics) == (0.995, 0.99, [256, 256], None, 2)
    ddpg = to_object(compose_config("train_rl", ["state=gt"]), TrainRlConfig).rl
    assert (ddpg.algorithm, ddpg.batch_size, ddpg.lr_actor) == ("ddpg", 64, 1e-4)  # the thesis's, unchanged
    assert compose_config("train_rl", ["state=gt", "rl=sac"]).run == "gt-sac-target0-seed0"
    assert compose_config("train_rl", ["state=gt"]).run == "gt-target0-seed0"


@pytest.mark.parametrize("room", ["small_square", "u_shape", "detour", "t_maze"])
def test_rl_recommended_is_one_setting_for_every_room(room):
    # SAC at the paper's defaults on the path distance, collisions charged as time-outs, a gated reverse
    # curriculum over 300 episodes in every room (t_maze, which draws its target per episode, walks back from each
    # episode's target)
    cfg = to_object(compose_config("train_rl", ["state=gt", "rl=recommended", f"env={room}"]), TrainRlConfig)
    validate_train_rl(cfg)
    rl = cfg.rl
    assert (rl.algorithm, rl.lr_actor, rl.batch_size, rl.episodes) == ("sac", 3e-4, 256, 500)
    assert (rl.reward.distance, rl.reward.collision, rl.evaluation.every) == ("path", "timeout", 50)
    assert (rl.start_curriculum, rl.curriculum_gate) == (300, 0.8)
    assert compose_config("train_rl", ["state=gt", "rl=recommended", f"env={room}"]).run == \
        "gt-recommended-target0-seed0"


@pytest.mark.slow
@pytest.mark.parametrize("learner", ["ddpg", "sac"])
def test_evaluation_episodes_leave_the_training_episodes_as_they_were(srl, tmp_path, learner):
    args = ["state=gt", "rl.episodes=6", "env.max_steps=30", "rl.batch_size=16", "env=t_maze",
            *(["rl=sac"] if learner == "sac" else [])]  # t_maze: the env draws a target per episode
    run = f"outputs/t_maze/rl/gt-{'sac-' if learner == 'sac' else ''}target0-seed0"
    plain, evaluated, random = (tmp_path / n for n in ("plain", "evaluated", "random"))
    for folder, extra in ((plain, ["rl.evaluation.episodes=0"]),
                          (evaluated, ["rl.evaluation.every=2", "rl.evaluation.episodes=3"]),
                          (random, ["rl.evaluation.every=2", "rl.evaluation.episodes=3",
                                    "rl.evaluation.starts=random"])):
        folder.mkdir()
        ok(srl("train-rl", *args, *extra, cwd=folder))
    ep = {f: pd.read_csv(f / run / "episodes.csv").drop(columns="seconds") for f in (plain, evaluated, random)}
    pd.testing.assert_frame_equal(ep[plain], ep[evaluated])
    pd.testing.assert_frame_equal(ep[plain], ep[random])
    assert not (plain / run / "evaluation.csv").exists()
    ev = pd.read_csv(evaluated / run / "evaluation.csv")
    assert ev["after"].tolist() == [2, 4, 6] and (ev["episodes"] == 3).all() and ev["success"].between(0, 1).all()
    assert [len(o.split()) for o in ev["outcomes"]] == [3, 3, 3]
    far = pd.read_csv(random / run / "evaluation.csv")
    assert far["after"].tolist() == [2, 4, 6] and (far["mean_steps"] != ev["mean_steps"]).any()  # other starts
    metrics = ok(srl("evaluate", "state=gt", "env=t_maze", "what=rl", f"learner={learner}", cwd=evaluated))
    assert "gt" in metrics.stderr
    import json

    final = json.loads((evaluated / run / "metrics.json").read_text())["evaluation"]
    assert final["after"] == 6 and final["success"] == ev["success"].iloc[-1]
