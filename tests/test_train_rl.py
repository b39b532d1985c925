"""`srl train-rl` as a user runs it: artefacts, resume after a kill, state=srl, online SRL and bad input."""

from __future__ import annotations

import os
import signal
import subprocess
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import torch
from conftest import ok

# Tiny but real: short episodes, a small batch so updates start in the first episode.
TINY = ("rl.episodes=6", "env.max_steps=25", "rl.batch_size=16", "checkpoint_every=2")
RUN = "outputs/small_square/rl/gt-target0-seed0"
COLUMNS = ["episode", "steps", "reward", "terminal_reward", "outcome", "sigma", "critic_loss", "actor_loss",
           "seconds", "srl_retrained"]
WORKSPACE = pytest.mark.xdist_group("train_rl_workspace")  # its tests on one worker, which builds it once


def load(path: Path) -> dict:
    return torch.load(path, map_location="cpu", weights_only=True)


def kill_after_first_checkpoint(srl, args: tuple[str, ...], cwd: Path, run: str = RUN) -> Path:
    """Starts `srl train-rl` and SIGKILLs it as soon as its checkpoint appears; returns the checkpoint path."""
    proc = srl.start("train-rl", *args, cwd=cwd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                     start_new_session=True)
    checkpoint = cwd / run / "checkpoint.pt"
    deadline = time.monotonic() + 120
    while not checkpoint.exists() and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.01)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    return checkpoint


@pytest.fixture(scope="module")
def workspace(tmp_path_factory, srl) -> Path:
    """A folder with a real small-square dataset and a set-3 encoder trained on it for one epoch."""
    cwd = tmp_path_factory.mktemp("train_rl")
    ok(srl("collect", "samples=600", "preview_frames=2", cwd=cwd))
    ok(srl("train-srl", "priors.epochs=1", "priors.batch_size=64", cwd=cwd))
    return cwd


@pytest.mark.slow
def test_a_ground_truth_run_writes_every_artefact(srl, tmp_path):
    proc = ok(srl("train-rl", *TINY, cwd=tmp_path))
    run = tmp_path / RUN
    # the checkpoint goes once the run is done
    assert {p.name for p in run.iterdir()} == {"episodes.csv", "episodes.png", "trajectories.npz", "actor.pt",
                                               "critic.pt", "config.yaml", "evaluation.csv"}
    evaluation = pd.read_csv(run / "evaluation.csv")  # after the last episode, the deterministic policy
    assert evaluation["after"].tolist() == [6] and evaluation["episodes"].tolist() == [10]
    episodes = pd.read_csv(run / "episodes.csv")
    assert list(episodes.columns) == COLUMNS and episodes["episode"].tolist() == list(range(1, 7))
    assert set(episodes["outcome"]) <= {"collision", "target", "timeout"}
    assert episodes["steps"].between(1, 25).all()
    # sigma falls linearly from 0.15 to 0.02 over the run's 6 episodes
    assert np.allclose(episodes["sigma"], np.linspace(0.15, 0.02, 6))
    assert episodes["critic_loss"].notna().all()  # batch 16 fills within the first episode
    traj = np.load(run / "trajectories.npz")
    n = int(episodes["steps"].sum())
    assert traj["pose"].shape == (n, 3) and traj["q"].shape == (n,) and traj["action"].shape == (n, 2)
    assert np.array_equal(np.bincount(traj["episode"])[1:], episodes["steps"].to_numpy())
    assert np.allclose(traj["reward"][np.cumsum(episodes["steps"]) - 1], episodes["terminal_reward"], atol=1e-5)
    assert (traj["action"][:, 0] >= 0).all() and (traj["action"][:, 0] <= 0.15 + 1e-7).all()
    assert (np.abs(traj["action"][:, 1]) <= 0.2 + 1e-7).all()
    assert (run / "episodes.png").read_bytes().startswith(b"\x89PNG")
    actor = load(run / "actor.pt")
    assert actor["kind"] == "actor" and actor["episodes"] == 6 and actor["state_source"] == "gt"
    assert "target hits in the last 6" in proc.stderr
    again = ok(srl("train-rl", *TINY, cwd=tmp_path))
    assert "nothing to do" in again.stderr


@pytest.mark.slow
def test_the_same_seed_gives_the_same_episodes(srl, tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    for cwd in (a, b):
        cwd.mkdir()
        ok(srl("train-rl", *TINY, cwd=cwd))
    ea, eb = (pd.read_csv(c / RUN / "episodes.csv").drop(columns="seconds") for c in (a, b))
    pd.testing.assert_frame_equal(ea, eb)
    other = tmp_path / "c"
    other.mkdir()
    ok(srl("train-rl", *TINY, "seed=1", cwd=other))
    ec = pd.read_csv(other / "outputs/small_square/rl/gt-target0-seed1/episodes.csv").drop(columns="seconds")
    assert not ec.equals(ea)


@pytest.mark.slow
@pytest.mark.parametrize("learner", ["ddpg", "sac"])
def test_a_killed_run_resumes_to_the_same_results_as_an_uninterrupted_one(srl, tmp_path, learner):
    # evaluation episodes every 4 episodes: their streams are checkpointed with the rest
    args = ("rl.episodes=12", "env.max_steps=30", "rl.batch_size=16", "checkpoint_every=3",
            "rl.evaluation.every=4", "rl.evaluation.episodes=2", *(["rl=sac"] if learner == "sac" else []))
    run = RUN if learner == "ddpg" else "outputs/small_square/rl/gt-sac-target0-seed0"
    whole, killed = tmp_path / "whole", tmp_path / "killed"
    whole.mkdir(), killed.mkdir()
    ok(srl("train-rl", *args, cwd=whole))

    checkpoint = kill_after_first_checkpoint(srl, args, killed, run)
    assert checkpoint.exists() and not (killed / run / "actor.pt").exists(), "the kill came too late"
    refused = srl("train-rl", *args, cwd=killed)
    assert refused.returncode == 2 and "pass resume=true to continue it" in refused.stderr

    resumed = ok(srl("train-rl", *args, "resume=true", cwd=killed))
    assert "resuming" in resumed.stderr and not checkpoint.exists()
    ew, ek = (pd.read_csv(c / run / "episodes.csv").drop(columns="seconds") for c in (whole, killed))
    pd.testing.assert_frame_equal(ew, ek)
    vw, vk = (pd.read_csv(c / run / "evaluation.csv") for c in (whole, killed))
    pd.testing.assert_frame_equal(vw, vk)
    assert vw["after"].tolist() == [4, 8, 12]
    tw, tk = (np.load(c / run / "trajectories.npz") for c in (whole, killed))
    for key in tw.files:
        assert np.array_equal(tw[key], tk[key]), key
    aw, ak = (load(c / run / "actor.pt")["state_dict"] for c in (whole, killed))
    assert all(torch.equal(aw[k], ak[k]) for k in aw)


@pytest.mark.slow
def test_a_diverging_run_stops_at_the_first_non_finite_loss_and_keeps_its_last_checkpoint(srl, tmp_path):
    proc = srl("train-rl", "rl.lr_critic=1e10", "rl.lr_actor=1e10", "rl.episodes=5", "checkpoint_every=1",
               cwd=tmp_path)
    assert proc.returncode == 2, proc.stderr
    error = proc.stderr.strip().splitlines()[-1]
    assert "DDPG diverged: the critic loss turned nan at episode" in error and "lower rl.lr_critic" in error
    assert "kept the checkpoint of episode" in error
    run = tmp_path / RUN
    assert (run / "checkpoint.pt").exists() and not (run / "actor.pt").exists()
    kept = load(run / "checkpoint.pt")["loop"]
    assert all(np.isfinite(row["reward"]) for row in kept["logs"])
    assert torch.isfinite(kept["trajectories"]["pose"]).all()


@pytest.mark.slow
def test_resume_with_a_changed_config_is_refused_and_keeps_the_checkpoint(srl, tmp_path):
    args = ("rl.episodes=8", "env.max_steps=10", "rl.batch_size=16", "checkpoint_every=2")
    checkpoint = kill_after_first_checkpoint(srl, args, tmp_path)
    assert checkpoint.exists()
    before = checkpoint.read_bytes()
    refused = srl("train-rl", *args, "resume=true", "rl.gamma=0.9", cwd=tmp_path)
    assert refused.returncode == 2
    line = refused.stderr.strip()
    assert "\n" not in line and "unfinished run with a different config (rl.gamma: 0.99 -> 0.9)" in line
    assert checkpoint.read_bytes() == before and not (tmp_path / RUN / "actor.pt").exists()


@WORKSPACE
@pytest.mark.slow
def test_state_srl_encodes_every_observation_with_the_train_srl_encoder(srl, workspace):
    proc = ok(srl("train-rl", "state=srl", *TINY, cwd=workspace))
    run = workspace / "outputs/small_square/rl/set3-early_fusion-target0-seed0"
    actor = load(run / "actor.pt")
    assert actor["state_source"] == "srl" and actor["state_dim"] == 5
    assert actor["encoder"]["path"].endswith("srl/set3-early_fusion-seed0/encoder.pt")
    assert "wrote" in proc.stderr
    # a ground-truth run reads no prior set: naming one (state=srl forgotten) is refused, not silently ignored
    before = sorted(p for p in workspace.rglob("*"))
    proc = srl("train-rl", *TINY, "priors=set1", cwd=workspace)
    assert proc.returncode == 2 and "drop the key, or train on a learned state (state=srl)" in proc.stderr
    assert sorted(p for p in workspace.rglob("*")) == before


@WORKSPACE
@pytest.mark.slow
def test_a_standardized_state_is_the_learned_state_on_its_training_scale(srl, workspace, monkeypatch):
    from srlcli.rl.policy import ActorPolicy
    from srlcli.rl.state import GroundTruthState, StandardizedState, training_statistics

    ok(srl("train-rl", "state=srl_standardized", *TINY, cwd=workspace))
    run = workspace / "outputs/small_square/rl/set3-early_fusion-standardized-target0-seed0"
    actor = load(run / "actor.pt")
    with np.load(workspace / "outputs/small_square/srl/set3-early_fusion-seed0/states.npz") as npz:
        states = npz["states"].astype(np.float64)
    z = actor["encoder"]["standardize"]  # the encoder's training states' mean and std, per dimension
    assert np.allclose(z["mean"], states.mean(axis=0), atol=1e-6) and np.allclose(z["std"], states.std(axis=0))
    assert actor["config"]["state"]["standardize"] is True
    # the plain run keeps its name and its identity says so; the standardized one is another run beside it
    assert not (workspace / "outputs/small_square/rl/set3-early_fusion-target0-seed0/actor.pt").exists() or \
        load(workspace / "outputs/small_square/rl/set3-early_fusion-target0-seed0/actor.pt")[
            "config"]["state"]["standardize"] is False
    # (s - mean) / std of any source, and the policy replays the states the run saw
    gt = GroundTruthState()
    info = {"pose": np.array([1.0, -0.5, 0.3]), "target": np.array([0.8, 0.8])}
    mean, std = training_statistics(np.array([[0, 0, 0, 0, 0], [2, 2, 2, 2, 2.0]]))
    np.testing.assert_allclose(StandardizedState(gt, mean, std)({}, info), (gt({}, info) - 1.0) / 1.0, rtol=1e-6)
    monkeypatch.chdir(workspace)  # the actor names its encoder relative to where train-rl ran
    policy = ActorPolicy(run / "actor.pt", "small_square", np.random.default_rng(0))
    assert isinstance(policy.state, StandardizedState) and np.allclose(policy.state.mean, z["mean"])


@WORKSPACE
@pytest.mark.slow
def test_target_and_previous_action_follow_the_learned_state(srl, workspace, monkeypatch, make_env):
    from srlcli.rl.policy import ActorPolicy
    from srlcli.rl.state import AugmentedState, GroundTruthState

    ok(srl("train-rl", "state=srl_target_action", *TINY, cwd=workspace))
    run = workspace / "outputs/small_square/rl/set3-early_fusion-target-action-target0-seed0"
    actor = load(run / "actor.pt")
    assert actor["state_dim"] == 5 + 2 + 2 and actor["config"]["state"]["append"] == ["target", "previous_action"]
    monkeypatch.chdir(workspace)
    assert isinstance(ActorPolicy(run / "actor.pt", "small_square", np.random.default_rng(0)).state, AugmentedState)
    # the env reports the (v, w) it applied, clipped, and zeros before the first step
    env = make_env("small_square")
    _, info = env.reset()
    state = AugmentedState(GroundTruthState(), ["previous_action"])
    np.testing.assert_array_equal(state({}, info)[5:], [0.0, 0.0])
    _, _, _, _, info = env.step(np.array([0.5, -0.1]))  # v above the room's 0.15 m/s limit
    np.testing.assert_allclose(info["action"], [0.15, -0.1], rtol=1e-6)
    np.testing.assert_allclose(state({}, info), [*info["pose"], *info["target"], 0.15, -0.1], rtol=1e-6)


def test_joined_states_lie_side_by_side_in_order_and_reset_together():
    from srlcli.rl.state import GroundTruthState, JoinedState, VelocityState

    pose = GroundTruthState(keep=("x_r", "y_r"))
    moving = VelocityState(GroundTruthState(keep=("theta_r",)))
    joined = JoinedState([pose, moving])
    assert (joined.dim, joined.needs_camera) == (2 + 2, False)
    first = {"pose": np.array([1.0, -0.5, 0.25]), "target": np.array([0.8, 0.7])}
    second = {"pose": np.array([1.5, -0.5, 0.75]), "target": np.array([0.8, 0.7])}
    np.testing.assert_allclose(joined({}, first), [1.0, -0.5, 0.25, 0.0])
    np.testing.assert_allclose(joined({}, second), [1.5, -0.5, 0.75, 0.5])  # the second source's difference
    joined.reset()  # reaches every source: the velocity starts again from zero
    np.testing.assert_allclose(joined({}, second), [1.5, -0.5, 0.75, 0.0])
    with pytest.raises(ValueError, match="at least two sources"):
        JoinedState([pose])


@WORKSPACE
@pytest.mark.slow
def test_a_second_encoder_state_beside_the_first(srl, workspace, monkeypatch):
    from srlcli.rl.policy import ActorPolicy
    from srlcli.rl.state import EncoderState, JoinedState
    from srlcli.runs import file_sha256
    from srlcli.srl.checkpoint import load_encoder

    ok(srl("train-rl", "state=srl_beside", "state.beside=set3-early_fusion", *TINY, cwd=workspace))
    run = workspace / "outputs/small_square/rl/set3-early_fusion+set3-early_fusion-target0-seed0"
    actor = load(run / "actor.pt")
    encoder_file = workspace / "outputs/small_square/srl/set3-early_fusion-seed0/encoder.pt"
    assert actor["state_dim"] == 5 + 5 and actor["config"]["state"]["beside"] == "set3-early_fusion"
    beside = actor["encoder"]["beside"]
    assert beside["path"].endswith("srl/set3-early_fusion-seed0/encoder.pt") and beside["precision"] == "fp32"
    assert actor["config"]["beside_sha256"] == beside["sha256"] == file_sha256(encoder_file)
    # the policy replays the joined state, each half the encoder's own state of the observation
    monkeypatch.chdir(workspace)
    policy = ActorPolicy(run / "actor.pt", "small_square", np.random.default_rng(0))
    assert isinstance(policy.state, JoinedState) and policy.state.dim == 10
    encoder, _ = load_encoder(encoder_file)
    obs = {"camera": np.full((24, 32, 3), 90, np.uint8), "lidar": np.linspace(0.2, 3.5, 40).astype(np.float32)}
    alone = EncoderState(encoder)(obs, {})
    np.testing.assert_allclose(policy.state(obs, {}), np.concatenate([alone, alone]), rtol=1e-5, atol=1e-6)
    # the plain state=srl run's identity names no second encoder
    from srlcli.config import compose_config
    from srlcli.runs import config_identity
    assert config_identity(compose_config("train_rl", ["state=srl"]), ())["state"]["beside"] == ""


def test_the_sincos_heading_is_continuous_where_the_angle_jumps():
    from srlcli.rl.state import GroundTruthState

    thesis, sincos = GroundTruthState(), GroundTruthState("sincos")
    assert (thesis.dim, sincos.dim) == (5, 6)
    info = {"pose": np.array([1.0, -0.5, np.pi / 3]), "target": np.array([0.8, 0.7])}
    np.testing.assert_allclose(thesis({}, info), [1.0, -0.5, np.pi / 3, 0.8, 0.7], rtol=1e-6)
    np.testing.assert_allclose(sincos({}, info), [1.0, -0.5, 0.5, np.sqrt(3) / 2, 0.8, 0.7], rtol=1e-6)
    # facing -x, either side of the jump: the angle's states lie 2 pi apart, the sincos ones next to each other
    left, right = ({"pose": np.array([0.0, 0.0, a]), "target": np.zeros(2)} for a in (np.pi - 1e-3, -np.pi + 1e-3))
    assert np.abs(thesis({}, left) - thesis({}, right)).max() > 6.0
    assert np.abs(sincos({}, left) - sincos({}, right)).max() < 3e-3
    with pytest.raises(ValueError, match="heading must be angle or sincos"):
        GroundTruthState("degrees")


def test_the_heading_is_part_of_a_runs_identity_and_the_variant_names_it():
    from srlcli.config import compose_config
    from srlcli.runs import config_identity
    from srlcli.schema import SweepConfig, to_object
    from srlcli.sweep import job_variant

    assert config_identity(compose_config("train_rl", ["state=gt"]), ())["state"]["heading"] == "angle"
    assert config_identity(compose_config("train_rl", ["state=gt", "state.heading=sincos"]),
                           ())["state"]["heading"] == "sincos"
    variant = lambda *o: job_variant(to_object(compose_config("sweep", ["state=gt", *o]), SweepConfig))  # noqa: E731
    assert variant() == ""
    assert variant("state.heading=sincos", "rl.episodes=500", "rl.start_curriculum=300") == \
        "start_curriculum=300 episodes=500 heading=sincos"
    assert job_variant(to_object(compose_config("sweep", ["state=srl_beside"]), SweepConfig)) == \
        "beside=set3-early_fusion"


@pytest.mark.slow
def test_a_sincos_ground_truth_run_gives_its_actor_six_inputs_and_the_policy_replays_them(srl, tmp_path):
    from srlcli.rl.policy import ActorPolicy
    from srlcli.rl.state import GroundTruthState

    ok(srl("train-rl", *TINY, "state.heading=sincos", "state.tag=gt-sincos", cwd=tmp_path))
    actor = load(tmp_path / "outputs/small_square/rl/gt-sincos-target0-seed0/actor.pt")
    assert actor["state_dim"] == 6 and actor["config"]["state"]["heading"] == "sincos"
    policy = ActorPolicy(tmp_path / "outputs/small_square/rl/gt-sincos-target0-seed0/actor.pt", "small_square",
                         np.random.default_rng(0))
    assert isinstance(policy.state, GroundTruthState) and policy.state.dim == 6


@WORKSPACE
@pytest.mark.slow
def test_online_srl_retrains_the_encoder_clears_the_replay_and_restarts_the_noise(srl, workspace):
    args = ("state=srl_online", "rl.episodes=4", "env.max_steps=25", "rl.batch_size=16", "state.online.every=2",
            "state.online.epochs=1", "state.online.memory=5000", "priors.batch_size=16")
    ok(srl("train-rl", *args, cwd=workspace))
    run = workspace / "outputs/small_square/rl/set3-early_fusion-online-target0-seed0"
    episodes = pd.read_csv(run / "episodes.csv")
    assert episodes["srl_retrained"].tolist() == [False, True, False, False]  # not after the last episode
    # decay over 4 episodes, restarted after episode 2
    assert np.allclose(episodes["sigma"], [0.15, 0.15 - 0.13 / 3, 0.15, 0.15 - 0.13 / 3])
    retrained = load(run / "encoder.pt")["state_dict"]
    original = load(workspace / "outputs/small_square/srl/set3-early_fusion-seed0/encoder.pt")["state_dict"]
    assert any(not torch.equal(retrained[k], original[k]) for k in original if original[k].is_floating_point())


@WORKSPACE
@pytest.mark.parametrize("args, needle", [
    (("state=srl", "priors=set2"),
     "no encoder for state=srl at outputs/small_square/srl/set2-early_fusion-seed0/encoder.pt; "
     "run `srl train-srl env=small_square priors=set2 encoder=early_fusion seed=0` first"),
    (("state=srl", "env=large_square",
      "state.encoder_path=outputs/small_square/srl/set3-early_fusion-seed0/encoder.pt"),
     "was trained in room 'small_square', not 'large_square'"),
    (("state=srl", "robot.camera.width_px=16"), "expects camera [24, 32, 3] and 40 lidar beams, but this robot gives "
                                                "camera [24, 16, 3]"),
    (("env.target=3",), "env.target=3 is out of range: room 'small_square' has targets 0..0"),
    (("env=large_square", "env.target=2"), "room 'large_square' has targets 0..1"),
    (("state=gt", "state.online.enabled=true"), "state.online.enabled=True is out of range: needs state=srl"),
    (("state=gt", "state.standardize=true"), "state.standardize=True is out of range: needs state=srl"),
    (("state=srl_online", "state.standardize=true"), "state.standardize=True is out of range: not with online"),
    (("state=gt", "state.append=[target]"), "the ground-truth state already holds the target"),
    (("state=srl", "state.heading=sincos"), "state.heading='sincos' is out of range: only for state=gt"),
    (("state=gt", "state.heading=degrees"), "state.heading='degrees' is out of range: must be angle"),
    (("state=srl", "state.append=[speed]"), "each one of target, previous_action"),
    (("state=gt", "state.beside=set3-early_fusion"),
     "state.beside='set3-early_fusion' is out of range: needs state=srl"),
    (("state=srl_beside", "state.beside=set3-early_fusion-seed0"), "name it without its -seed<n>"),
    (("state=srl_beside", "state.standardize=true"), "not with state.standardize"),
    (("state=srl_beside", "state.beside=set2-early_fusion"),
     "no encoder for state.beside=set2-early_fusion at outputs/small_square/srl/set2-early_fusion-seed0/encoder.pt"),
    (("rl.reward.collision=never",), "rl.reward.collision='never' is out of range: must be thesis"),
    (("rl.reward.shaping=-1",), "rl.reward.shaping=-1.0 is out of range: must be >= 0"),
    (("rl.rho=1.0",), "rl.rho=1.0 is out of range: must be in [0, 1)"),
    (("state=nope",), "unknown state 'nope'; choose one of: gt, gt_pose, gt_position_velocity"),
])
@pytest.mark.slow
def test_bad_input_is_one_line_with_exit_2_and_writes_nothing(srl, workspace, args, needle):
    proc = srl("train-rl", *args, "rl.episodes=2", cwd=workspace)
    assert proc.returncode == 2, proc.stderr
    line = proc.stderr.strip()
    assert "\n" not in line and needle in line, line
    assert not list((workspace / "outputs").glob("*/rl/*nope*"))
    assert not (workspace / "outputs/large_square").exists()


@pytest.mark.slow
def test_a_critic_loss_far_beyond_the_reward_scale_is_a_divergence_though_finite(srl, tmp_path):
    # lr_critic=100 sends the critic loss to about 1e21 within two updates: finite, but no critic of rewards of
    # at most 20 a step (gamma 0.99) can be that far off
    proc = srl("train-rl", "rl.lr_critic=100", "rl.episodes=4", "env.max_steps=40", "rl.batch_size=16", cwd=tmp_path)
    assert proc.returncode == 2, proc.stderr
    error = proc.stderr.strip().splitlines()[-1]
    assert "DDPG diverged: the critic loss reached" in error and "beyond" in error and "lower rl.lr_critic" in error
    assert not (tmp_path / RUN / "actor.pt").exists()  # no finished run, no hits reported
