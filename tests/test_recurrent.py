"""The recurrent encoder (thesis 4.2.3, fig. 4.8): the sequence memory, training on sequences, the hidden
state at rollout, the checkpoint, and the pipeline with `srl` as a user runs it."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import torch
from conftest import ok

from srlcli.config import compose_config, load_learner, load_robot, load_room
from srlcli.data.dataset import load_dataset
from srlcli.data.episodes import steps_in_episode
from srlcli.rl.loop import RlLoop
from srlcli.rl.state import EncoderState
from srlcli.schema import PriorSetConfig
from srlcli.sim.env import NavigationEnv
from srlcli.srl.checkpoint import load_encoder
from srlcli.srl.encoders import ObservationSpec, build_encoder
from srlcli.srl.memory import SequenceError, SrlMemory, sequence_schedule
from srlcli.srl.trainer import SrlData, encode_dataset, train_encoder

SPEC = ObservationSpec((24, 32, 3), 40, 3.5)
# A small but real recurrent encoder and training: L = 4, batch 16, one epoch.
SMALL = ("method=recurrent", "encoder.sequence_length=4", "encoder.lstm_hidden=32", "priors.epochs=1",
         "priors.batch_size=16")
REC_RUN = "outputs/small_square/srl/set3_recurrent-recurrent-seed0"
WORKSPACE = pytest.mark.xdist_group("recurrent_workspace")  # its tests on one worker, which builds it once


def small_encoder(seed: int = 0, **options):
    torch.manual_seed(seed)
    return build_encoder("recurrent", SPEC, lstm_hidden=32, **options)


def obs(lidar: np.ndarray) -> dict[str, np.ndarray]:
    return {"camera": np.zeros((24, 32, 3), np.uint8), "lidar": lidar.astype(np.float32)}


@pytest.fixture(scope="module")
def workspace(tmp_path_factory, srl) -> Path:
    """A real 800-sample small-square dataset, and a small recurrent and an early-fusion encoder trained on it."""
    cwd = tmp_path_factory.mktemp("recurrent")
    ok(srl("collect", "samples=800", "preview_frames=2", cwd=cwd))
    ok(srl("train-srl", *SMALL, cwd=cwd))
    ok(srl("train-srl", "priors.epochs=1", "priors.batch_size=64", cwd=cwd))
    return cwd


# ---- the sequence memory ----

def test_the_memory_purges_the_oldest_whole_episode_when_full():
    memory = SrlMemory(10, None, 2)
    sample = 0
    for length in (4, 3, 5):  # 12 samples into 10: the first episode (4) must go whole
        for step in range(length):
            memory.add(obs(np.array([sample, step])), np.zeros(2), 0.0, last=step == length - 1)
            sample += 1
    assert list(memory.lengths) == [3, 5] and len(memory) == 8
    arrays = memory.arrays()
    assert arrays["lidar"][:, 0].tolist() == list(range(4, 12))  # oldest first, nothing of episode 1 left
    assert arrays["lidar"][:, 1].tolist() == [0, 1, 2, 0, 1, 2, 3, 4]  # every stored episode from its start
    assert np.flatnonzero(arrays["episode_end"]).tolist() == [2, 7]
    # an episode still being added is the newest; a fill purges the oldest complete one first
    for step in range(3):
        memory.add(obs(np.array([sample, step])), np.zeros(2), 0.0, last=False)
        sample += 1
    assert list(memory.lengths) == [5] and memory.open == 3 and len(memory) == 8
    restored = SrlMemory(10, None, 2)
    restored.load_state_dict(memory.state_dict())
    assert all(np.array_equal(restored.arrays()[k], memory.arrays()[k]) for k in arrays)
    assert list(restored.lengths) == [5] and restored.open == 3


def test_an_episode_longer_than_the_memory_is_refused():
    memory = SrlMemory(3, None, 2)
    for _ in range(3):
        memory.add(obs(np.zeros(2)), np.zeros(2), 0.0, last=False)
    with pytest.raises(ValueError, match="longer than the SRL memory"):
        memory.add(obs(np.zeros(2)), np.zeros(2), 0.0, last=False)


def test_sequences_stay_in_one_episode_and_every_trained_sample_has_its_context():
    """Every sequence the encoder is fed during an epoch: one episode, consecutive steps, the judged sample
    (position L-1) with L-1 steps before it and its next step (position L) inside the episode."""
    rng = np.random.default_rng(0)
    lengths = rng.integers(1, 12, size=60)
    episode = np.repeat(np.arange(len(lengths)), lengths)
    end = np.zeros(len(episode), bool)
    end[np.cumsum(lengths) - 1] = True
    step = steps_in_episode(end)
    n = len(episode)
    lidar = np.ones((n, 40), np.float32)
    lidar[:, 0], lidar[:, 1] = episode, step  # who each observation is
    arrays = {"camera": rng.integers(0, 255, (n, 24, 32, 3), dtype=np.uint8), "lidar": lidar,
              "action": rng.uniform(-0.2, 0.2, (n, 2)).astype(np.float32), "reward": rng.random(n).astype(np.float32),
              "episode_end": end}
    length = 5
    data = SrlData.from_arrays(arrays, torch.device("cpu"), length)
    seen = []
    encoder = small_encoder()
    encoder.register_forward_pre_hook(lambda module, args: seen.append(args[0]["lidar"][..., :2].clone()))
    priors = PriorSetConfig(name="t", weights={"causality_continuous": 1.0, "proportionality_continuous": 1.0},
                            batch_size=16, epochs=1)
    history = train_encoder(encoder, data, priors, seed=0)
    assert history[0].steps == len(data.memory.candidates) // 16 == len(seen) > 0
    for batch in seen:
        ep, st = batch[..., 0], batch[..., 1]
        assert batch.shape[1] == length + 1
        assert (ep == ep[:, :1]).all()  # never across an episode boundary
        assert (st[:, 1:] - st[:, :-1] == 1).all()  # consecutive steps, no padding
        assert (st[:, 0] >= 0).all() and (st[:, length - 1] >= length - 1).all()
        ends = torch.as_tensor(lengths)[ep[:, length].long()] - 1
        assert (st[:, length] <= ends).all()  # the next observation is in the episode too
    # samples without L-1 steps of context are never judged
    assert (step[data.memory.candidates] >= length - 1).all() and not end[data.memory.candidates].any()


def test_batch_and_lr_halve_per_doubling_of_the_length_beyond_16():
    assert sequence_schedule(8, 128, 3e-4) == (128, 3e-4)
    assert sequence_schedule(16, 128, 3e-4) == (128, 3e-4)
    assert sequence_schedule(32, 128, 3e-4) == (64, 1.5e-4)
    assert sequence_schedule(64, 128, 3e-4) == (32, 7.5e-5)


# ---- the hidden state at rollout ----

def test_the_hidden_state_is_carried_through_an_episode_and_reset_at_its_start():
    state = EncoderState(small_encoder())
    a, b = obs(np.full(40, 0.5)), obs(np.full(40, 3.0))
    first = state(a, {})
    after_b = [state(b, {}) for _ in range(3)][-1]
    assert not np.allclose(state(a, {}), first)  # the same observation, seen with memory: another state
    state.reset()
    assert np.array_equal(state(a, {}), first)  # an episode start: the zero hidden state again
    state.reset()
    assert not np.allclose(state(b, {}), after_b)


def test_every_rl_episode_starts_from_the_zero_hidden_state():
    """Every episode starts from the same pose; with the reset, every episode's first state is the same."""
    env = NavigationEnv(load_room("small_square", ["max_steps=6"]), load_robot("waffle_pi"))
    try:
        rl = load_learner(overrides=["episodes=3", "batch_size=4"])
        state = EncoderState(small_encoder())
        loop = RlLoop(env, state, 5, rl, seed=0, device=torch.device("cpu"))
        for _ in range(3):
            loop.run_episode()
    finally:
        env.close()
    starts = np.concatenate([[0], np.cumsum([log.steps for log in loop.logs])[:-1]])
    firsts = loop.replay.s[starts]
    assert np.array_equal(firsts[0], firsts[1]) and np.array_equal(firsts[0], firsts[2])
    assert not np.allclose(loop.replay.s[1], firsts[0])  # and within the episode it moves on


# ---- the checkpoint and the pipeline ----

def test_choosing_an_encoder_never_changes_the_prior_set_and_a_method_chooses_both():
    # an encoder alone keeps the prior set: set 3 by default, whatever the architecture
    for encoder in ("recurrent", "recurrent_window", "recurrent_late_fusion", "late_fusion"):
        for command in ("train_srl", "train_rl", "evaluate", "plot", "sweep"):
            learned = ["state=srl"] if command == "train_rl" else []  # train-rl's default, gt, has no prior set
            assert compose_config(command, [f"encoder={encoder}", *learned]).priors.name == "set3", (encoder, command)
    # method=recurrent: the encoder with the thesis's recurrent training (4.2.3)
    cfg = compose_config("train_srl", ["method=recurrent"])
    assert (cfg.encoder.name, cfg.priors.name) == ("recurrent", "set3_recurrent")
    assert cfg.priors.weights.temporal_coherence_continuous == 0.0
    assert (cfg.priors.lr, cfg.priors.batch_size, cfg.priors.epochs) == (3e-4, 128, 30)
    assert compose_config("train_srl", ["method=recurrent", "priors=set2"]).priors.name == "set2"  # explicit wins
    assert compose_config("train_srl", []).priors.name == "set3"
    window = compose_config("train_srl", ["method=recurrent_window"])  # the same encoder, 10 epochs, window
    assert (window.encoder.arch, window.encoder.context, window.encoder.lstm_hidden) == ("recurrent", "window", 256)
    assert (window.priors.name, window.priors.epochs, window.priors.lr) == ("set3_recurrent_short", 10, 3e-4)
    assert cfg.encoder.context is None  # the thesis's recurrent encoder carries its state through the episode


@WORKSPACE
@pytest.mark.slow
def test_a_recurrent_checkpoint_reloads_to_identical_outputs(workspace):
    run = workspace / REC_RUN
    first, meta = load_encoder(run / "encoder.pt")
    second, _ = load_encoder(run / "encoder.pt")
    assert meta["recurrent"] and first.recurrent and meta["encoder_config"]["sequence_length"] == 4
    arrays = load_dataset(workspace / "outputs/small_square/data/train.npz").arrays
    seq = {"camera": torch.as_tensor(arrays["camera"][None, :30]), "lidar": torch.as_tensor(arrays["lidar"][None, :30])}
    with torch.no_grad():
        assert torch.equal(first(seq)[0], second(seq)[0])
    # the states train-srl stored are the reloaded encoder's, episode by episode from the zero state ...
    data = SrlData.from_arrays(arrays, torch.device("cpu"))
    stored = np.load(run / "states.npz")["states"]
    assert np.allclose(encode_dataset(first, data), stored, atol=1e-5)
    # ... and what the RL state source computes one step at a time
    state = EncoderState(first)
    length = int(np.flatnonzero(arrays["episode_end"])[0]) + 1
    stepped = np.stack([state({"camera": arrays["camera"][t], "lidar": arrays["lidar"][t]}, {})
                        for t in range(length)])
    assert np.allclose(stepped, stored[:length], atol=1e-5)


@WORKSPACE
@pytest.mark.slow
def test_window_context_states_see_exactly_the_last_l_observations(workspace):
    """context=window: each state is the LSTM's from zero over the episode's last L observations, the same
    one step at a time (rollout) as over a dataset (evaluation), and blind to anything older."""
    arrays = load_dataset(workspace / "outputs/small_square/data/train.npz").arrays
    encoder, _ = load_encoder(workspace / REC_RUN / "encoder.pt")
    encoder.context = "window"
    length = encoder.sequence_length  # 4
    data = SrlData.from_arrays(arrays, torch.device("cpu"))
    batch = encode_dataset(encoder, data)
    ends = np.flatnonzero(arrays["episode_end"])
    first, last = ends[0] + 1, ends[1]  # the second episode: not the dataset's start
    assert last - first + 1 > length + 2
    state = EncoderState(encoder)
    stepped = np.stack([state({"camera": arrays["camera"][t], "lidar": arrays["lidar"][t]}, {})
                        for t in range(first, last + 1)])
    assert np.allclose(stepped, batch[first:last + 1], atol=1e-5)
    seq = lambda a, b: {k: torch.as_tensor(arrays[k][None, a:b]) for k in ("camera", "lidar")}  # noqa: E731
    t = first + length + 1
    with torch.no_grad():
        assert torch.allclose(encoder(seq(t - length + 1, t + 1))[0][0, -1], torch.as_tensor(batch[t]), atol=1e-5)
    older = (last + 30) % len(arrays["reward"])  # an observation from another episode
    history = [older, *range(first, t + 1)]
    state.reset()  # seen more than L steps back, it changes nothing ...
    for u in history:
        got = state({"camera": arrays["camera"][u], "lidar": arrays["lidar"][u]}, {})
    assert np.allclose(got, batch[t], atol=1e-5)
    episode = EncoderState(load_encoder(workspace / REC_RUN / "encoder.pt")[0])  # ... with context=episode it does
    for u in history:
        carried = episode({"camera": arrays["camera"][u], "lidar": arrays["lidar"][u]}, {})
    episode.reset()
    for u in history[1:]:
        without = episode({"camera": arrays["camera"][u], "lidar": arrays["lidar"][u]}, {})
    assert not np.allclose(carried, without, atol=1e-5)


RL_ARGS = ("state=srl", "method=recurrent", "rl.episodes=3", "env.max_steps=20", "rl.batch_size=16")


@WORKSPACE
@pytest.mark.slow
def test_the_pipeline_runs_on_a_recurrent_encoder(srl, workspace):
    ok(srl("train-rl", *RL_ARGS, cwd=workspace))
    actor = torch.load(workspace / "outputs/small_square/rl/set3_recurrent-recurrent-target0-seed0/actor.pt",
                       weights_only=True)
    assert actor["encoder"]["path"].endswith("srl/set3_recurrent-recurrent-seed0/encoder.pt")
    ok(srl("evaluate", "method=recurrent", "state=srl", cwd=workspace))
    ok(srl("plot", "method=recurrent", "state=srl", "what=srl", "tsne_samples=200", cwd=workspace))
    assert (workspace / REC_RUN / "figures/pca.png").exists()
    assert (workspace / REC_RUN / "pc_correlation.csv").exists()


@WORKSPACE
@pytest.mark.slow
def test_compare_puts_the_recurrent_and_non_recurrent_representations_side_by_side(srl, workspace):
    ok(srl("train-rl", *RL_ARGS, cwd=workspace))  # nothing to do if the pipeline test made it
    # a test set gathered by the recurrent encoder's actor (E.1): its hidden state resets every episode
    ok(srl("collect", "name=test", "samples=150", "preview_frames=2", "policy=actor",
           "actor_run=set3_recurrent-recurrent-target0-seed0", cwd=workspace))
    proc = ok(srl("compare", "env=small_square", "test_dataset=test", "tsne_samples=100", cwd=workspace))
    out = workspace / "outputs/small_square/compare/rq2"
    assert {"pca.png", "tsne.png", "near_wall_pca.png", "test_pca.png", "test_tsne.png", "rewards.png",
            "pc_correlation.csv", "pc_correlation.md", "summary.csv"} <= {p.name for p in out.iterdir()}
    table = pd.read_csv(out / "pc_correlation.csv")
    runs = ["set3-early_fusion-seed0", "set3_recurrent-recurrent-seed0"]
    assert table["run"].unique().tolist() == runs
    assert set(table["set"]) == {"train", "train_near_wall", "test"}
    assert (table[["PC1", "PC2", "PC3", "PC4"]].abs() <= 1).all().all()
    summary = pd.read_csv(out / "summary.csv")
    assert summary["run"].tolist() == runs and summary["episodes"].tolist()[1] == 3
    assert "set3_recurrent-recurrent-seed0: GTC mean train" in proc.stderr
    bad = srl("compare", "env=small_square", "runs=[set3-early_fusion-seed0,nope]", "name=bad", cwd=workspace)
    assert bad.returncode == 2 and "no finished SRL run 'nope'" in bad.stderr.strip()
    assert not (workspace / "outputs/small_square/compare/bad").exists()


@WORKSPACE
@pytest.mark.slow
def test_online_srl_retrains_a_recurrent_encoder_on_sequences(srl, workspace):
    args = ("state=srl_online", "method=recurrent", "rl.episodes=3", "env.max_steps=20", "rl.batch_size=16",
            "state.online.every=2", "state.online.epochs=1", "state.online.memory=2000", "priors.batch_size=4")
    ok(srl("train-rl", *args, cwd=workspace))
    run = workspace / "outputs/small_square/rl/set3_recurrent-recurrent-online-target0-seed0"
    retrained = torch.load(run / "encoder.pt", weights_only=True)
    original = torch.load(workspace / REC_RUN / "encoder.pt", weights_only=True)
    assert retrained["recurrent"]
    assert any(not torch.equal(retrained["state_dict"][k], v) for k, v in original["state_dict"].items()
               if v.is_floating_point())


@WORKSPACE
@pytest.mark.parametrize("args, needle, made", [
    (("train-srl", *SMALL, "encoder.sequence_length=400", "run=too_long"),
     "sequence length 400 is longer than every episode of outputs/small_square/data/train.npz (the longest has",
     "outputs/small_square/srl/too_long"),
    (("train-srl", *SMALL, "priors.batch_size=128", "max_samples=100", "run=too_few"),
     "fewer than one batch of 128 sequences; collect more (collect.samples), or lower encoder.sequence_length or "
     "priors.batch_size", "outputs/small_square/srl/too_few"),
    (("train-rl", "state=srl", "encoder=early_fusion", f"state.encoder_path={REC_RUN}/encoder.pt"),
     "is recurrent (an LSTM over sequences, arch recurrent) but encoder=early_fusion is not; pass encoder=recurrent",
     "outputs/small_square/rl/set3-early_fusion-target0-seed0"),
    (("train-rl", "state=srl", "encoder=recurrent", "priors=set3",
      "state.encoder_path=outputs/small_square/srl/set3-early_fusion-seed0/encoder.pt"),
     "is not recurrent (arch early_fusion) but encoder=recurrent is; pass encoder=early_fusion",
     "outputs/small_square/rl/set3-recurrent-target0-seed0"),
    (("train-srl", "encoder=recurrent", "encoder.dropout=1.0"), "encoder.dropout=1.0 is out of range: must be in "
                                                                "[0, 1)", "outputs/small_square/srl/x"),
    (("train-srl", "encoder=recurrent", "encoder.sequence_length=0"), "encoder.sequence_length=0 is out of range",
     "outputs/small_square/srl/x"),
    (("train-rl", "state=srl", "encoder=recurrent", "encoder.context=forever", "run=bad_context",
      f"state.encoder_path={REC_RUN}/encoder.pt"),
     "encoder.context='forever' is out of range: use episode", "outputs/small_square/rl/bad_context"),
])
@pytest.mark.slow
def test_bad_recurrent_input_is_one_line_with_exit_2_and_writes_nothing(srl, workspace, args, needle, made):
    proc = srl(*args, "rl.episodes=2", cwd=workspace) if args[0] == "train-rl" else srl(*args, cwd=workspace)
    assert proc.returncode == 2, proc.stderr
    line = proc.stderr.strip()
    assert "\n" not in line and needle in line, line
    assert not (workspace / made).exists()


def test_sequence_error_names_the_longest_episode():
    end = np.zeros(30, bool)
    end[[9, 19, 29]] = True  # three episodes of 10
    from srlcli.srl.memory import check_sequences

    assert check_sequences(end, 4, 18) == 3 * 6  # steps 3..8 of each episode head a sequence of 4
    with pytest.raises(SequenceError, match="the longest has 10 steps.*at most 9"):
        check_sequences(end, 11, 1)
    with pytest.raises(SequenceError, match="3 episodes with only 18 samples"):
        check_sequences(end, 4, 19)
