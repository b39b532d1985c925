"""Training encoders with priors on a small real dataset, the checkpoint, and `srl train-srl` as a user runs it."""

from __future__ import annotations

import dataclasses
import json
import os
import signal
import subprocess
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import torch

from srlcli.config import compose_config
from srlcli.data.dataset import load_dataset
from srlcli.errors import SrlError
from srlcli.runtime import ALLOCATOR_SETTINGS
from srlcli.schema import PriorSetConfig, to_object
from srlcli.srl.checkpoint import load_encoder, save_encoder
from srlcli.srl.encoders import ObservationSpec, build_encoder
from srlcli.srl.trainer import DivergedError, SrlData, encode_dataset, train_encoder

FAST = ("priors.epochs=2", "priors.batch_size=64")
pytestmark = pytest.mark.xdist_group("dataset_workspace")  # with test_precision: one dataset, one worker


@pytest.fixture(scope="module")
def data(dataset_workspace) -> SrlData:
    return SrlData.from_arrays(load_dataset(dataset_workspace / "outputs/small_square/data/train.npz").arrays,
                               torch.device("cpu"))


def prior_set(name: str, *overrides: str) -> PriorSetConfig:
    return to_object(compose_config("train_srl", [f"priors={name}", *overrides]).priors, PriorSetConfig)


def fresh_encoder(seed: int = 0):
    torch.manual_seed(seed)
    return build_encoder("late_fusion", ObservationSpec((24, 32, 3), 40, 3.5))


@pytest.mark.parametrize("name", ["set1", "set2", "set3", "set4", "set3_reward_causality", "no_conditions"])
@pytest.mark.slow
def test_training_lowers_the_prior_loss(data, name):
    priors = prior_set(name, "priors.epochs=4", "priors.batch_size=64")
    history = train_encoder(fresh_encoder(), data, priors, seed=0)
    assert len(history) == 4
    assert history[-1].total < history[0].total
    for log in history:
        assert set(log.priors) == set(priors.weights)
        assert all(np.isfinite(v) for v in log.priors.values())


def test_conditional_sets_log_how_many_anchors_found_a_partner(data):
    history = train_encoder(fresh_encoder(), data, prior_set("set2", "priors.epochs=1", "priors.batch_size=64"), 0)
    yields = history[0].partner_yield
    assert set(yields) == {"action_reward", "reward_variation"}
    assert all(0.0 < y <= 1.0 for y in yields.values())


def test_conditions_that_find_no_partner_stop_training(data):
    priors = prior_set("set1", "priors.eps=0.0", "priors.epochs=1", "priors.batch_size=64")
    with pytest.raises(SrlError, match="no anchor found a partner under condition 'action'"):
        train_encoder(fresh_encoder(), data, priors, seed=0)


def test_a_nan_loss_stops_training_naming_the_prior_and_keeps_the_last_good_checkpoint(data, tmp_path):
    poisoned = dataclasses.replace(data, lidar=data.lidar.clone())
    encoder = fresh_encoder()
    checkpoint = tmp_path / "encoder.pt"
    saved = []

    def on_epoch(log):
        save_encoder(checkpoint, encoder, {"arch": "late_fusion"}, {"epoch": log.epoch})
        saved.append({k: v.clone() for k, v in encoder.state_dict().items()})
        poisoned.lidar[:] = float("nan")  # from epoch 2 on the observations are broken

    with pytest.raises(DivergedError, match=r"epoch 2, step 1: prior 'temporal_coherence_continuous' diverged"):
        train_encoder(encoder, poisoned, prior_set("set3", "priors.epochs=3", "priors.batch_size=64"), 0,
                      on_epoch=on_epoch)
    restored, meta = load_encoder(checkpoint)
    assert meta["epoch"] == 1
    for key, value in restored.state_dict().items():
        torch.testing.assert_close(value, saved[0][key])


def test_checkpoint_reloads_to_identical_outputs(data, tmp_path):
    encoder = build_encoder("early_fusion", ObservationSpec((24, 32, 3), 40, 3.5), camera_channels=[4, 8])
    train_encoder(encoder, data, prior_set("set3", "priors.epochs=1", "priors.batch_size=64"), 0)
    save_encoder(tmp_path / "encoder.pt", encoder, {"arch": "early_fusion", "camera_channels": [4, 8]}, {})
    restored, _ = load_encoder(tmp_path / "encoder.pt")
    np.testing.assert_array_equal(encode_dataset(restored, data), encode_dataset(encoder, data))


def test_output_noise_only_while_training(data):
    encoder = fresh_encoder()
    obs = data.observations(torch.arange(8))
    encoder.eval()
    torch.testing.assert_close(encoder(obs), encoder(obs), rtol=0, atol=0)
    assert encoder.output_noise_std == 1e-6


def test_rgb_pooled_encoder_maps_100x100_images_to_the_state():
    encoder = build_encoder("rgb_pooled", ObservationSpec((100, 100, 3), None))
    state = encoder({"camera": torch.randint(0, 256, (4, 100, 100, 3), dtype=torch.uint8)})
    assert state.shape == (4, 5)


# -- the command -------------------------------------------------------------------------------------------
@pytest.mark.slow
def test_train_srl_writes_checkpoint_losses_states_and_figure(srl, dataset_workspace):
    proc = srl("train-srl", "priors=set1", *FAST, cwd=dataset_workspace)
    assert proc.returncode == 0, proc.stderr
    run = dataset_workspace / "outputs/small_square/srl/set1-early_fusion-seed0"
    losses = pd.read_csv(run / "losses.csv")
    assert list(losses["epoch"]) == [1, 2]
    assert {"total", "temporal_coherence", "causality_action_reward", "proportionality_action",
            "repeatability_action", "yield_action", "yield_action_reward", "seconds"} <= set(losses.columns)
    states = np.load(run / "states.npz")["states"]
    assert states.shape == (800, 5) and np.isfinite(states).all()
    payload = torch.load(run / "encoder.pt", weights_only=True)
    assert payload["format_version"] == 1 and payload["epoch"] == 2
    assert payload["dataset"]["sha256"] == str(np.load(run / "states.npz")["dataset_sha256"])
    assert payload["encoder_config"]["arch"] == "early_fusion"
    assert (run / "config.yaml").read_text().count("set1") >= 1
    assert (run / "losses.png").read_bytes()[:4] == b"\x89PNG"
    again = srl("train-srl", "priors=set1", *FAST, cwd=dataset_workspace)
    assert again.returncode == 0 and "nothing to do" in again.stderr
    changed = srl("train-srl", "priors=set1", "priors.epochs=3", "priors.batch_size=64", cwd=dataset_workspace)
    assert changed.returncode == 2 and "overwrite=true" in changed.stderr


@pytest.mark.slow
def test_same_seed_gives_same_losses_and_states(srl, dataset_workspace, monkeypatch):
    # two fresh `srl` processes (an env given), the second with glibc's own allocator settings: srl's (freed
    # memory kept in the process, srlcli.runtime.keep_freed_memory) move where bytes live, never a number
    for name in ALLOCATOR_SETTINGS:
        monkeypatch.delenv(name, raising=False)
    for run, env in (("a", {}), ("b", {"SRL_ALLOCATOR": "system"})):
        assert srl("train-srl", *FAST, f"run={run}", cwd=dataset_workspace, env=env).returncode == 0
    base = dataset_workspace / "outputs/small_square/srl"
    a, b = pd.read_csv(base / "a/losses.csv"), pd.read_csv(base / "b/losses.csv")
    pd.testing.assert_frame_equal(a.drop(columns="seconds"), b.drop(columns="seconds"))
    np.testing.assert_array_equal(np.load(base / "a/states.npz")["states"], np.load(base / "b/states.npz")["states"])


@pytest.mark.parametrize(("args", "needle"), [
    (("env=l_shape",), "no dataset for env 'l_shape'"),
    (("env=l_shape",), "run `srl collect env=l_shape` first"),
    (("priors=set9",), "unknown priors 'set9'; choose one of: autoencoder, forward, forward_autoencoder"),
    (("+priors.weights.smoothness=1.0",), "unknown prior 'smoothness'"),
    (("priors=set1", "priors.eps=0.0", *FAST), "no anchor found a partner under condition 'action'"),
    (("encoder=resnet",), "unknown encoder 'resnet'"),
    (("priors.batch_size=1",), "priors.batch_size=1"),
])
def test_bad_input_is_one_line_with_exit_2_and_no_checkpoint(srl, dataset_workspace, args, needle):
    proc = srl("train-srl", *args, "run=bad", cwd=dataset_workspace)
    assert proc.returncode == 2, proc.stderr
    assert needle in proc.stderr and "\n" not in proc.stderr.strip()
    assert not (dataset_workspace / "outputs/small_square/srl/bad/encoder.pt").exists()


def test_dataset_of_an_older_schema_is_refused(srl, dataset_workspace):
    data_dir = dataset_workspace / "outputs/small_square/data"
    with np.load(data_dir / "train.npz") as npz:
        payload = {k: npz[k] for k in npz.files}
    payload["schema_version"] = np.array(0)
    payload["meta"] = np.array(json.dumps({"schema_version": 0}))
    with open(data_dir / "old.npz", "wb") as f:
        np.savez(f, **payload)
    proc = srl("train-srl", "dataset=old", "run=old", cwd=dataset_workspace)
    assert proc.returncode == 2
    assert "schema 0" in proc.stderr and "\n" not in proc.stderr.strip()


def test_an_empty_dataset_file_is_one_line_with_exit_2(srl, tmp_path):
    data_dir = tmp_path / "outputs/small_square/data"
    data_dir.mkdir(parents=True)
    (data_dir / "train.npz").write_bytes(b"")  # a zero-byte file, as a full disk or a killed copy leaves
    for command in (("train-srl",), ("collect", "samples=200")):
        proc = srl(*command, cwd=tmp_path)
        assert proc.returncode == 2, (command, proc.stderr)
        line = proc.stderr.strip()
        assert "\n" not in line and "not a readable srl dataset" in line and "Traceback" not in line, line
    assert not (tmp_path / "outputs/small_square/srl").exists()


@pytest.mark.slow
def test_a_damaged_encoder_checkpoint_fails_its_weights_checksum(srl, dataset_workspace):
    proc = srl("train-srl", *FAST, "run=damaged", cwd=dataset_workspace)
    assert proc.returncode == 0, proc.stderr
    checkpoint = dataset_workspace / "outputs/small_square/srl/damaged/encoder.pt"
    raw = bytearray(checkpoint.read_bytes())
    original = load_encoder(checkpoint)[0].state_dict()
    middle = len(raw) // 2
    raw[middle:middle + 300] = bytes(b ^ 0x5A for b in raw[middle:middle + 300])  # 300 bytes flipped mid-file
    checkpoint.write_bytes(bytes(raw))
    changed = torch.load(checkpoint, weights_only=True)["state_dict"]  # torch itself reads it without a word
    assert any(not torch.equal(changed[k], original[k]) for k in original)
    with pytest.raises(SrlError, match="do not match their checksum"):
        load_encoder(checkpoint)
    rl = srl("train-rl", "state=srl", "state.encoder_run=damaged", "rl.episodes=2", cwd=dataset_workspace)
    assert rl.returncode == 2 and "do not match their checksum" in rl.stderr and "\n" not in rl.stderr.strip()


def test_a_dataset_missing_its_config_or_preview_gets_them_back(srl, dataset_workspace):
    data_dir = dataset_workspace / "outputs/small_square/data"
    (data_dir / "train.yaml").unlink()
    (data_dir / "train.preview.png").unlink()
    proc = srl("collect", "samples=800", "preview_frames=2", cwd=dataset_workspace)
    assert proc.returncode == 0, proc.stderr
    assert "rewrote its missing train.yaml and train.preview.png" in proc.stderr
    assert "samples: 800" in (data_dir / "train.yaml").read_text()
    assert (data_dir / "train.preview.png").read_bytes()[:4] == b"\x89PNG"


@pytest.mark.slow
def test_a_second_run_into_the_same_folder_is_refused_while_the_first_trains(srl, dataset_workspace):
    run = ("run=together", "priors.epochs=500")
    first = srl.start("train-srl", *run, "priors.lr=1e-3", cwd=dataset_workspace, stdout=subprocess.DEVNULL,
                      stderr=subprocess.DEVNULL, start_new_session=True)
    checkpoint = dataset_workspace / "outputs/small_square/srl/together/encoder.pt"
    try:
        deadline = time.monotonic() + 120
        while not checkpoint.exists():  # its first epoch is written: it holds the folder
            assert first.poll() is None and time.monotonic() < deadline
            time.sleep(0.2)
        second = srl("train-srl", *run, "priors.lr=2e-3", cwd=dataset_workspace)
        assert first.poll() is None, "the first run must still be training for this test to mean anything"
        assert second.returncode == 2 and "another srl process is making" in second.stderr, second.stderr
        assert "\n" not in second.stderr.strip()
    finally:
        os.killpg(first.pid, signal.SIGKILL)
        first.wait()
    assert read_checkpoint_config(checkpoint)["priors"]["lr"] == 1e-3  # the first run's, untouched


def read_checkpoint_config(path: Path) -> dict:
    from srlcli.srl.checkpoint import read_checkpoint

    return read_checkpoint(path)["config"]


@pytest.mark.slow
def test_a_diverging_run_exits_2_naming_the_prior(srl, dataset_workspace):
    data_dir = dataset_workspace / "outputs/small_square/data"
    with np.load(data_dir / "train.npz") as npz:
        payload = {k: npz[k] for k in npz.files}
    payload["lidar"] = np.full_like(payload["lidar"], np.nan)
    with open(data_dir / "broken.npz", "wb") as f:
        np.savez(f, **payload)
    proc = srl("train-srl", "dataset=broken", "run=broken", *FAST, cwd=dataset_workspace)
    assert proc.returncode == 2
    assert "diverged first" in proc.stderr and "no epoch finished, no checkpoint" in proc.stderr
    assert not (dataset_workspace / "outputs/small_square/srl/broken/encoder.pt").exists()


@pytest.mark.parametrize(("name", "weights", "lr"), [
    ("set1", {"temporal_coherence": 1, "causality_action_reward": 5, "proportionality_action": 5,
              "repeatability_action": 5}, 1e-3),
    ("set2", {"temporal_coherence": 1, "causality_action_reward": 5, "proportionality_reward": 5,
              "repeatability_reward": 5}, 1e-3),
    ("set3", {"temporal_coherence_continuous": 1, "causality_continuous": 1, "proportionality_continuous": 1,
              "repeatability_continuous": 1}, 5e-4),
    ("set4", {"temporal_coherence_continuous": 1, "causality_continuous": 1,
              "proportionality_continuous_reward": 1, "repeatability_continuous_reward": 1}, 5e-4),
    ("set3_reward_causality", {"temporal_coherence_continuous": 1, "causality_continuous_reward": 1,
                               "proportionality_continuous": 1, "repeatability_continuous": 1}, 5e-4),
    ("no_conditions", {"temporal_coherence": 1, "causality_unconditioned": 1, "proportionality_unconditioned": 1,
                       "repeatability_unconditioned": 1}, 5e-4),
    ("set3_early_fusion", {"temporal_coherence_continuous": 1, "causality_continuous": 2,
                           "proportionality_continuous": 1, "repeatability_continuous": 1}, 5e-4),
])
def test_prior_sets_hold_exactly_the_thesis_priors_weights_and_parameters(name, weights, lr):
    priors = prior_set(name)
    assert dict(priors.weights) == weights
    assert (priors.lr, priors.batch_size, priors.epochs) == (lr, 256, 20)
    assert (priors.eps, priors.kappa, priors.mu, priors.alpha, priors.beta) == (0.01, 0.01, 0.1, 2.0, 10.0)


@pytest.mark.slow
def test_multirun_trains_one_encoder_per_prior_set(srl, dataset_workspace):
    proc = srl("train-srl", "-m", "priors=set3,set4", "priors.epochs=1", "priors.batch_size=64", cwd=dataset_workspace)
    assert proc.returncode == 0, proc.stderr
    for name in ("set3", "set4"):
        assert (dataset_workspace / f"outputs/small_square/srl/{name}-early_fusion-seed0/encoder.pt").exists()
