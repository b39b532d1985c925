"""Stable-Baselines3 on our envs, unchanged: from pixels (srlcli.sim.wrappers) and on a train-srl encoder's
state (srlcli.rl.wrappers). Real envs, real SB3, a real encoder trained by the CLI."""

from __future__ import annotations

import warnings
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch
from stable_baselines3 import PPO, SAC, TD3
from stable_baselines3.common.env_checker import check_env

from srlcli.errors import ArtefactError, ConfigError
from srlcli.rl.wrappers import LearnedState, learned_state_env
from srlcli.sim import register_envs
from srlcli.sim.wrappers import UpscaledCamera, for_sb3, sb3_env
from srlcli.srl.checkpoint import load_encoder, save_encoder
from srlcli.srl.encoders import ObservationSpec, build_encoder

ALGORITHMS = {"SAC": SAC, "TD3": TD3, "PPO": PPO}
STEPS = 128  # SB3 steps per training test: enough for some 64 updates, a second or two each on one core
register_envs()  # the srl/... ids that gym.make opens below


@pytest.fixture(autouse=True)
def one_thread(tmp_path, monkeypatch):
    monkeypatch.setenv("SB3_LOGDIR", str(tmp_path / "sb3"))  # SB3's logger folder, else one per run in /tmp
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(threads)


@pytest.fixture(scope="module")
def encoder_path(tmp_path_factory, srl) -> Path:
    """A real set-3 encoder.pt of the small square, trained by `srl train-srl` for one epoch on 128 samples."""
    cwd = tmp_path_factory.mktemp("sb3")
    collect = srl("collect", "samples=300", "preview_frames=1", cwd=cwd)
    assert collect.returncode == 0, collect.stderr
    train = srl("train-srl", "priors.epochs=1", "priors.batch_size=64", "max_samples=128", cwd=cwd)
    assert train.returncode == 0, train.stderr
    return cwd / "outputs/small_square/srl/set3-early_fusion-seed0/encoder.pt"


def _saved_encoder(path: Path, arch: str, room: str = "small_square", **options) -> Path:
    """An untrained encoder of ``arch`` for the waffle pi's camera and lidar, saved as train-srl saves one."""
    torch.manual_seed(0)
    encoder = build_encoder(arch, ObservationSpec((24, 32, 3), 40, 3.5), **options)
    save_encoder(path, encoder, {"arch": arch, **options}, {"env": room})
    return path


def _checked(env: gym.Env) -> None:
    """SB3's check_env with every warning raised as an error."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env)


def _learn(algorithm: str, policy: str, env: gym.Env) -> None:
    """Trains SB3's ``algorithm`` for STEPS steps; asserts its networks changed and it acts in [-1, 1]."""
    small = dict(n_steps=64, batch_size=32, n_epochs=1) if algorithm == "PPO" else \
        dict(buffer_size=STEPS, learning_starts=64, batch_size=16)
    model = ALGORITHMS[algorithm](policy, env, seed=0, device="cpu", **small)
    before = [p.detach().clone() for p in model.policy.parameters()]
    model.learn(total_timesteps=STEPS)
    assert model.num_timesteps == STEPS
    assert any(not torch.equal(a, b) for a, b in zip(before, model.policy.parameters(), strict=True))
    obs, _ = env.reset(seed=1)
    action, _ = model.predict(obs, deterministic=True)
    assert action.shape == (2,) and np.all(np.abs(action) <= 1)


def test_the_raw_env_is_what_sb3_warns_about():
    # Without the wrappers SB3 warns (the checks below could therefore fail).
    env = gym.make("srl/SmallSquare-v0")
    with pytest.warns(UserWarning) as caught:
        check_env(env)
    messages = " ".join(str(w.message) for w in caught)
    assert "36x36" in messages and "[-1, 1]" in messages
    env.close()


def test_the_pixel_env_passes_check_env_without_a_warning():
    env = sb3_env("small_square")
    _checked(env)
    assert env.observation_space["camera"].shape == (48, 64, 3)
    assert env.observation_space["camera"].dtype == np.uint8
    assert env.observation_space["lidar"] == gym.make("srl/SmallSquare-v0").observation_space["lidar"]
    env.close()


def test_the_rescaled_action_maps_minus_one_and_one_onto_the_env_bounds():
    env = sb3_env("small_square", room_overrides=["action.v_max_mps=0.1", "action.w_max_radps=0.5"])
    env.reset(seed=0)
    for action, applied in (([-1, -1], [0.0, -0.5]), ([1, 1], [0.1, 0.5]), ([0, 0], [0.05, 0.0])):
        _, _, terminated, truncated, info = env.step(np.array(action, np.float32))
        assert not (terminated or truncated)
        np.testing.assert_allclose(info["action"], applied, atol=1e-6)  # the (v, w) the robot drove with
    env.close()


def test_the_upscaled_camera_repeats_every_pixel_and_keeps_the_lidar():
    raw = gym.make("srl/SmallSquare-v0")
    env = UpscaledCamera(raw)
    obs, _ = raw.reset(seed=0)
    big = env.observation(obs)
    assert big["camera"].shape == (48, 64, 3) and big["camera"].dtype == np.uint8
    for dy in (0, 1):
        for dx in (0, 1):
            np.testing.assert_array_equal(big["camera"][dy::2, dx::2], obs["camera"])
    np.testing.assert_array_equal(big["lidar"], obs["lidar"])
    assert env.observation_space.contains(big)
    env.close()


def test_for_sb3_leaves_a_large_enough_camera_alone_and_rescales_the_torque():
    env = for_sb3(gym.make("srl/Pendulum-v0"))  # a 100 x 100 camera, torque in [-2, 2]
    assert not isinstance(env.env, UpscaledCamera)
    assert env.observation_space["camera"].shape == (100, 100, 3)
    np.testing.assert_allclose([env.action(np.array([-1.0])), env.action(np.array([1.0]))], [[-2.0], [2.0]])
    env.close()


def test_an_unknown_room_is_refused_naming_the_known_ones():
    with pytest.raises(ConfigError, match="unknown room or gym task 'nowhere'; known: .*small_square"):
        sb3_env("nowhere")


@pytest.mark.slow
@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_sb3_trains_from_pixels(algorithm: str):
    env = sb3_env("small_square")
    _learn(algorithm, "MultiInputPolicy", env)
    env.close()


@pytest.mark.slow
@pytest.mark.xdist_group("sb3_encoder")
def test_the_learned_state_env_passes_check_env_without_a_warning(encoder_path: Path):
    env = learned_state_env("small_square", encoder_path)
    _checked(env)
    assert env.observation_space == gym.spaces.Box(-np.inf, np.inf, (5,), np.float32)
    env.close()


@pytest.mark.slow
@pytest.mark.xdist_group("sb3_encoder")
@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_sb3_trains_on_the_learned_state(algorithm: str, encoder_path: Path):
    env = learned_state_env("small_square", encoder_path)
    _learn(algorithm, "MlpPolicy", env)
    env.close()


def _encode(encoder: torch.nn.Module, obs: dict[str, np.ndarray]) -> np.ndarray:
    with torch.no_grad():
        return encoder({k: torch.from_numpy(v)[None] for k, v in obs.items()})[0].numpy()


@pytest.mark.slow
@pytest.mark.xdist_group("sb3_encoder")
def test_the_learned_state_is_the_encoder_of_the_raw_observation(encoder_path: Path):
    # Two envs from one seed see the same observations; one gives them raw, the other encoded.
    encoder, _ = load_encoder(encoder_path)
    raw, env = gym.make("srl/SmallSquare-v0"), LearnedState(gym.make("srl/SmallSquare-v0"), encoder_path)
    obs, _ = raw.reset(seed=3)
    s, _ = env.reset(seed=3)
    states = [s]
    np.testing.assert_allclose(s, _encode(encoder, obs), rtol=1e-5, atol=1e-6)
    for action in ([0.15, 0.2], [0.1, -0.2], [0.05, 0.0]):
        obs = raw.step(np.array(action, np.float32))[0]
        s = env.step(np.array(action, np.float32))[0]
        assert s.dtype == np.float32 and env.observation_space.contains(s)
        np.testing.assert_allclose(s, _encode(encoder, obs), rtol=1e-5, atol=1e-6)
        states.append(s)
    assert not np.allclose(states[0], states[-1])  # the state follows the robot
    raw.close()
    env.close()


def test_a_recurrent_encoder_carries_its_memory_through_the_episode_and_forgets_it_at_reset(tmp_path: Path):
    path = _saved_encoder(tmp_path / "encoder.pt", "recurrent", camera_channels=[4], lidar_channels=[4],
                          stream_width=16, lstm_hidden=16, lstm_layers=1, sequence_length=4)
    encoder, _ = load_encoder(path)
    raw, env = gym.make("srl/SmallSquare-v0"), LearnedState(gym.make("srl/SmallSquare-v0"), path)
    o0, _ = raw.reset(seed=0)
    s0, _ = env.reset(seed=0)
    action = np.array([0.15, 0.1], np.float32)
    o1, s1 = raw.step(action)[0], env.step(action)[0]
    sequence = {k: torch.from_numpy(np.stack([o0[k], o1[k]]))[None] for k in o0}  # [1, T = 2, ...]
    with torch.no_grad():
        expected, _ = encoder(sequence)
        alone, _ = encoder({k: v[:, 1:] for k, v in sequence.items()})  # o1 from the zero state
    np.testing.assert_allclose([s0, s1], expected[0].numpy(), rtol=1e-5, atol=1e-6)
    assert not np.allclose(s1, alone[0, 0].numpy(), atol=1e-6)  # s1 remembers o0
    again, _ = env.reset(seed=0)
    np.testing.assert_allclose(again, s0, rtol=1e-5, atol=1e-6)  # a new episode starts from zero
    raw.close()
    env.close()


def test_an_encoder_of_another_room_or_for_other_shapes_is_refused(tmp_path: Path):
    elsewhere = _saved_encoder(tmp_path / "large.pt", "late_fusion", room="large_square")
    with pytest.raises(ArtefactError, match="trained in room 'large_square', not 'small_square'.*env=small_square"):
        LearnedState(gym.make("srl/SmallSquare-v0"), elsewhere)
    here = _saved_encoder(tmp_path / "small.pt", "late_fusion")
    with pytest.raises(ArtefactError, match=r"expects camera \[24, 32, 3\].*observes camera \[48, 64, 3\]"):
        LearnedState(sb3_env("small_square"), here)  # the upscaled camera is not what the encoder saw
    with pytest.raises(ArtefactError, match="no encoder checkpoint at"):
        LearnedState(gym.make("srl/SmallSquare-v0"), tmp_path / "missing.pt")
