"""Recurrent training that can learn a memory: a burn-in before each window (R2D2) and sequences from the episode's
start with truncated backpropagation (priors.sequences, burn_in, tbptt), checked against the LSTM run by hand."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from srlcli.data.episodes import steps_in_episode
from srlcli.schema import PriorSetConfig
from srlcli.srl.encoders import ObservationSpec, build_encoder
from srlcli.srl.trainer import PriorLoss, SrlData, train_encoder

SPEC = ObservationSpec((24, 32, 3), 40, 3.5)
PRIORS = dict(name="t", weights={"causality_continuous": 1.0, "proportionality_continuous": 1.0}, batch_size=8,
              epochs=1)


def episodes_data(lengths: list[int], sequence_length: int, **options) -> tuple[SrlData, np.ndarray]:
    """Random observations of episodes of ``lengths``; lidar beams 0 and 1 say each one's episode and step."""
    rng = np.random.default_rng(0)
    episode = np.repeat(np.arange(len(lengths)), lengths)
    end = np.zeros(len(episode), bool)
    end[np.cumsum(lengths) - 1] = True
    n = len(episode)
    lidar = rng.uniform(0.2, 3.5, (n, 40)).astype(np.float32)
    lidar[:, 0], lidar[:, 1] = episode, steps_in_episode(end)
    arrays = {"camera": rng.integers(0, 255, (n, 24, 32, 3), dtype=np.uint8), "lidar": lidar,
              "action": rng.uniform(-0.2, 0.2, (n, 2)).astype(np.float32), "reward": rng.random(n).astype(np.float32),
              "episode_end": end}
    return SrlData.from_arrays(arrays, torch.device("cpu"), sequence_length, **options), end


def encoder(seed: int = 0):
    torch.manual_seed(seed)
    return build_encoder("recurrent", SPEC, lstm_hidden=16, dropout=0.0).eval()


def by_hand(enc, data: SrlData, first: int, last: int) -> torch.Tensor:
    """The states of o_first .. o_last run through the LSTM from the zero state."""
    with torch.no_grad():
        states, _ = enc(data.observations(torch.arange(first, last + 1)[None]))
    return states[0]


def test_a_burn_in_sets_the_hidden_state_the_window_starts_from():
    length, burn_in = 4, 3
    data, end = episodes_data([12, 15, 9], length, burn_in=burn_in)
    steps = steps_in_episode(end)
    assert (steps[data.memory.candidates] >= length - 1 + burn_in).all()  # each head has its window and burn-in
    enc = encoder()
    loss = PriorLoss(PriorSetConfig(**PRIORS, sequences="window", burn_in=burn_in), data, np.random.default_rng(0))
    heads = data.memory.candidates[:6]
    with torch.no_grad():
        [(s_t, s_next)] = loss.encode(enc, [heads], [True])
    for i, t in enumerate(heads):  # forward, a burn-in is the same LSTM run over the longer window from zero
        states = by_hand(enc, data, t - length - burn_in + 1, t + 1)
        torch.testing.assert_close(s_t[i], states[-2])
        torch.testing.assert_close(s_next[i], states[-1])


def test_the_burn_in_runs_without_gradient():
    length, burn_in = 3, 4
    data, _ = episodes_data([20, 20, 20], length, burn_in=burn_in)
    enc = build_encoder("recurrent", SPEC, lstm_hidden=16)
    calls = []
    enc.register_forward_pre_hook(lambda module, args: calls.append((args[0]["lidar"].shape[1],
                                                                      torch.is_grad_enabled())))
    train_encoder(enc, data, PriorSetConfig(**PRIORS, burn_in=burn_in), seed=0)
    assert calls and calls[0::2] == [(burn_in, False)] * (len(calls) // 2)  # the burn-in: no graph
    assert calls[1::2] == [(length + 1, True)] * (len(calls) // 2)  # then the window, trained


def test_an_episode_sequence_gives_the_state_of_the_whole_episode_so_far():
    data, end = episodes_data([7, 13, 10], 4, sequences="episode")
    steps = steps_in_episode(end)
    assert (steps[data.memory.candidates] == 0).any()  # every step heads a sequence, the first included
    enc = encoder()
    for tbptt in (0, 3):  # the cut changes the gradient only, never the states
        loss = PriorLoss(PriorSetConfig(**PRIORS, sequences="episode", tbptt=tbptt), data, np.random.default_rng(0))
        heads = np.array([0, 5, 7, 12, 19, 21, 28])
        with torch.no_grad():
            [(s_t, s_next)] = loss.encode(enc, [heads], [True])
        for i, t in enumerate(heads):
            states = by_hand(enc, data, t - steps[t], t + 1)
            torch.testing.assert_close(s_t[i], states[-2])
            torch.testing.assert_close(s_next[i], states[-1])


def test_truncated_backpropagation_cuts_the_gradient_every_k_steps():
    enc = encoder()
    features = torch.randn(3, 12, enc.lstm.input_size, requires_grad=True)
    lengths = torch.tensor([12, 9, 4])  # packed: longest first
    forward = {}
    for tbptt, reaches_back in ((0, True), (5, False)):
        states = enc.recur_episodes(features, lengths, tbptt)
        forward[tbptt] = states.detach()
        (grad,) = torch.autograd.grad(states[1, 7].sum(), features)  # step 7 lies in the second chunk of 5
        assert grad[1, 5:8].abs().sum() > 0 and grad[1, 8:].abs().sum() == 0  # its own chunk, nothing later
        assert bool(grad[1, :5].abs().sum() > 0) == reaches_back  # cut at step 5, or back to the start
        assert grad[[0, 2]].abs().sum() == 0  # the other episodes play no part
    torch.testing.assert_close(forward[0], forward[5])  # the cut changes the gradient, never the states
    alone, _ = enc.recur(features[2:, :4].detach())  # packed: the short episode as if run by itself
    torch.testing.assert_close(forward[0][2, :4], alone[0])


def test_training_on_episode_sequences_with_a_cut_runs_and_learns():
    data, _ = episodes_data([30, 25], 4, sequences="episode")
    enc = build_encoder("recurrent", SPEC, lstm_hidden=16)
    before = [p.detach().clone() for p in enc.parameters()]
    [log] = train_encoder(enc, data, PriorSetConfig(**PRIORS, sequences="episode", tbptt=5), seed=0)
    assert np.isfinite(log.total) and log.steps > 0
    assert any(not torch.equal(a, b.detach()) for a, b in zip(before, enc.parameters(), strict=True))


@pytest.mark.parametrize(("args", "needle"), [
    (("priors.burn_in=4",), "sees one observation; sequences, burn_in and tbptt train a recurrent encoder"),
    (("method=recurrent", "priors.tbptt=8"), "truncates an episode sequence: set priors.sequences=episode"),
    (("method=recurrent", "priors.sequences=episode", "priors.burn_in=2"), "has nothing to burn in"),
    (("method=recurrent", "priors.sequences=whole"), "priors.sequences='whole' is out of range"),
])
def test_a_sequence_option_that_cannot_apply_is_refused(srl, tmp_path, args, needle):
    proc = srl("train-srl", *args, "run=bad", cwd=tmp_path)
    assert proc.returncode == 2, proc.stderr
    assert needle in proc.stderr and "\n" not in proc.stderr.strip()
