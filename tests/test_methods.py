"""The other SRL methods beside the robotic priors (srl.methods, conf/method/, conf/priors/): their losses on
cases with a known answer, their configs, and each one trained end to end by `srl train-srl`."""

from __future__ import annotations

import dataclasses
import functools
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import torch
from omegaconf import DictConfig, OmegaConf
from sklearn.decomposition import PCA
from threadpoolctl import threadpool_limits

from srlcli.analysis.metrics import gtc
from srlcli.config import compose_config
from srlcli.data.dataset import load_dataset
from srlcli.errors import ConfigError
from srlcli.runs import config_identity
from srlcli.runtime import seed_everything
from srlcli.schema import (
    PriorSetConfig,
    TrainRlConfig,
    TrainSrlConfig,
    to_object,
    train_rl_schema,
    validate_train_rl,
    validate_train_srl,
)
from srlcli.schema.srl import METHOD_NAMES
from srlcli.srl import methods
from srlcli.srl.checkpoint import load_encoder, save_encoder
from srlcli.srl.encoders import ObservationSpec, build_encoder
from srlcli.srl.methods import MethodHeads, fit_pca, forward_model, kl_divergence
from srlcli.srl.trainer import PriorLoss, SrlData, encode_dataset, train_encoder
from srlcli.sweep import stage_config

SPEC = ObservationSpec((24, 32, 3), 40, 3.5)
BASELINES = ("autoencoder", "vae", "inverse", "forward", "reward", "inverse_forward", "forward_autoencoder", "pca",
             "random", "supervised")
NEW_KEYS = ("objective", "fit", "vae_beta", "decoder_hidden", "model_hidden")
SMALL = ("encoder.camera_channels=[4]", "encoder.lidar_channels=[4]")  # a fast encoder for the tests


@pytest.fixture
def one_thread():
    """torch and BLAS on one thread for the test (small problems run much faster so on a busy CPU), restored
    after."""
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    with threadpool_limits(1):
        yield
    torch.set_num_threads(threads)


def synthetic_arrays(n: int = 120, seed: int = 0) -> dict[str, np.ndarray]:
    """A dataset's arrays of random observations, actions, rewards and poses, in episodes of 30 samples."""
    rng = np.random.default_rng(seed)
    end = np.zeros(n, bool)
    end[29::30] = True
    return {"camera": rng.integers(0, 256, (n, 24, 32, 3), dtype=np.uint8),
            "lidar": rng.uniform(0.12, 3.5, (n, 40)).astype(np.float32),
            "action": rng.uniform(-1, 1, (n, 2)).astype(np.float32), "reward": rng.normal(size=n).astype(np.float32),
            "episode_end": end, "pose": rng.uniform(-1, 1, (n, 3)).astype(np.float32)}


def low_rank_arrays(n: int = 200, seed: int = 0) -> dict[str, np.ndarray]:
    """``synthetic_arrays`` whose observations vary along 4 directions of clearly different spread (plus the
    camera's rounding), so their principal components are well separated."""
    rng = np.random.default_rng(seed)
    z = rng.normal(size=(n, 4)) * np.array([4.0, 3.0, 2.0, 1.0])
    camera = 128 + 6 * z @ rng.normal(size=(4, 24 * 32 * 3)) / 4
    lidar = 1.8 + 0.05 * z @ rng.normal(size=(4, 40))
    camera = np.clip(np.rint(camera), 0, 255).astype(np.uint8).reshape(n, 24, 32, 3)
    return {**synthetic_arrays(n, seed), "camera": camera, "lidar": lidar.astype(np.float32)}


@functools.cache
def _composed(overrides: tuple[str, ...]) -> DictConfig:
    return compose_config("train_srl", list(overrides))  # a second or so each on a busy CPU: composed once


def composed(*overrides: str) -> DictConfig:
    """The train-srl config with ``overrides``, as `srl train-srl` composes it (a copy of a cached one)."""
    return _composed(overrides).copy()


def train_srl_config(*overrides: str) -> TrainSrlConfig:
    return to_object(composed(*overrides), TrainSrlConfig)


def method_set(name: str, **changes) -> PriorSetConfig:
    """conf/priors/<name>.yaml as its PriorSetConfig, with ``changes`` to its fields."""
    choice = f"method={name}" if name in BASELINES else f"priors={name}"  # the configs other tests compose
    return dataclasses.replace(train_srl_config(choice).priors, **changes)


def test_the_method_registry_is_keyed_on_the_schema_names():
    assert tuple(methods.METHODS) == METHOD_NAMES


def test_the_robotic_priors_identity_holds_the_methods_keys_at_their_defaults():
    ignore = ("overwrite", "resume", "out_root", "device")
    identity = config_identity(composed("priors=set3"), ignore)
    assert set(NEW_KEYS) <= set(identity["priors"]) and identity["priors"]["fit"] == "gradient"
    # naming the defaults explicitly names the same run
    explicit = ("priors.fit=gradient", "priors.vae_beta=1.0", "priors.decoder_hidden=[50,50]",
                "priors.model_hidden=[32,16]")
    assert config_identity(composed("priors=set3", *explicit), ignore) == identity


@pytest.mark.parametrize("name", BASELINES)
def test_every_method_composes_into_its_prior_set_and_run_name(name):
    cfg = composed(f"method={name}")
    c = to_object(cfg, TrainSrlConfig)
    validate_train_srl(c)
    assert c.priors.name == name and not c.priors.weights
    assert c.encoder.name == ("pca" if name == "pca" else "early_fusion")
    assert cfg.run == f"{name}-{c.encoder.name}-seed0"
    assert ("ground truth" in c.priors.description) == (name == "supervised")


PENDULUM = Path(__file__).resolve().parents[1] / "conf/experiment/baselines_pendulum.yaml"


def pendulum_job(*overrides: str) -> tuple[TrainSrlConfig, TrainRlConfig]:
    """The train-srl and train-rl configs one job of `srl sweep -m +experiment=baselines_pendulum` runs."""
    cfg = compose_config("sweep", ["+experiment=baselines_pendulum", *overrides])
    srl_cfg = to_object(stage_config("train_srl", cfg), TrainSrlConfig)
    rl_stage = stage_config("train_rl", cfg)
    rl_cfg = to_object(rl_stage, train_rl_schema(rl_stage))
    validate_train_srl(srl_cfg)
    validate_train_rl(rl_cfg)
    return srl_cfg, rl_cfg


def test_the_pendulum_sweep_holds_every_method_but_pca_whose_encoder_is_named_beside_it():
    listed = OmegaConf.load(PENDULUM).hydra.sweeper.params.method.split(",")
    assert sorted(listed) == sorted({*BASELINES, "set3"} - {"pca"})
    assert "method=pca encoder=pca" in PENDULUM.read_text()  # the second sweep, as the file gives it


@pytest.mark.parametrize("name", ["set3", *BASELINES])
def test_every_pendulum_job_trains_its_method_on_the_same_encoder_epochs_and_lagged_velocity(name):
    extra = ("encoder=pca",) if name == "pca" else ()
    srl_cfg, rl_cfg = pendulum_job(f"method={name}", *extra)
    assert srl_cfg.env.name == rl_cfg.env.name == "pendulum_pole"
    assert srl_cfg.priors.name == name and srl_cfg.priors.epochs == 5
    assert srl_cfg.encoder.name == ("pca" if name == "pca" else "rgb_pooled_small")
    assert rl_cfg.encoder.name == srl_cfg.encoder.name
    assert rl_cfg.state.velocity and rl_cfg.state.velocity_lag == 3 and rl_cfg.rl.episodes == 150
    assert rl_cfg.state.tag == f"{name}-{srl_cfg.encoder.name}-velocity-lag3"


def test_method_set3_names_the_same_encoder_run_as_prior_set_3_alone():
    ignore = ("overwrite", "resume", "out_root", "device")
    keep = ("env=pendulum_pole", "encoder=rgb_pooled_small")
    assert config_identity(composed("method=set3", *keep), ignore) == config_identity(composed(*keep), ignore)
    assert composed("method=set3", *keep).run == "set3-rgb_pooled_small-seed0"


def test_a_gym_task_takes_pca_and_the_pooled_encoder_and_refuses_one_that_needs_the_lidar():
    validate_train_srl(train_srl_config("env=pendulum_pole", "method=pca"))
    validate_train_srl(train_srl_config("env=pendulum_pole", "encoder=rgb_pooled"))
    with pytest.raises(ConfigError, match="gives the camera alone: use encoder=rgb_pooled .*or method=pca"):
        validate_train_srl(train_srl_config("env=pendulum_pole", "method=autoencoder"))  # early fusion


@pytest.mark.parametrize("method, encoder, changes, match", [
    ("autoencoder", "recurrent", {}, "non-recurrent encoders only"),
    ("random", "recurrent", {}, "non-recurrent encoders only"),
    ("pca", "early_fusion", {}, "fit=pca fits encoder=pca"),
    ("set3", "pca", {}, "fit=pca fits encoder=pca"),
    ("inverse", None, {"objective": {"dream": 1.0}}, "unknown method 'dream'"),
    ("pca", None, {"weights": {"temporal_coherence_continuous": 1.0}}, "trains no loss"),
    ("inverse", None, {"objective": {}}, "need at least one prior"),
    ("inverse", None, {"fit": "ica"}, "priors.fit='ica' is out of range"),
])
def test_inconsistent_method_configs_are_refused(method, encoder, changes, match):
    c = train_srl_config(f"method={method}" if method != "set3" else "priors=set3")
    if encoder is not None:
        c.encoder = train_srl_config(f"encoder={encoder}").encoder
    c.priors = dataclasses.replace(c.priors, **changes)
    with pytest.raises(ConfigError, match=match):
        validate_train_srl(c)


def test_the_autoencoder_learns_to_reconstruct_a_constant_image(one_thread):
    torch.manual_seed(0)
    heads = MethodHeads({"autoencoder": 1.0}, SPEC, 5, 2)
    s = torch.randn(64, 5)
    obs = {"camera": torch.full((64, 24, 32, 3), 200, dtype=torch.uint8), "lidar": torch.full((64, 40), 1.75)}
    optimizer = torch.optim.Adam(heads.parameters(), lr=2e-2)
    first = None
    for _ in range(150):
        loss = heads.losses(s[:32], s[32:], torch.zeros(32, 2), torch.zeros(32),
                            o1={k: v[:32] for k, v in obs.items()}, o1_next={k: v[32:] for k, v in obs.items()})
        first = first if first is not None else loss["autoencoder"].item()
        optimizer.zero_grad()
        loss["autoencoder"].backward()
        optimizer.step()
    assert first > 0.1 and loss["autoencoder"].item() < 1e-4


def test_the_inverse_model_recovers_the_action_of_a_pure_translation(one_thread):
    torch.manual_seed(0)
    heads = MethodHeads({"inverse": 1.0}, SPEC, 2, 2)
    optimizer = torch.optim.Adam(heads.parameters(), lr=1e-2)
    for _ in range(400):
        s1, a1 = torch.randn(128, 2), torch.rand(128, 2) * 2 - 1
        loss = heads.losses(s1, s1 + a1, a1, torch.zeros(128))["inverse"]
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()
    s1, a1 = torch.randn(500, 2), torch.rand(500, 2) * 2 - 1
    with torch.no_grad():
        error = heads.losses(s1, s1 + a1, a1, torch.zeros(500))["inverse"]
    assert float(error) < 2e-3 * float(a1.var())  # within a few percent of the action's spread


def test_the_forward_loss_is_zero_for_a_perfect_model():
    s1, a1 = torch.randn(16, 5), torch.randn(16, 2)
    assert float(forward_model(s1 + 0.1, s1 + 0.1)) == 0.0
    heads = MethodHeads({"forward": 1.0}, SPEC, 5, 2)
    for p in heads.forward_net.parameters():
        torch.nn.init.zeros_(p)  # predicts no change: perfect on a robot that stands still
    with torch.no_grad():
        assert float(heads.losses(s1, s1, a1, torch.zeros(16))["forward"]) == 0.0
        assert float(heads.losses(s1, s1 + 1.0, a1, torch.zeros(16))["forward"]) == pytest.approx(1.0)


def test_the_vae_kl_is_zero_at_the_prior_and_has_its_closed_form_elsewhere():
    assert float(kl_divergence(torch.zeros(8, 5), torch.zeros(5))) == 0.0
    # one state dimension at mean 1: KL = 1/2 mu^2; a log-variance of log 2: 1/2 (2 - 1 - log 2) per dimension
    assert float(kl_divergence(torch.tensor([[1.0, 0, 0]]), torch.zeros(3))) == pytest.approx(0.5)
    logvar = torch.full((3,), float(np.log(2.0)))
    assert float(kl_divergence(torch.zeros(4, 3), logvar)) == pytest.approx(3 * 0.5 * (1 - np.log(2.0)))


def test_the_vae_weighs_its_kl_with_beta_and_learns_a_log_variance_per_dimension():
    heads = MethodHeads({"vae": 2.0}, SPEC, 5, 2, vae_beta=4.0)
    assert heads.weights == {"vae_reconstruction": 2.0, "vae_kl": 8.0}
    assert heads.logvar.shape == (5,)


def test_the_pca_encoder_reproduces_sklearns_projection(one_thread):
    data = SrlData.from_arrays(low_rank_arrays(), torch.device("cpu"))
    encoder = build_encoder("pca", SPEC, state_dim=4)
    residual = fit_pca(encoder, data.observations, 200, seed=3, batch_size=64)
    # the raw observation as the method defines it: camera / 255 (pixels in HWC order), then the lidar in metres
    x = np.concatenate([data.camera.numpy().reshape(200, -1) / 255.0, data.lidar.numpy()], axis=1)
    expected = PCA(n_components=4, svd_solver="randomized", random_state=3).fit(x.astype(np.float32))
    states = encode_dataset(encoder, data)
    np.testing.assert_allclose(states, expected.transform(x.astype(np.float32)), rtol=1e-4, atol=1e-3)
    exact = PCA(n_components=4, svd_solver="full").fit(x)  # the randomized solver finds the exact components
    np.testing.assert_allclose(states, exact.transform(x) * np.sign(np.sum(states * exact.transform(x), axis=0)),
                               rtol=1e-3, atol=1e-3)
    total = x.var(axis=0, ddof=1).sum()
    assert residual == pytest.approx((total - exact.explained_variance_.sum()) / x.shape[1], rel=1e-3)


def test_the_pca_encoder_round_trips_through_its_checkpoint(tmp_path, one_thread):
    data = SrlData.from_arrays(synthetic_arrays(), torch.device("cpu"))
    encoder = build_encoder("pca", SPEC)
    fit_pca(encoder, data.observations, 120, seed=0)
    save_encoder(tmp_path / "encoder.pt", encoder, {"arch": "pca", "state_dim": 5}, {"epoch": 1})
    loaded, _ = load_encoder(tmp_path / "encoder.pt")
    np.testing.assert_array_equal(encode_dataset(loaded, data), encode_dataset(encoder, data))


def test_random_leaves_the_encoder_at_its_seeded_initialisation():
    data = SrlData.from_arrays(synthetic_arrays(), torch.device("cpu"))
    seed_everything(7)
    encoder = build_encoder("late_fusion", SPEC)
    seed_everything(7)
    initial = build_encoder("late_fusion", SPEC).state_dict()
    history = train_encoder(encoder, data, method_set("random", epochs=3), seed=7)
    assert [log.epoch for log in history] == [3] and np.isnan(history[0].total)
    assert all(torch.equal(v, initial[k]) for k, v in encoder.state_dict().items())


def test_a_set_without_pair_priors_searches_no_partners():
    data = SrlData.from_arrays(synthetic_arrays(), torch.device("cpu"))
    loss = PriorLoss(method_set("inverse_forward"), data, np.random.default_rng(0))
    assert loss.conditions == [] and loss.partners(data.memory.candidates[:8]) == ({}, {})


def test_priors_and_methods_combine_by_their_weights(one_thread):
    data = SrlData.from_arrays(synthetic_arrays(), torch.device("cpu"))
    priors = method_set("inverse_forward", weights={"temporal_coherence_continuous": 2.0},
                        objective={"inverse": 0.5, "forward": 3.0}, l2_weight=0.0, epochs=2, batch_size=32)
    torch.manual_seed(0)
    history = train_encoder(build_encoder("late_fusion", SPEC, camera_channels=[4], lidar_channels=[4]), data,
                            priors, seed=0)
    for log in history:
        assert set(log.priors) == {"temporal_coherence_continuous", "inverse", "forward"}
        expected = 2.0 * log.priors["temporal_coherence_continuous"] + 0.5 * log.priors["inverse"] \
            + 3.0 * log.priors["forward"]
        assert log.total == pytest.approx(expected, rel=1e-5)


@pytest.fixture(scope="module")
def room_workspace(tmp_path_factory, srl):
    """A folder with a real 300-sample small-square dataset."""
    cwd = tmp_path_factory.mktemp("methods")
    proc = srl("collect", "samples=300", "preview_frames=1", cwd=cwd)
    assert proc.returncode == 0, proc.stderr
    return cwd


@pytest.mark.slow
def test_every_method_trains_end_to_end_and_writes_artefacts_that_load(srl, room_workspace):
    proc = srl("train-srl", "-m", f"method={','.join(BASELINES)}", "priors.epochs=1", "priors.batch_size=32",
               *SMALL, cwd=room_workspace, env={"OMP_NUM_THREADS": "1"})
    assert proc.returncode == 0, proc.stderr[-3000:]
    arrays = load_dataset(room_workspace / "outputs/small_square/data/train.npz").arrays
    data = SrlData.from_arrays(arrays, torch.device("cpu"))
    for name in BASELINES:
        run = room_workspace / f"outputs/small_square/srl/{name}-{'pca' if name == 'pca' else 'early_fusion'}-seed0"
        encoder, meta = load_encoder(run / "encoder.pt", recurrent=False)
        states = np.load(run / "states.npz")["states"]
        assert states.shape == (300, 5) and np.isfinite(states).all()
        np.testing.assert_allclose(encode_dataset(encoder, data), states, atol=1e-5)
        losses = pd.read_csv(run / "losses.csv")
        terms = [t for m in method_set(name).objective for t in methods.METHODS[m]]
        if name == "pca":
            terms = ["pca_residual_variance"]
        assert list(losses.columns) == ["epoch", "total", *terms, "seconds"], name
        assert not any(k.startswith("yield_") for k in losses.columns)  # no partner search
        assert ("trained_on_ground_truth" in meta) == (name == "supervised")
    # random: exactly the encoder train-srl built from seed 0, untrained
    encoder, meta = load_encoder(room_workspace / "outputs/small_square/srl/random-early_fusion-seed0/encoder.pt")
    options = {k: v for k, v in meta["encoder_config"].items() if k != "arch"}
    seed_everything(0)
    initial = build_encoder("early_fusion", SPEC, **options).state_dict()
    assert all(torch.equal(v, initial[k]) for k, v in encoder.state_dict().items())


@pytest.mark.slow
def test_supervised_reaches_a_high_ground_truth_correlation_on_x_and_y(room_workspace, one_thread):
    arrays = load_dataset(room_workspace / "outputs/small_square/data/train.npz").arrays
    data = SrlData.from_arrays(arrays, torch.device("cpu"), ground_truth=True)
    torch.manual_seed(0)
    encoder = build_encoder("late_fusion", SPEC, camera_channels=[4], lidar_channels=[4])
    train_encoder(encoder, data, method_set("supervised", epochs=12, batch_size=64, lr=1e-2), seed=0)
    correlation = gtc(encode_dataset(encoder, data), arrays["pose"])
    assert correlation["x"] > 0.8 and correlation["y"] > 0.8
