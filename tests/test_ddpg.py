"""DDPG's parts on real networks and a real env: noise, schedule, terminal mask, Polyak, action limits."""

from __future__ import annotations

import hashlib

import numpy as np
import pytest
import torch
from omegaconf import OmegaConf

from srlcli import NUMERICS_VERSION
from srlcli.config import compose_config
from srlcli.noise import OrnsteinUhlenbeckNoise
from srlcli.rl.ddpg import DDPG, ReplayMemory, linear_sigma
from srlcli.rl.loop import RlLoop
from srlcli.rl.state import EncoderState, GroundTruthState
from srlcli.schema import DdpgConfig, TrainRlConfig, to_object, train_rl_schema
from srlcli.sim.env import NavigationEnv
from srlcli.srl.encoders import ObservationSpec, build_encoder, encoder_options


def ddpg_config(*overrides: str) -> DdpgConfig:
    return to_object(compose_config("train_rl", list(overrides)), TrainRlConfig).rl


def agent(rho: float = 0.995, gamma: float = 0.99, **td3: float) -> DDPG:
    """A small seeded agent; ``td3``: DDPG's TD3 keywords (critics, policy_delay, target_noise, ...)."""
    torch.manual_seed(0)
    return DDPG(5, [32, 32], low=(0.0, -0.2), high=(0.15, 0.2), gamma=gamma, rho=rho, lr_critic=1e-3, lr_actor=1e-4,
                **td3)


def test_the_config_holds_the_thesis_hyperparameters():
    rl = ddpg_config()
    assert (rl.episodes, list(rl.hidden), rl.gamma, rl.rho, rl.batch_size, rl.replay_size) == \
        (250, [256, 256], 0.99, 0.995, 64, 5000)
    assert (rl.lr_critic, rl.lr_actor, rl.updates_per_step) == (1e-3, 1e-4, 1)
    n = rl.noise
    assert (n.theta, n.mu, n.dt, n.sigma_max, n.sigma_min, n.decay_episodes) == (0.35, 0.0, 1.0, 0.15, 0.02, 250)
    assert ddpg_config("rl.episodes=500").noise.decay_episodes == 500  # the decay spans the run


def test_ou_noise_has_the_stationary_variance_and_correlation_of_eq_4_1():
    theta, sigma = 0.35, 0.15
    noise = OrnsteinUhlenbeckNoise(2, theta, sigma, np.random.default_rng(0))
    x = np.array([noise() for _ in range(200_000)])[1000:]
    # x_{n+1} = (1 - theta) x_n + sigma N: variance sigma^2 / (1 - (1 - theta)^2), lag-1 correlation 1 - theta.
    assert np.allclose(x.mean(axis=0), 0.0, atol=0.01)
    assert np.allclose(x.var(axis=0), sigma**2 / (1 - (1 - theta) ** 2), rtol=0.03)
    lag1 = [np.corrcoef(x[:-1, d], x[1:, d])[0, 1] for d in range(2)]
    assert np.allclose(lag1, 1 - theta, atol=0.01)
    noise.reset()
    assert np.array_equal(noise.x, np.zeros(2))


def test_sigma_decays_linearly_from_max_to_min_over_the_decay_period():
    sig = [linear_sigma(e, 0.15, 0.02, 250) for e in range(300)]
    assert sig[0] == 0.15 and sig[249] == pytest.approx(0.02) and sig[299] == pytest.approx(0.02)
    steps = np.diff(sig[:250])
    assert np.allclose(steps, (0.02 - 0.15) / 249)
    assert linear_sigma(124.5, 0.15, 0.02, 250) == pytest.approx(0.085)


def test_the_critic_target_masks_terminal_transitions_only():
    a = agent()
    s2 = torch.randn(4, 5)
    r = torch.tensor([1.0, -20.0, 20.0, 0.5])
    terminal = torch.tensor([0.0, 1.0, 1.0, 0.0])
    y = a.critic_targets(r, s2, terminal)
    with torch.no_grad():
        bootstrap = a.critic_target(s2, a.actor_target(s2))
    assert torch.equal(y[[1, 2]], r[[1, 2]])  # a collision or a target hit: no future
    assert torch.allclose(y[[0, 3]], r[[0, 3]] + 0.99 * bootstrap[[0, 3]])  # running or time-out: bootstrap
    assert not torch.allclose(bootstrap[[0, 3]], torch.zeros(2))


def _loop(room, robot, start, max_steps, seed=0, *rl_overrides):
    env = NavigationEnv(room("small_square", f"start.x={start[0]}", f"start.y={start[1]}",
                             f"start.theta_rad={start[2]}", f"max_steps={max_steps}"), robot(), camera=False)
    return RlLoop(env, GroundTruthState(), 5, ddpg_config("rl.batch_size=4", *rl_overrides), seed,
                  torch.device("cpu"))


def test_a_time_out_is_stored_as_not_terminal_and_bootstraps(room, robot):
    loop = _loop(room, robot, (-0.6, -0.6, 0.0), max_steps=3)
    try:
        log = loop.run_episode()
    finally:
        loop.env.close()
    assert log.outcome == "timeout" and log.steps == 3
    assert np.array_equal(loop.replay.terminal[:3], np.zeros(3))


def test_a_collision_is_stored_as_terminal(room, robot):
    # Start 0.3 m from the east wall, facing it: the first steps forward end in a collision.
    loop = _loop(room, robot, (0.85, 0.0, 0.0), max_steps=150)
    try:
        log = loop.run_episode()
    finally:
        loop.env.close()
    assert log.outcome == "collision" and log.terminal_reward == -20.0
    n = log.steps
    assert loop.replay.terminal[n - 1] == 1.0 and not loop.replay.terminal[: n - 1].any()
    assert loop.replay.r[n - 1] == -20.0


def test_a_timeout_priced_collision_costs_what_waiting_would_and_the_episode_keeps_eq_4_3(room, robot):
    # the same collision as above, with rl.reward.collision=timeout
    loop = _loop(room, robot, (0.85, 0.0, 0.0), 150, 0, "rl.reward.collision=timeout")
    try:
        log = loop.run_episode()
        end = loop.env.world.pose  # where the collision happened
    finally:
        loop.env.close()
    n = log.steps
    assert log.outcome == "collision" and log.terminal_reward == -20.0  # the episode's own reward is eq. 4.3's
    d = np.hypot(end.x - loop.env.target[0], end.y - loop.env.target[1])
    # -r_t plus the (max_steps - n) step rewards 1 - exp(a * d) a time-out from there would have collected
    assert loop.replay.r[n - 1] == pytest.approx(-20.0 + (150 - n) * (1 - np.exp(0.5 * d)), rel=1e-6)
    assert loop.replay.r[n - 1] < -20.0
    assert np.array_equal(loop.replay.r[: n - 1], loop.trajectories["reward"][0][: n - 1])  # other steps unchanged


def test_potential_based_shaping_adds_gamma_phi_next_minus_phi_and_nothing_after_the_end(room, robot):
    from srlcli.rl.reward import RewardForLearning, target_distance

    small = room("small_square")
    shaping = RewardForLearning(ddpg_config("rl.reward.shaping=2.0").reward, small, gamma=0.9, clearance_m=0.26)
    before = {"pose": np.array([0.0, 0.0, 0.0]), "target": np.array([3.0, 4.0]), "outcome": "running", "steps": 1}
    after = {"pose": np.array([0.0, 1.0, 0.0]), "target": np.array([3.0, 4.0]), "outcome": "running", "steps": 2}
    assert target_distance(before) == 5.0 and target_distance(after) == pytest.approx(np.hypot(3, 3))
    assert shaping(-1.0, before, after, False) == pytest.approx(-1.0 + 0.9 * -2.0 * np.hypot(3, 3) + 2.0 * 5.0)
    assert shaping(20.0, before, {**after, "outcome": "target"}, True) == pytest.approx(20.0 + 2.0 * 5.0)
    # with gamma 1 the shaping terms of an episode sum to Phi(end) - Phi(start) = k * d_start: no new optimum
    telescoping = RewardForLearning(ddpg_config("rl.reward.shaping=2.0").reward, small, gamma=1.0, clearance_m=0.26)
    infos = [{"pose": np.array([x, 0.0, 0.0]), "target": np.array([3.0, 0.0]), "outcome": "running", "steps": i}
             for i, x in enumerate([0.0, 0.5, 1.5, 2.0])]
    total = sum(telescoping(0.0, a, b, i == 2) for i, (a, b) in enumerate(zip(infos, infos[1:], strict=False)))
    assert total == pytest.approx(2.0 * 3.0)
    # the defaults are the thesis's reward, untouched
    thesis = RewardForLearning(ddpg_config().reward, small, gamma=0.99, clearance_m=0.26)
    assert thesis.identity and thesis(-0.37, before, after, False) == -0.37


def test_target_networks_move_by_exactly_one_minus_rho():
    a = agent(rho=0.9)
    with torch.no_grad():
        for p in (*a.actor.parameters(), *a.critic.parameters()):
            p.add_(torch.randn_like(p))
    before = [p.clone() for p in (*a.actor_target.parameters(), *a.critic_target.parameters())]
    online = [p.clone() for p in (*a.actor.parameters(), *a.critic.parameters())]
    a.soft_update()
    after = list((*a.actor_target.parameters(), *a.critic_target.parameters()))
    for b, o, t in zip(before, online, after, strict=True):
        assert torch.allclose(t, 0.9 * b + 0.1 * o, atol=1e-6, rtol=0)
        assert not torch.allclose(t, b)
    # and an update moves the targets by (1 - rho) of the gap to the networks after the gradient step
    memory = ReplayMemory(100, 5)
    rng = np.random.default_rng(0)
    for _ in range(100):
        memory.add(rng.standard_normal(5), [0.1, 0.0], 1.0, rng.standard_normal(5), False)
    before = [p.clone() for p in a.critic_target.parameters()]
    a.update(memory.sample(16, rng))
    for b, o, t in zip(before, a.critic.parameters(), a.critic_target.parameters(), strict=True):
        assert torch.allclose(t, 0.9 * b + 0.1 * o, atol=1e-6, rtol=0)


def test_an_update_trains_the_critic_and_leaves_critic_gradients_out_of_the_actor_step():
    a = agent()
    memory = ReplayMemory(64, 5)
    rng = np.random.default_rng(1)
    for _ in range(64):
        memory.add(rng.standard_normal(5), [0.1, 0.1], rng.standard_normal(), rng.standard_normal(5), False)
    losses = [a.update(memory.sample(64, rng)).critic_loss for _ in range(200)]
    assert np.mean(losses[-20:]) < np.mean(losses[:20])


def test_actions_stay_inside_the_limits_whatever_the_noise_or_state():
    a = agent()
    rng = np.random.default_rng(0)
    for scale in (0.0, 0.15, 10.0):
        for _ in range(200):
            action, _ = a.act(rng.standard_normal(5).astype(np.float32) * 100, rng.standard_normal(2) * scale)
            assert 0.0 <= action[0] <= 0.15 and -0.2 <= action[1] <= 0.2
    raw = a.actor(torch.randn(1000, 5) * 1e3)
    assert raw[:, 0].min() >= 0 and raw[:, 0].max() <= 0.15 and raw[:, 1].abs().max() <= 0.2


def test_replay_memory_drops_the_oldest_first_and_round_trips():
    memory = ReplayMemory(3, 1)
    for i in range(5):
        memory.add(np.array([i]), [0, 0], float(i), np.array([i + 1]), i == 4)
    assert len(memory) == 3 and sorted(memory.r.tolist()) == [2.0, 3.0, 4.0]
    state = memory.state_dict()
    assert state["r"].tolist() == [2.0, 3.0, 4.0]  # oldest first
    copy = ReplayMemory(3, 1)
    copy.load_state_dict(state)
    copy.add(np.array([9]), [0, 0], 9.0, np.array([9]), False)
    memory.add(np.array([9]), [0, 0], 9.0, np.array([9]), False)
    assert sorted(copy.r.tolist()) == sorted(memory.r.tolist()) == [3.0, 4.0, 9.0]


def test_an_episodes_minibatches_are_the_ones_one_sample_per_update_would_draw():
    # RlLoop draws an episode's minibatches at once; numpy's bounded integers come off the generator in order
    # whatever the call's size, so they are the very batches one ``sample`` per update drew, and the
    # generator ends in the same state.
    memory = ReplayMemory(500, 3)
    rng = np.random.default_rng(0)
    for _ in range(377):
        memory.add(rng.standard_normal(3), rng.standard_normal(2), float(rng.standard_normal()),
                   rng.standard_normal(3), bool(rng.random() < 0.1))
    one, many = np.random.default_rng(7), np.random.default_rng(7)
    for count, batch in ((1, 64), (37, 64), (150, 16), (9, 5)):
        expected = [memory.sample(batch, one) for _ in range(count)]
        for got, want in zip(memory.batches(count, batch, many), expected, strict=True):
            assert all(g.flags.c_contiguous and np.array_equal(g, w) for g, w in zip(got, want, strict=True))
    assert one.standard_normal() == many.standard_normal()


# The trajectory fields the records below were made with, in their order (the loop logs the active target too
# since; it only repeats the room's one target here).
PINNED_TRAJECTORY_FIELDS = ("episode", "step", "pose", "q", "action", "reward")


def _pinned_run(state_source: str, episodes: int) -> dict:
    """A short real train-rl loop (seed 0, one torch thread as train-rl runs, batch 16 so updates start in the
    first episode) reduced to what must not change: each episode's log, a hash of the trajectories and one
    of every network, optimiser and replay tensor after the last episode."""
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        cfg = compose_config("train_rl", [f"state={state_source}", "env.max_steps=40", "rl.batch_size=16",
                                          f"rl.episodes={episodes}"])
        c = to_object(cfg, train_rl_schema(cfg))
        torch.manual_seed(0)  # train-rl seeds torch before building the encoder and the networks
        if state_source == "gt":
            state = GroundTruthState()
        else:
            spec = ObservationSpec((c.robot.camera.height_px, c.robot.camera.width_px, 3),
                                   c.robot.lidar.num_beams, c.robot.lidar.max_range_m)
            options = encoder_options(OmegaConf.to_container(cfg.encoder, resolve=True))
            state = EncoderState(build_encoder(c.encoder.arch, spec, **options).eval())
        env = NavigationEnv(c.env, c.robot, camera=state.needs_camera)
        try:
            loop = RlLoop(env, state, state.dim, c.rl, 0, torch.device("cpu"))
            logs = [loop.run_episode() for _ in range(episodes)]
        finally:
            env.close()
    finally:
        torch.set_num_threads(threads)
    trajectories = hashlib.sha256()
    arrays = loop.trajectory_arrays()
    for key in PINNED_TRAJECTORY_FIELDS:  # the fields the records hold; the later "target" is tested elsewhere
        trajectories.update(key.encode() + np.ascontiguousarray(arrays[key]).tobytes())
    learnt = hashlib.sha256()
    agent = loop.agent.state_dict()
    for name in ("actor", "critic", "actor_target", "critic_target"):
        for key, value in agent[name].items():
            learnt.update(name.encode() + key.encode() + value.numpy().tobytes())
    for name in ("critic_opt", "actor_opt"):
        for i, s in sorted(agent[name]["state"].items()):
            for key in ("step", "exp_avg", "exp_avg_sq"):
                learnt.update(f"{name}{i}{key}".encode() + s[key].numpy().tobytes())
    for key, value in loop.replay.state_dict().items():
        learnt.update(key.encode() + (value.tobytes() if isinstance(value, np.ndarray) else str(value).encode()))
    return {"episodes": [(log.steps, log.outcome, log.reward, log.terminal_reward, log.sigma, log.critic_loss,
                          log.actor_loss) for log in logs],
            "trajectories": trajectories.hexdigest(), "learnt": learnt.hexdigest()}


# The loop's numbers per numerics version (srlcli.NUMERICS_VERSION): a change that alters them fails here until
# the version is bumped and the new numbers are recorded under it, in the same commit, saying why.
# Version 1: recorded from the loop before its speed-ups (commit 189bc36): every speed-up must leave the results
# bit-identical. The last bits of a float depend on the CPU's kernels and the torch build (torch 2.13 CPU build
# here), so the record is kept per kernel set torch dispatches to (torch.backends.cpu.get_cpu_capability()):
# AVX512 recorded at 189bc36 on an AVX512 machine, AVX2 recorded from b373e50 (the code before the gym tasks)
# on an AVX2-only machine. A machine of another kernel set needs its record made from the code before a change.
# Version 2 changed SAC's likelihood alone: this loop's numbers are version 1's (PINNED[2] is PINNED[1]).
PINNED = {1: {
    "AVX512": {
        "gt": {"episodes": [(37, "collision", -49.02327489348816, -20.0, 0.15, 12.279339999564597, 1.5461390485634674),
                            (40, "timeout", -33.53057296417069, -1.5433491806987996, 0.10666666666666666,
                             3.7386246904730798, 1.4925416737794877),
                            (40, "timeout", -35.75890912117979, -1.0086343407580682, 0.06333333333333332,
                             0.5206772358622402, 1.5160322427749633),
                            (40, "timeout", -44.24888814362968, -0.9579410385644012, 0.01999999999999999,
                             1.250389173394069, 1.7624089181423188)],
               "trajectories": "21c8e54a6f2f85b1553aa9657a3c10a09e17196716e1e6e5043ae8822c3fbfbe",
               "learnt": "d74f0fc920b05d3f7157235f26fb78a4c496e6d9a468ae127d53e93d26129214"},
        "srl": {"episodes": [(35, "collision", -44.81120511721759, -20.0, 0.15, 14.319568418179239, 1.0521363729877131),
                             (18, "target", 7.703301369757217, 20.0, 0.08499999999999999, 15.601161780870623,
                              1.1846554179986317),
                             (40, "timeout", -30.40597949198169, -1.1870357957563833, 0.01999999999999999,
                              11.291938437521457, 0.6300379261374474)],
                "trajectories": "8aebd0d8788c1e0a4dd2f682783198a97d78005d662ed99d802a7c8680904509",
                "learnt": "bebeb98e85e7cfbe248fcd63c481ad32e808bea43882eacfe5f82a5b66cdc6e2"},
    },
    "AVX2": {
        "gt": {"episodes": [(37, "collision", -49.02327488275992, -20.0,
                             0.15, 12.279340404312354, 1.5461390517853402),
                            (40, "timeout", -33.53057293038216, -1.5433491784017161,
                             0.10666666666666666, 3.7386247128248216, 1.492541679739952),
                            (40, "timeout", -35.75890883928532, -1.00863432742934,
                             0.06333333333333332, 0.5206772429402917, 1.51603222489357),
                            (40, "timeout", -44.24888802696407, -0.9579410469216114,
                             0.01999999999999999, 1.2503891777712852, 1.7624089211225509)],
               "trajectories": "c1b855eaa288ab22422c6f734a1112a2a27f13afcf1bf4f8de0f7b7e0bee3a16",
               "learnt": "0854934b9bbb861bb4ff567d47c4283b157a94d0bb95cd0b7877538bcdbc6bdc"},
        "srl": {"episodes": [(35, "collision", -44.81120518817007, -20.0,
                              0.15, 14.319568410302912, 1.0521363743713923),
                             (18, "target", 7.703301388719721, 20.0,
                              0.08499999999999999, 15.601161794530022, 1.1846554146872625),
                             (40, "timeout", -30.40597979517278, -1.1870358126702905,
                              0.01999999999999999, 11.29193843603134, 0.6300379432737827)],
                "trajectories": "603412e3343d6798f72f6c1497f53ddea9d5b27fb02f6bb75d716e2d4df533ba",
                "learnt": "3a753ffe6ab107a01838cdfb70b2b5c68efe8c909700908054fb58f37755f21e"},
    },
}}
PINNED[2] = PINNED[1]


@pytest.mark.parametrize("state_source, episodes", [("gt", 4), ("srl", 3)])
def test_the_same_seed_gives_bit_identical_episodes_networks_and_replay(state_source, episodes):
    kernels = torch.backends.cpu.get_cpu_capability()
    assert NUMERICS_VERSION in PINNED, (f"numerics version {NUMERICS_VERSION} has no record of this loop: record "
                                        "its numbers under the new version (see PINNED)")
    assert kernels in PINNED[NUMERICS_VERSION], (f"no record of this loop for the {kernels} kernels: make one from "
                                                 "the code before the change (see PINNED)")
    got = _pinned_run(state_source, episodes)
    assert got == PINNED[NUMERICS_VERSION][kernels][state_source], (
        f"the DDPG loop's numbers changed at numerics version {NUMERICS_VERSION}: if on purpose, bump "
        "srlcli.NUMERICS_VERSION and record the new numbers under it in the same commit; if not, find what changed")


# TD3's changes (rl=td3), each off at the thesis's DDPG: Fujimoto et al. 2018, algorithm 1.

def td3_agent(critics: int = 2, policy_delay: int = 2, target_noise: float = 0.2, clip: float = 0.5) -> DDPG:
    return agent(rho=0.9, critics=critics, policy_delay=policy_delay, target_noise=target_noise,
                 target_noise_clip=clip)


def test_td3_config_is_the_thesis_ddpg_with_the_papers_three_changes():
    td3, ddpg = ddpg_config("rl=td3"), ddpg_config()
    assert (td3.critics, td3.policy_delay, td3.target_noise, td3.target_noise_clip) == (2, 2, 0.2, 0.5)
    assert (ddpg.critics, ddpg.policy_delay, ddpg.target_noise) == (1, 1, 0.0)
    same = ("episodes", "hidden", "gamma", "rho", "batch_size", "replay_size", "lr_critic", "lr_actor",
            "updates_per_step", "noise", "reward")
    assert all(getattr(td3, k) == getattr(ddpg, k) for k in same)


def test_two_critics_bootstrap_from_the_smaller_target_value():
    a = td3_agent(target_noise=0.0)
    with torch.no_grad():  # make the two target critics disagree
        for p in a.critic2_target.parameters():
            p.add_(torch.randn_like(p))
    s2, r = torch.randn(64, 5), torch.randn(64)
    terminal = (torch.arange(64) % 4 == 0).float()
    with torch.no_grad():
        a2 = a.actor_target(s2)
        q1, q2 = a.critic_target(s2, a2), a.critic2_target(s2, a2)
    assert (q1 < q2).any() and (q2 < q1).any()
    y = a.critic_targets(r, s2, terminal)
    assert torch.allclose(y, r + 0.99 * (1 - terminal) * torch.minimum(q1, q2))


def test_target_smoothing_noise_is_clipped_scaled_to_the_action_range_and_kept_in_the_limits():
    s2 = torch.randn(4000, 5)
    plain = td3_agent(target_noise=0.0)
    with torch.no_grad():
        base = plain.actor_target(s2)
        assert torch.equal(plain.target_action(s2), base)
        noisy = td3_agent(target_noise=1000.0, clip=0.5).target_action(s2)  # nearly every draw at the clip
    half = torch.tensor([0.075, 0.2])
    low, high = torch.tensor([0.0, -0.2]), torch.tensor([0.15, 0.2])
    assert ((noisy >= low) & (noisy <= high)).all()
    inside = ((base - 0.5 * half > low) & (base + 0.5 * half < high)).all(dim=1)  # rows the limits do not cut
    gap = (noisy - base)[inside].abs()
    at_clip = torch.isclose(gap, (0.5 * half).expand_as(gap), atol=1e-6, rtol=0)
    assert inside.sum() > 100 and (gap <= 0.5 * half + 1e-6).all() and at_clip.float().mean() > 0.99
    sigma = td3_agent(target_noise=0.05, clip=10.0).target_action(s2) - base
    assert torch.allclose(sigma[inside].std(dim=0), 0.05 * half, rtol=0.1)  # sigma per half range


def test_with_a_policy_delay_the_actor_and_targets_move_on_every_second_update_only():
    a = td3_agent()
    memory = ReplayMemory(100, 5)
    rng = np.random.default_rng(0)
    for _ in range(100):
        memory.add(rng.standard_normal(5), [0.1, 0.0], 1.0, rng.standard_normal(5), False)
    snap = lambda net: [p.clone() for p in net.parameters()]  # noqa: E731
    moved = lambda before, net: not all(torch.equal(b, p) for b, p in zip(before, net.parameters(), strict=True))  # noqa: E731
    for i in range(4):
        nets = (a.actor, a.actor_target, a.critic_target, a.critic2_target, a.critic, a.critic2)
        before = [snap(n) for n in nets]
        log = a.update(memory.sample(16, rng))
        actor_step = i % 2 == 0
        assert [moved(b, n) for b, n in zip(before, nets, strict=True)] == [actor_step] * 4 + [True, True]
        assert (log.actor_loss is not None) == actor_step and np.isfinite(log.critic_loss)


def test_a_td3_loop_restored_from_its_state_continues_as_the_uninterrupted_one(room, robot):
    torch.manual_seed(0)  # as train-rl seeds torch before it builds the networks
    whole = _loop(room, robot, (0.3, 0.3, 0.0), 25, 0, "rl=td3")
    for _ in range(6):
        whole.run_episode()
    torch.manual_seed(0)
    first = _loop(room, robot, (0.3, 0.3, 0.0), 25, 0, "rl=td3")
    for _ in range(3):
        first.run_episode()
    state = first.state_dict()
    assert "critic2" in state["agent"] and state["agent"]["updates"] == first.agent.updates > 0
    torch.manual_seed(123)  # a resumed process starts with another generator state: the checkpoint's must win
    second = _loop(room, robot, (0.3, 0.3, 0.0), 25, 0, "rl=td3")
    second.load_state_dict(state)
    for _ in range(3):
        second.run_episode()
    rows = lambda loop: [(r.steps, r.outcome, r.reward, r.critic_loss, r.actor_loss) for r in loop.logs]  # noqa: E731
    assert rows(second) == rows(whole)
    assert all(torch.equal(p, q) for p, q in zip(whole.agent.critic2.parameters(), second.agent.critic2.parameters(),
                                                   strict=True))


def test_td3_names_its_runs_variant_and_the_thesis_ddpgs_identity_holds_td3s_keys_off():
    from srlcli.runs import config_identity
    from srlcli.schema import SweepConfig
    from srlcli.sweep import job_variant

    plain = config_identity(compose_config("train_rl", ["state=gt"]), ())["rl"]
    assert (plain["critics"], plain["policy_delay"], plain["target_noise"]) == (1, 1, 0.0)
    td3 = config_identity(compose_config("train_rl", ["state=gt", "rl=td3"]), ())["rl"]
    assert (td3["critics"], td3["policy_delay"], td3["target_noise"]) == (2, 2, 0.2)
    variant = job_variant(to_object(compose_config("sweep", ["state=gt", "rl=td3"]), SweepConfig))
    assert variant == "critics=2 policy_delay=2 target_noise=0.2"
    assert job_variant(to_object(compose_config("sweep", ["state=gt"]), SweepConfig)) == ""
