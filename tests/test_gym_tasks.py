"""The gym tasks from pixels (thesis 5.4.3): Pendulum-v1 and LunarLanderContinuous-v3 through the same
pipeline as the rooms, seen from their own frames, with their observation as ground truth."""

from __future__ import annotations

import json
from pathlib import Path

import gymnasium
import numpy as np
import pandas as pd
import pytest
import torch

from srlcli.rl.ddpg import DDPG, BoxActor, make_actor
from srlcli.rl.state import GroundTruthState, VelocityState
from srlcli.sim import register_envs
from srlcli.sim.gym_task import PixelTask, area_resize


@pytest.fixture
def task(room):
    envs = []

    def _make(name: str, *overrides: str, camera: bool = True) -> PixelTask:
        env = PixelTask(room(name, *overrides), camera=camera)
        envs.append(env)
        return env

    yield _make
    for env in envs:
        env.close()


# -- the frames ------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("shape", [(500, 500), (400, 600)])  # the pendulum's and the lander's own frames
def test_the_area_resize_is_the_mean_of_each_block(shape):
    frame = np.random.default_rng(0).integers(0, 256, (*shape, 3), dtype=np.uint8)
    out = area_resize(frame, 100, 100)
    bh, bw = shape[0] // 100, shape[1] // 100
    expected = np.rint(frame.reshape(100, bh, 100, bw, 3).astype(np.float64).mean(axis=(1, 3))).astype(np.uint8)
    assert out.shape == (100, 100, 3) and out.dtype == np.uint8 and out.flags["C_CONTIGUOUS"]
    np.testing.assert_array_equal(out, expected)
    # a size that does not divide the frame still gives the asked size, each pixel within the frame's range
    odd = area_resize(np.full((500, 500, 3), 200, np.uint8), 30, 30)
    assert odd.shape == (30, 30, 3) and (odd == 200).all()


def test_the_pendulum_is_seen_from_its_own_frame_at_100_by_100(task):
    env = task("pendulum")
    obs, info = env.reset(seed=3)
    assert env.observation_space.contains(obs) and obs["camera"].shape == (100, 100, 3)
    inner = env.inner.unwrapped
    theta, theta_dot = inner.state
    np.testing.assert_allclose(info["pose"], [np.cos(theta), np.sin(theta), theta_dot], rtol=1e-6)
    assert info["target"].shape == (0,) and info["outcome"] == "running"
    np.testing.assert_array_equal(obs["camera"], area_resize(inner.render(), 100, 100))
    assert len(np.unique(obs["camera"].reshape(-1, 3), axis=0)) > 2  # the pole is drawn, not a blank frame
    steps, outcome = 0, "running"
    while outcome == "running":
        obs, reward, terminated, truncated, info = env.step(np.array([2.0]))
        steps, outcome = steps + 1, info["outcome"]
        assert reward <= 0 and not terminated
    assert steps == 200 and truncated and outcome == "timeout"  # Gymnasium's 200 steps, never terminated
    # actions beyond the torque limits are clipped to them; NaN is refused
    env.reset()
    _, _, _, _, info = env.step(np.array([7.0]))
    np.testing.assert_allclose(info["action"], [2.0])
    with pytest.raises(ValueError, match="finite"):
        env.step(np.array([np.nan]))


def test_the_pendulum_pole_frame_leaves_out_the_arrow_of_the_last_torque(task):
    def frames(env: PixelTask) -> list[np.ndarray]:
        env.reset(seed=5)
        out = []
        for torque in (2.0, -2.0, 0.5):  # the same pole, another last torque to draw
            env.inner.unwrapped.last_u = torque
            out.append(env._observe()["camera"])
        return out

    drawn, pole = frames(task("pendulum")), frames(task("pendulum_pole"))
    assert not np.array_equal(drawn[0], drawn[1]) and not np.array_equal(drawn[1], drawn[2])
    assert np.array_equal(pole[0], pole[1]) and np.array_equal(pole[1], pole[2])
    assert not np.array_equal(pole[0], drawn[0])  # the arrow is what the two frames differ in
    assert len(np.unique(pole[0].reshape(-1, 3), axis=0)) > 2  # and the pole is still drawn


def test_the_same_seed_gives_the_same_frames_and_ground_truth(task):
    runs = []
    for _ in range(2):
        env = task("pendulum")
        obs, info = env.reset(seed=7)
        frames, truth = [obs["camera"]], [info["pose"]]
        rng = np.random.default_rng(0)
        for _ in range(5):
            obs, _, _, _, info = env.step(rng.uniform(-2, 2, 1))
            frames.append(obs["camera"])
            truth.append(info["pose"])
        runs.append((np.stack(frames), np.stack(truth)))
    np.testing.assert_array_equal(runs[0][0], runs[1][0])
    np.testing.assert_array_equal(runs[0][1], runs[1][1])


def test_the_lander_ends_in_a_crash_or_at_rest_and_says_which(task):
    env = task("lunar_lander")
    obs, info = env.reset(seed=0)
    assert obs["camera"].shape == (100, 100, 3) and info["pose"].shape == (8,)
    assert env.action_space.shape == (2,)
    for _ in range(1000):  # engines off: it falls, and lands or crashes
        _, reward, terminated, truncated, info = env.step(np.zeros(2))
        if terminated or truncated:
            break
    assert terminated
    assert info["outcome"] == ("target" if reward >= 100 else "collision")
    assert abs(reward) == pytest.approx(100)  # Gymnasium's own: +100 at rest, -100 for a crash


def test_the_tasks_are_registered_and_pass_the_gymnasium_checker():
    from gymnasium.utils.env_checker import check_env

    register_envs()
    for name in ("srl/Pendulum-v0", "srl/LunarLander-v0"):
        env = gymnasium.make(name)
        try:
            assert isinstance(env.unwrapped, PixelTask)
            check_env(env.unwrapped, skip_render_check=True)
        finally:
            env.close()


def test_without_the_camera_nothing_is_drawn(task):
    env = task("pendulum", camera=False)
    obs, info = env.reset(seed=0)
    assert obs == {} and info["pose"].shape == (3,)
    assert env.inner.unwrapped.screen is None  # the frame was never rendered


# -- what DDPG sees and does -----------------------------------------------------------------------------------
def test_the_box_actor_maps_tanh_onto_each_dimension_of_the_action_space():
    torch.manual_seed(0)
    actor = BoxActor(3, [16], low=[-2.0, 0.0], high=[2.0, 1.0])
    out = actor(torch.randn(500, 3) * 50)  # saturated: the bounds are reached, never passed
    assert (out[:, 0] >= -2).all() and (out[:, 0] <= 2).all() and (out[:, 1] >= 0).all() and (out[:, 1] <= 1).all()
    with torch.no_grad():
        for layer in actor.net:
            if isinstance(layer, torch.nn.Linear):
                layer.weight.zero_()
                layer.bias.zero_()
    np.testing.assert_allclose(actor(torch.zeros(1, 3)).detach().numpy(), [[0.0, 0.5]])  # tanh(0): the centre
    with pytest.raises(ValueError, match=r"low = \(0, -w_max\)"):
        make_actor(3, [16], low=[-2.0], high=[2.0], heads="navigation")
    agent = DDPG(3, [16], low=[-2.0], high=[2.0], gamma=0.99, rho=0.995, lr_critic=1e-3, lr_actor=1e-4,
                 heads="box")
    action, _ = agent.act(np.zeros(3, np.float32), np.array([10.0]))
    assert action.shape == (1,) and action[0] == pytest.approx(2.0)  # clipped to the limit


def _pooled_pair(channels_last: bool = False):
    from srlcli.srl.encoders import ObservationSpec, RgbPooledEncoder

    torch.manual_seed(0)
    spec = ObservationSpec((36, 36, 3), None)
    encoder = RgbPooledEncoder(spec, camera_channels=(4, 8), hidden=(16,), output_noise_std=0.0,
                               channels_last=channels_last)
    frames = torch.randint(0, 256, (16, 36, 36, 3), dtype=torch.uint8)
    frames[:8, :18] = 200  # flat areas, as a task's sky or floor: windows of equal values, where pooling ties
    return encoder, {"camera": frames}


def _train_step(encoder, obs):
    encoder.zero_grad()
    state = encoder(obs)
    state.pow(2).sum().backward()
    return state.detach(), {name: p.grad.clone() for name, p in encoder.named_parameters()}


def test_the_pooled_stream_is_fig_4_6s_conv_norm_relu_pool_bit_for_bit_forward_and_backward():
    from torch import nn

    encoder, obs = _pooled_pair()
    state, grads = _train_step(encoder, obs)
    thesis = []  # the same layers in fig. 4.6's order: conv 3x3, batch norm, ReLU, 2x2 max pooling
    for layer in encoder.camera_stream:
        if isinstance(layer, nn.MaxPool2d):
            thesis.append(layer)
        elif isinstance(layer, nn.ReLU):
            thesis.insert(len(thesis) - 1, nn.ReLU())
        else:
            thesis.append(layer)
    assert [type(m).__name__ for m in thesis[:4]] == ["Conv2d", "BatchNorm2d", "ReLU", "MaxPool2d"]
    ordered = nn.Sequential(*thesis)
    original = encoder.camera_stream
    encoder.camera_stream = ordered
    state_thesis, grads_thesis = _train_step(encoder, obs)
    encoder.camera_stream = original
    assert torch.equal(state, state_thesis)
    assert all(torch.equal(grads[k], grads_thesis[k]) for k in grads)


def test_a_channels_last_encoder_computes_the_same_function_from_the_same_weights():
    default, obs = _pooled_pair()
    fast, _ = _pooled_pair(channels_last=True)
    fast.load_state_dict(default.state_dict())  # the weights are interchangeable
    (s0, g0), (s1, g1) = _train_step(default, obs), _train_step(fast, obs)
    assert torch.allclose(s0, s1, rtol=1e-4, atol=1e-5)
    # (a conv bias before batch norm has a zero gradient in exact arithmetic: what it gets is rounding)
    assert all((g0[k] - g1[k]).abs().max() <= 1e-4 * g0[k].abs().max() + 1e-5 for k in g0)
    assert not all(torch.equal(g0[k], g1[k]) for k in g0)  # other kernels: it is an option, not the default
    assert fast._camera(obs).is_contiguous(memory_format=torch.channels_last)
    assert default._camera(obs).is_contiguous()


def test_the_velocity_state_is_the_difference_of_successive_states_from_zero_at_the_start():
    state = VelocityState(GroundTruthState(task_names=("cos_theta", "sin_theta", "theta_dot")))
    assert state.dim == 6
    infos = [{"pose": np.array(p, np.float64), "target": np.zeros(0)}
             for p in ([1.0, 0.0, 0.5], [0.8, 0.6, 0.25], [0.6, 0.8, -0.5])]
    np.testing.assert_allclose(state({}, infos[0]), [1.0, 0.0, 0.5, 0.0, 0.0, 0.0])
    np.testing.assert_allclose(state({}, infos[1]), [0.8, 0.6, 0.25, -0.2, 0.6, -0.25], rtol=1e-6)
    np.testing.assert_allclose(state({}, infos[2])[3:], [-0.2, 0.2, -0.75], rtol=1e-6)
    state.reset()  # a new episode starts from zero again
    np.testing.assert_allclose(state({}, infos[2])[3:], [0.0, 0.0, 0.0])


def test_the_velocity_as_a_rate_is_the_difference_over_the_step_and_the_ground_truth_can_keep_the_position():
    names = ("cos_theta", "sin_theta", "theta_dot")
    position = GroundTruthState(task_names=names, keep=("sin_theta", "cos_theta"))  # kept in the task's order
    state = VelocityState(position, scale=20.0)  # 1 / the pendulum's 0.05 s step
    assert position.dim == 2 and state.dim == 4
    infos = [{"pose": np.array(p, np.float64), "target": np.zeros(0)} for p in ([1.0, 0.0, 0.5], [0.8, 0.6, 0.25])]
    np.testing.assert_allclose(state({}, infos[0]), [1.0, 0.0, 0.0, 0.0])
    np.testing.assert_allclose(state({}, infos[1]), [0.8, 0.6, -4.0, 12.0], rtol=1e-6)
    with pytest.raises(ValueError, match="keep"):
        GroundTruthState(task_names=names, keep=("theta",))
    with pytest.raises(ValueError, match="scale"):
        VelocityState(position, scale=0.0)


def test_the_velocity_over_a_lag_is_the_mean_step_over_the_last_k_states_and_over_fewer_at_the_start():
    position = GroundTruthState(task_names=("cos_theta", "sin_theta", "theta_dot"), keep=("cos_theta",))
    state = VelocityState(position, scale=2.0, lag=3)
    cos = [1.0, 0.5, -0.5, -1.0, 0.0, 2.0]
    seen = [state({}, {"pose": np.array([c, 0.0, 0.0]), "target": np.zeros(0)})[1] for c in cos]
    # zeros first; then 2 * (s_t - s_0) / t while fewer than 3 steps are kept; then 2 * (s_t - s_{t-3}) / 3
    np.testing.assert_allclose(seen, [0.0, -1.0, -1.5, -4 / 3, -1 / 3, 5 / 3], rtol=1e-6)
    state.reset()  # a new episode forgets the old one's states
    assert state({}, {"pose": np.array([5.0, 0.0, 0.0]), "target": np.zeros(0)})[1] == 0.0
    one = VelocityState(position)  # lag 1 is the thesis's s_t - s_{t-1}
    np.testing.assert_allclose([one({}, {"pose": np.array([c, 0.0, 0.0]), "target": np.zeros(0)})[1] for c in cos],
                               [0.0, -0.5, -1.0, -0.5, 1.0, 2.0], rtol=1e-6)
    for bad in (0, 1.5):
        with pytest.raises(ValueError, match="lag"):
            VelocityState(position, lag=bad)


# -- the stages ------------------------------------------------------------------------------------------------
@pytest.mark.slow
def test_the_pendulum_goes_through_every_stage_and_the_report(srl, tmp_path):
    proc = srl("sweep", "-m", "+experiment=gym_pendulum", "encoder=rgb_pooled_small", "priors.epochs=1",
               "priors.batch_size=64", "collect.samples=400", "rl.episodes=3", "env.max_steps=40", "seed=0",
               "hydra.sweep.dir=outputs/multirun/pendulum", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr[-3000:]
    with np.load(tmp_path / "outputs/pendulum/data/train.npz") as npz:
        assert npz["camera"].shape == (400, 100, 100, 3) and npz["lidar"].shape == (400, 0)
        assert npz["pose"].shape == (400, 3) and npz["target"].shape == (400, 0)
        np.testing.assert_allclose(npz["pose"][:, 0] ** 2 + npz["pose"][:, 1] ** 2, 1.0, rtol=1e-5)  # cos, sin
        assert npz["action"].shape == (400, 1) and (np.abs(npz["action"]) <= 2.0 + 1e-6).all()
        assert set(np.unique(npz["outcome"])) <= {0, 3}  # running or timed out: the pendulum never terminates
    actor = torch.load(tmp_path / "outputs/pendulum/rl/set3-rgb_pooled_small-velocity-target0-seed0/actor.pt",
                       weights_only=False)
    assert actor["state_dim"] == 10 and actor["heads"] == "box" and actor["action_high"] == [2.0]
    gt_actor = torch.load(tmp_path / "outputs/pendulum/rl/gt-target0-seed0/actor.pt", weights_only=False)
    assert gt_actor["state_dim"] == 3
    metrics = json.loads((tmp_path / "outputs/pendulum/srl/set3-rgb_pooled_small-seed0/metrics.json").read_text())
    assert set(metrics["train"]["gtc"]) == {"cos_theta", "sin_theta", "theta_dot", "mean"}
    assert "knn_mse" in metrics["train"] and "knn_mse_xy" not in metrics["train"]
    figures = {p.name for p in (tmp_path / "outputs/pendulum/srl/set3-rgb_pooled_small-seed0/figures").iterdir()}
    assert "pca.png" in figures and "positions_reward.png" not in figures  # no room map for a task
    report = tmp_path / "outputs/multirun/pendulum/report"
    tasks = pd.read_csv(report / "tasks.csv")
    assert sorted(tasks["state"]) == ["gt"] * 3 + ["set3"] * 2 and (tasks["seeds"] == 1).all()
    assert {v.replace("episodes=3", "").strip() for v in tasks["variant"].fillna("")} == {
        "", "gt=cos_theta,sin_theta velocity", "gt=cos_theta,sin_theta velocity*20",
        "velocity srl_epochs=1", "velocity*20 srl_epochs=1"}
    position = torch.load(tmp_path / "outputs/pendulum/rl/gt-position-velocity-rate-target0-seed0/actor.pt",
                          weights_only=False)
    assert position["state_dim"] == 4  # (cos, sin) and their rate
    episodes = pd.read_csv(tmp_path / "outputs/pendulum/rl/gt-target0-seed0/episodes.csv")
    gt_row = tasks[(tasks["state"] == "gt") & ~tasks["variant"].fillna("").str.contains("velocity")].iloc[0]
    assert gt_row["reward_mean"] == pytest.approx(episodes["reward"].tail(10).mean(), rel=1e-4)
    text = (report / "report.md").read_text()
    assert "## Gym tasks from pixels" in text and "## Target hits" not in text
    assert "velocity srl_epochs=1" in text  # the variant is named


@pytest.mark.slow
def test_pca_of_the_raw_frames_goes_through_the_pendulum_baselines_sweep_to_ddpg_and_the_report(srl, tmp_path):
    proc = srl("sweep", "-m", "+experiment=baselines_pendulum", "method=pca", "encoder=pca", "collect.samples=300",
               "rl.episodes=2", "env.max_steps=30", "seed=0", "hydra.sweep.dir=outputs/multirun/pendulum_pca",
               cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr[-3000:]
    run = tmp_path / "outputs/pendulum_pole/srl/pca-pca-seed0"
    states = np.load(run / "states.npz")["states"]
    assert states.shape == (300, 5) and np.isfinite(states).all()
    # the projection of the frames, centred: the states have zero mean and falling variance per component
    np.testing.assert_allclose(states.mean(axis=0), 0.0, atol=1e-3)
    assert (np.diff(states.var(axis=0)) <= 1e-9).all()
    actor = torch.load(tmp_path / "outputs/pendulum_pole/rl/pca-pca-velocity-lag3-target0-seed0/actor.pt",
                       weights_only=False)
    assert actor["state_dim"] == 10  # [s, (s_t - s_{t-3}) / 3]
    tasks = pd.read_csv(tmp_path / "outputs/multirun/pendulum_pca/report/tasks.csv")
    assert list(tasks["state"]) == ["pca"] and "velocity_lag=3" in tasks["variant"].iloc[0]


@pytest.mark.parametrize("args, needle", [
    (("state=gt", "rl.reward.shaping=1"), "task 'pendulum' learns from its own reward"),
    (("state=gt", "rl.episodes=300", "rl.start_curriculum=100"), "task 'pendulum' starts where Gymnasium puts it"),
    (("state=srl", "encoder=early_fusion"), "task 'pendulum' gives the camera alone: use encoder=rgb_pooled"),
    (("state=srl", "encoder=rgb_pooled", "state.append=[target]"), "task 'pendulum' has no target"),
    (("state=gt", "state.velocity_scale=20"), "set state.velocity=true too"),
    (("state=gt", "state.velocity_lag=3"), "state.velocity_lag"),
    (("state=srl_velocity", "encoder=rgb_pooled", "state.velocity_lag=0"), "whole number of steps >= 1"),
    (("state=gt", "state.ground_truth=[cos_theta,theta]"), "distinct names among task 'pendulum''s cos_theta"),
    (("state=srl", "encoder=rgb_pooled", "state.ground_truth=[cos_theta]"), "only for state=gt"),
    (("env=small_square", "state=gt", "state.ground_truth=[x_r,cos_theta_r]"),
     "distinct names among the room's x_r, y_r, theta_r, x_t, y_t (state.heading=angle)"),
    (("env=lunar_lander", "state=gt", "env.gym.draw_action=false"), "only the pendulum's arrow can be left out"),
])
def test_room_options_are_refused_in_a_task_in_one_line_with_exit_2(srl, tmp_path, args, needle):
    proc = srl("train-rl", "env=pendulum", *args, cwd=tmp_path)
    assert proc.returncode == 2, proc.stderr
    line = proc.stderr.strip()
    assert "\n" not in line and needle in line, line
    assert not Path(tmp_path / "outputs").exists()


def test_the_task_table_holds_each_seeds_last_ten_episode_reward_with_its_iqm_and_the_thesis_finding():
    from srlcli.analysis.seeds import task_rows

    def record(state: str, seed: int, reward: float, **gtc: float) -> dict:
        metrics = {"hits_last100": 0, "mean_reward_last10": reward, **{f"gtc_{k}": v for k, v in gtc.items()}}
        if gtc:
            metrics["gtc_mean"], metrics["knn_mse"] = float(np.mean(list(gtc.values()))), 0.5 + seed
        return {"env": "pendulum", "target": 0, "state": state, "encoder": "" if state == "gt" else "rgb_pooled",
                "online": False, "variant": "" if state == "gt" else "velocity", "seed": seed, "status": "ok",
                "task": True, "metrics": metrics, "identity": state, "provenance": {"numerics_version": 1}}

    records = [record("gt", s, r) for s, r in enumerate((-150.0, -140.0, -160.0))]
    records += [record("set3", s, r, cos_theta=c, sin_theta=0.9) for s, r, c in
                ((0, -300.0, 0.95), (1, -500.0, 0.91), (2, -250.0, 0.93))]
    records.append({**record("gt", 3, -900.0), "status": "failed"})  # a failed job is no seed
    records.append({**record("gt", 4, -1.0), "task": False})  # a room's record is not a task's row
    rows = task_rows(records, resamples=200).set_index("state")
    assert list(rows.index) == ["gt", "set3"] and list(rows["seeds"]) == [3, 3]
    assert rows.loc["gt", "reward_last10"] == "-150 -140 -160" and rows.loc["gt", "reward_mean"] == pytest.approx(-150)
    assert rows.loc["gt", "ci_low"] <= rows.loc["gt", "reward_iqm"] <= rows.loc["gt", "ci_high"]
    assert rows.loc["set3", "gtc"] == "cos_theta 0.93 / sin_theta 0.90"
    assert rows.loc["set3", "knn_mse"] == pytest.approx(1.5) and np.isnan(rows.loc["gt", "knn_mse"])
    assert "circle" in rows.loc["set3", "thesis"] and "-144" in rows.loc["gt", "thesis"]


def test_a_task_sweeps_variant_names_the_velocity_state_and_shortened_encoder_training():
    from srlcli.config import compose_config
    from srlcli.schema import SweepConfig, to_object
    from srlcli.sweep import job_variant

    def variant(*overrides: str) -> str:
        return job_variant(to_object(compose_config("sweep", ["env=pendulum", "encoder=rgb_pooled", *overrides]),
                                     SweepConfig))

    assert variant("state=srl") == ""
    assert variant("state=srl_velocity", "priors.epochs=5", "rl.episodes=150") == "episodes=150 velocity srl_epochs=5"
    assert variant("state=gt", "priors.epochs=5") == ""  # the ground truth trains no encoder
    assert variant("state=srl_velocity_rate") == "velocity*20"
    assert variant("state=gt_position_velocity") == "gt=cos_theta,sin_theta velocity"
    assert variant("state=gt_position_velocity_rate") == "gt=cos_theta,sin_theta velocity*20"
    assert variant("state=srl_velocity", "encoder.channels_last=true") == "velocity channels_last"
    assert variant("state=srl_velocity", "state.velocity_lag=3") == "velocity velocity_lag=3"
    assert variant("state=srl_velocity", "state.velocity_lag=1") == "velocity"  # the thesis's difference
    assert variant("state=gt", "encoder.channels_last=true") == ""


def test_the_sweep_summary_names_a_tasks_gtc_entries_where_its_ground_truth_has_no_theta():
    from srlcli.multirun import summary_markdown

    def row(env, state, **gtc):
        return {"status": "ok", "env": env, "target": 0, "state": state, "encoder": "" if state == "gt" else "e",
                "seed": 0, "hits_last100": 0, "mean_reward_last10": -100.0, "thesis_solved": None,
                "knn_mse": 0.5 if gtc else None, **{f"gtc_{k}": v for k, v in gtc.items()}}

    frame = pd.DataFrame([row("small_square", "set3", x=0.7, y=0.8, theta=0.5),
                          row("lunar_lander", "set3", x=0.07, y=0.05, angle=0.1),
                          row("lunar_lander", "gt")])
    lines = summary_markdown(frame).splitlines()
    room, lander, gt = (next(line for line in lines if f"| {env} | 0 | {state}" in line)
                        for env, state in (("small_square", "set3 (e)"), ("lunar_lander", "set3 (e)"),
                                           ("lunar_lander", "gt |")))
    assert "| 0.70 / 0.80 / 0.50 |" in room
    assert "| x 0.07 / y 0.05 / angle 0.10 |" in lander
    assert gt.split("|")[7].strip() == "-"
