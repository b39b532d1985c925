"""The private fast paths and their plain public twins compute the same: DDPG's and SAC's Adam steps and Polyak
updates (torch's private kernels, and SAC's temperature step written out, vs ``opt.step()`` and ``lerp_``) and
the partner search's keys (numpy's PCG64 stream computed from its private state vs numpy's own draws). A torch or
numpy upgrade that changes a private path fails here, naming the path; the fast path stays the default, and
refuses to run where its private pieces are gone rather than fall back quietly.

tests/test_ddpg.py pins the default path's numbers over a whole loop and tests/test_pairing.py the search against
a frozen reference; these hold the switch ``fast=False`` to the same bits.
"""

from __future__ import annotations

import inspect

import numpy as np
import pytest
import torch

from srlcli.rl.ddpg import DDPG, FAST_KERNELS, ReplayMemory, mlp, run_mlp
from srlcli.rl.sac import SAC
from srlcli.srl import pairing
from srlcli.srl.pairing import PairMemory, find_action_partners, find_partners

# -- DDPG: torch's private kernels vs Optimizer.step and lerp_ ---------------------------------------------------

# The thesis's DDPG and TD3's changes (two critics in one optimiser, a delayed actor, target noise from torch's
# generator) on the navigation heads, and a gym task's Box heads.
AGENTS = {
    "thesis": dict(low=(0.0, -0.2), high=(0.15, 0.2)),
    "td3": dict(low=(0.0, -0.2), high=(0.15, 0.2), critics=2, policy_delay=2, target_noise=0.2),
    "box": dict(low=(-1.0, -2.0, 0.0), high=(1.0, 2.0, 0.5), heads="box"),
}


@pytest.fixture(autouse=True)
def one_torch_thread():
    """One thread, as train-rl runs: these networks are too small to share, and two threads on a busy machine
    wait on each other."""
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(threads)


def agent(case: str, **kwargs) -> DDPG:
    torch.manual_seed(0)
    return DDPG(5, [32, 32], gamma=0.99, rho=0.9, lr_critic=1e-3, lr_actor=1e-3, **AGENTS[case], **kwargs)


def batches(action_dim: int, count: int = 25, batch: int = 16) -> list[tuple[np.ndarray, ...]]:
    memory = ReplayMemory(200, 5, action_dim)
    rng = np.random.default_rng(3)
    for _ in range(200):
        memory.add(rng.standard_normal(5), rng.uniform(-0.2, 0.2, action_dim), float(rng.standard_normal()),
                   rng.standard_normal(5), bool(rng.random() < 0.1))
    return list(memory.batches(count, batch, rng))


def train(a: DDPG, data: list[tuple[np.ndarray, ...]]) -> list[tuple[float, float | None]]:
    torch.manual_seed(1)  # TD3's target noise: the same draws for both agents
    return [(log.critic_loss, log.actor_loss) for log in (a.update(b) for b in data)]


def tensors(a: DDPG) -> dict[str, torch.Tensor]:
    """Every network weight and every optimiser state tensor, by name."""
    out = {}
    for name, value in a.state_dict().items():
        if name.endswith("_opt"):
            out |= {f"{name}.{i}.{k}": t for i, s in value["state"].items() for k, t in s.items()}
        elif isinstance(value, dict):
            out |= {f"{name}.{k}": t for k, t in value.items()}
    return out


@pytest.mark.parametrize("case", list(AGENTS))
def test_ddpgs_fast_update_is_the_plain_optimizer_step_and_lerp_bit_for_bit(case):
    fast, plain = agent(case), agent(case, fast=False)
    data = batches(len(AGENTS[case]["low"]))
    logs_fast, logs_plain = train(fast, data), train(plain, data)
    diverged = ("DDPG's fast path (torch._fused_adam_, torch._foreach_add_, torch._foreach_lerp_) diverged from "
                "its plain twin DDPG(fast=False) (Optimizer.step, Tensor.lerp_)")
    assert logs_fast == logs_plain, f"{diverged}: losses differ"
    got, want = tensors(fast), tensors(plain)
    assert got.keys() == want.keys()
    for name in want:
        assert torch.equal(got[name], want[name]), f"{diverged} in {name}"


def test_ddpgs_fast_polyak_update_is_one_lerp_per_parameter_bit_for_bit():
    fast, plain = agent("td3"), agent("td3", fast=False)
    with torch.no_grad():
        for a in (fast, plain):
            torch.manual_seed(2)
            for p in a._sources:
                p.add_(torch.randn_like(p))
    fast.soft_update(), plain.soft_update()
    for i, (f, p) in enumerate(zip(fast._targets, plain._targets, strict=True)):
        assert torch.equal(f, p), f"torch._foreach_lerp_ diverged from Tensor.lerp_ in target parameter {i}"
    assert not torch.equal(fast._targets[0], fast.actor.net[0].weight)  # the targets moved, not onto the nets


@pytest.mark.parametrize("case", ["thesis", "td3"])
def test_ddpgs_fused_adam_is_the_textbook_adam_up_to_rounding(case):
    """The fast path's kernel (torch's fused Adam) against torch.optim.Adam(fused=False, foreach=False), Adam's
    per-parameter reference loop. Not bit-equal: the fused kernel evaluates the same formula in its own order of
    float32 operations (vectorised, its scalars such as the bias corrections combined beforehand), so the two
    differ by about an ulp per step, and the updates carry that along: at most 7.4e-8 on any weight or moment
    after these 25 updates (torch 2.13 CPU), two thirds of the tensors still equal. Hence atol 5e-7 (and rtol
    1e-5); a wrong step (a learning rate, a beta, a bias correction) misses it by orders of magnitude."""
    fast, textbook = agent(case), agent(case, fast=False)
    textbook.critic_opt = torch.optim.Adam(textbook._critic_params, lr=1e-3, fused=False, foreach=False)
    textbook.actor_opt = torch.optim.Adam(textbook._actor_params, lr=1e-3, fused=False, foreach=False)
    data = batches(2)
    train(fast, data), train(textbook, data)
    got, want = tensors(fast), tensors(textbook)
    for name in want:
        torch.testing.assert_close(got[name].float(), want[name].float(), rtol=1e-5, atol=5e-7,
                                   msg=lambda m, name=name: f"fused Adam diverged from Adam's reference in {name}: {m}")


def test_ddpg_takes_the_fast_path_by_default(monkeypatch):
    assert inspect.signature(DDPG).parameters["fast"].default is True and agent("thesis").fast
    calls = {"step": 0, "lerp": 0}
    adam_step, foreach_lerp = torch.optim.Adam.step, torch._foreach_lerp_

    def step(self, *args, **kwargs):
        calls["step"] += 1
        return adam_step(self, *args, **kwargs)

    def lerp(*args, **kwargs):
        calls["lerp"] += 1
        return foreach_lerp(*args, **kwargs)

    monkeypatch.setattr(torch.optim.Adam, "step", step)
    monkeypatch.setattr(torch, "_foreach_lerp_", lerp)
    data = batches(2, count=3)
    train(agent("thesis"), data)
    # Optimizer.step only for each optimiser's first step (which makes its state), the kernels after
    assert calls == {"step": 2, "lerp": 3}
    calls.update(step=0, lerp=0)
    train(agent("thesis", fast=False), data)
    assert calls == {"step": 6, "lerp": 0}


@pytest.mark.parametrize("kernel", FAST_KERNELS)
def test_ddpgs_fast_path_refuses_to_start_without_its_private_kernel(monkeypatch, kernel):
    monkeypatch.delattr(torch, kernel)
    with pytest.raises(RuntimeError, match=rf"torch\.{kernel}.*DDPG\(fast=False\)"):
        agent("thesis")
    assert not agent("thesis", fast=False).fast  # the plain path is there to choose, never taken quietly


def test_ddpgs_fast_path_names_its_switch_when_a_kernel_changed_signature(monkeypatch):
    a = agent("thesis")
    data = batches(2, count=2)
    a.update(data[0])  # the first step goes through Optimizer.step and makes the state

    def changed(*args, **kwargs):
        raise TypeError("_fused_adam_() got an unexpected keyword argument 'grad_scale'")

    monkeypatch.setattr(torch, "_fused_adam_", changed)
    with pytest.raises(RuntimeError, match=r"DDPG\(fast=False\)"):
        a.update(data[1])


# -- the networks' forward pass: run_mlp's kept (weight, bias) pairs vs nn.Sequential's own call --------------


@pytest.mark.parametrize("sizes", [[7, 64, 64, 3], [5, 2]])
def test_run_mlp_is_the_sequentials_own_forward_after_a_move_and_a_state_dict_load(sizes):
    """run_mlp runs the pairs mlp kept at construction: after .to() and load_state_dict (both change the
    parameters in place) they must still be the net's weights, so its output stays nn.Sequential's to the bit."""
    torch.manual_seed(0)
    net, other = mlp(sizes), mlp(sizes)
    x = torch.randn(9, sizes[0])
    assert torch.equal(run_mlp(net, x), net(x))
    net = net.to(torch.float32).to("cpu")
    net.load_state_dict(other.state_dict())
    assert torch.equal(run_mlp(net, x), other(x)) and torch.equal(run_mlp(net, x), net(x))
    with torch.no_grad():
        net[0].weight.add_(1.0)  # a step on the net's own parameter
    assert torch.equal(run_mlp(net, x), net(x)) and not torch.equal(run_mlp(net, x), other(x))


# -- SAC: the same kernels, and its temperature's Adam written out, vs Optimizer.step and lerp_ -----------------


def sac(**kwargs) -> SAC:
    torch.manual_seed(0)
    return SAC(5, [32, 32], (0.0, -0.2), (0.15, 0.2), gamma=0.99, rho=0.9, lr_critic=1e-3, lr_actor=1e-3,
               lr_alpha=3e-3, alpha_init=1.0, **kwargs)


def test_sacs_fast_update_is_the_plain_optimizer_step_and_lerp_bit_for_bit():
    """Both critics, the actor and the temperature (whose scalar Adam the fast path writes out) over 25 updates:
    the same losses, weights, optimiser moments and alpha, to the bit."""
    fast, plain = sac(), sac(fast=False)
    data = batches(2)
    logs_fast, logs_plain = train(fast, data), train(plain, data)
    diverged = ("SAC's fast path (torch._fused_adam_, torch._foreach_lerp_, the temperature's Adam written out) "
                "diverged from its plain twin SAC(fast=False) (Optimizer.step, Tensor.lerp_)")
    assert logs_fast == logs_plain, f"{diverged}: losses differ"
    assert fast.log_alpha.item() == plain.log_alpha.item() != 0.0, f"{diverged}: alpha"
    got, want = tensors(fast), tensors(plain)
    assert got.keys() == want.keys() and any(k.startswith("alpha_opt.") for k in want)
    for name in want:
        assert torch.equal(got[name], want[name]), f"{diverged} in {name}"


def test_sac_takes_the_fast_path_by_default(monkeypatch):
    assert inspect.signature(SAC).parameters["fast"].default is True and sac().fast
    calls = {"step": 0, "lerp": 0}
    adam_step, foreach_lerp = torch.optim.Adam.step, torch._foreach_lerp_
    monkeypatch.setattr(torch.optim.Adam, "step", lambda self, *a, **k: calls.update(step=calls["step"] + 1)
                        or adam_step(self, *a, **k))
    monkeypatch.setattr(torch, "_foreach_lerp_", lambda *a, **k: calls.update(lerp=calls["lerp"] + 1)
                        or foreach_lerp(*a, **k))
    data = batches(2, count=3)
    train(sac(), data)
    assert calls == {"step": 3, "lerp": 3}  # each of the three optimisers' first step only, which makes its state
    calls.update(step=0, lerp=0)
    train(sac(fast=False), data)
    assert calls == {"step": 9, "lerp": 0}


@pytest.mark.parametrize("kernel", FAST_KERNELS)
def test_sacs_fast_path_refuses_to_start_without_its_private_kernel(monkeypatch, kernel):
    monkeypatch.delattr(torch, kernel)
    with pytest.raises(RuntimeError, match=rf"torch\.{kernel}.*SAC\(fast=False\)"):
        sac()
    assert not sac(fast=False).fast


def test_sacs_written_out_temperature_step_refuses_an_adam_it_does_not_follow():
    a = sac()
    data = batches(2, count=2)
    a.update(data[0])
    a.alpha_opt.param_groups[0]["amsgrad"] = True  # not what _single_tensor_adam's plain branch computes
    with pytest.raises(RuntimeError, match=r"single-tensor Adam.*SAC\(fast=False\)"):
        a.update(data[1])


# -- the partner search: PCG64 computed from its state vs numpy's own draws --------------------------------------


def memory(n: int = 3000, seed: int = 5) -> PairMemory:
    """Sparse action matches (several scan rounds), a reward with plateaus and jumps (loose and strict reward
    conditions)."""
    rng = np.random.default_rng(seed)
    action = np.stack([rng.uniform(0, 0.15, n), rng.uniform(-0.2, 0.2, n)], axis=1)
    action[rng.choice(n, n // 10, replace=False)] = [0.15, 0.0]
    reward = np.cumsum(rng.normal(0.0, 0.03, n) * (rng.random(n) < 0.8)) % 2.0 - 1.0
    jumps = rng.choice(n, n // 50, replace=False)
    reward[jumps] = rng.choice([-20.0, 20.0], len(jumps))
    episode_end = np.zeros(n, dtype=bool)
    episode_end[jumps] = True
    return PairMemory.from_arrays(action, reward, episode_end)


def same_state(a: np.random.Generator, b: np.random.Generator) -> bool:
    return a.bit_generator.state == b.bit_generator.state


@pytest.mark.parametrize("held", [False, True], ids=["word_aligned", "half_word_held"])
@pytest.mark.parametrize("seed", range(6))
def test_the_pcg64_draw_is_numpys_own_bit_for_bit(seed, held):
    """``_draw`` on random layouts: float32 and float64 segments of odd and even sizes, places sparse (computed
    from the state) and dense (drawn whole), far past one table of steps, with and without the whole first
    segment's words."""
    layout = np.random.default_rng([seed, 1])
    segments = [(np.float32 if layout.random() < 0.7 else np.float64, int(layout.integers(0, 3 * pairing._FINE)))
                for _ in range(int(layout.integers(1, 6)))]
    segments[0] = (np.float32, segments[0][1])
    dense = layout.random(len(segments)) < 0.4
    places = [layout.choice(n, size=min(n, n // 4 if d else int(layout.integers(0, 20))), replace=False)
              for (_, n), d in zip(segments, dense, strict=True)]
    segment = np.concatenate([np.full(len(p), i) for i, p in enumerate(places)]).astype(np.int64)
    offset = np.concatenate(places).astype(np.int64)
    for first_whole in (False, True):
        fast, plain = np.random.default_rng(seed), np.random.default_rng(seed)
        if held:  # one float32 leaves the upper half of a 64-bit step held in the generator
            fast.random(1, dtype=np.float32), plain.random(1, dtype=np.float32)
        got, got_words = pairing._draw(fast, segments, segment, offset, first_whole)
        want, want_words = pairing._draw(plain, segments, segment, offset, first_whole, fast=False)
        diverged = f"the PCG64 stream computed from its state diverged from numpy's Generator.random ({segments})"
        np.testing.assert_array_equal(got, want, err_msg=diverged)
        if first_whole:  # the plain words keep the float32's 24 bits only
            np.testing.assert_array_equal(got_words >> 8, want_words >> 8, err_msg=f"{diverged}: words")
        assert same_state(fast, plain), f"{diverged}: the generator is left in another state"


@pytest.mark.parametrize("split", [1000, 333])
def test_the_partner_search_draws_the_same_with_and_without_the_fast_path(split):
    mem = memory()
    anchors = np.random.default_rng(8).choice(mem.candidates, size=128, replace=False)
    fast, plain = np.random.default_rng(2), np.random.default_rng(2)
    plain.random(1, dtype=np.float32), fast.random(1, dtype=np.float32)
    for step in range(3):  # consecutive calls on one generator, as in training
        for condition in ("action", "action_reward", "reward_variation"):
            for eps, kappa, mu in ((0.01, 0.01, 0.1), (0.05, 0.05, 0.05)):  # strict, then loose (dense)
                got = find_partners(mem, anchors, condition, fast, eps, kappa, mu, split)
                want = find_partners(mem, anchors, condition, plain, eps, kappa, mu, split, fast=False)
                where = f"find_partners({condition}, eps {eps}) step {step}: fast and plain draws diverged"
                np.testing.assert_array_equal(np.stack(got), np.stack(want), err_msg=where)
                assert same_state(fast, plain), f"{where}: random stream"
        got = find_action_partners(mem, anchors, fast, 0.01, 0.1, split)
        want = find_action_partners(mem, anchors, plain, 0.01, 0.1, split, fast=False)
        where = f"find_action_partners step {step}: fast and plain draws diverged"
        np.testing.assert_array_equal(np.stack(got), np.stack(want), err_msg=where)
        assert same_state(fast, plain), f"{where}: random stream"


def test_the_partner_search_takes_the_fast_draw_by_default(monkeypatch):
    for search in (find_partners, find_action_partners):
        assert inspect.signature(search).parameters["fast"].default is True
    calls = []
    fast_draw = pairing._draw_pcg64
    # the once-a-process check of numpy's stream draws through _draw_pcg64 too: made first, so that only the two
    # searches below are counted whichever test of this worker process ran one before
    pairing._check_pcg64_stream()
    monkeypatch.setattr(pairing, "_draw_pcg64",
                        lambda *args, **kwargs: calls.append(1) or fast_draw(*args, **kwargs))
    mem = memory(n=1500)
    anchors = mem.candidates[:64]
    find_partners(mem, anchors, "action", np.random.default_rng(0))
    find_action_partners(mem, anchors, np.random.default_rng(0))
    assert len(calls) == 2
    find_partners(mem, anchors, "action", np.random.default_rng(0), fast=False)
    find_action_partners(mem, anchors, np.random.default_rng(0), fast=False)
    assert len(calls) == 2


def test_the_fast_draw_refuses_to_run_where_numpys_pcg64_changed(monkeypatch):
    """A numpy whose PCG64 stream differs from the one computed (here: the top bit of a step's output flipped)
    stops the fast path with an error naming the switch; the plain path still runs, and nothing falls back
    quietly."""
    steps = pairing._pcg64_steps
    monkeypatch.setattr(pairing, "_pcg64_steps", lambda *args: steps(*args) ^ np.uint64(1 << 63))
    pairing._check_pcg64_stream.cache_clear()
    try:
        mem = memory(n=1500)
        with pytest.raises(RuntimeError, match="fast=False"):
            find_partners(mem, mem.candidates[:64], "action", np.random.default_rng(0))
        find_partners(mem, mem.candidates[:64], "action", np.random.default_rng(0), fast=False)
    finally:
        pairing._check_pcg64_stream.cache_clear()
