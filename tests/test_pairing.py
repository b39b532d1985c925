"""Partner search (algorithms 3 and 4): only pairs that satisfy the condition, never an episode end."""

from __future__ import annotations

import numpy as np
import pytest

from srlcli import NUMERICS_VERSION
from srlcli.srl.pairing import PairMemory, find_action_partners, find_partners


def synthetic_memory(n: int = 5000, seed: int = 0) -> tuple[PairMemory, np.ndarray]:
    rng = np.random.default_rng(seed)
    action = np.stack([rng.uniform(0, 0.15, n), rng.uniform(-0.2, 0.2, n)], axis=1)
    reward = rng.normal(-1.0, 0.5, n)
    episode_end = np.zeros(n, dtype=bool)
    episode_end[rng.choice(n, size=n // 20, replace=False)] = True
    episode_end[-1] = True
    return PairMemory.from_arrays(action, reward, episode_end), episode_end


def test_reward_variation_is_next_reward_minus_reward_and_ends_are_not_candidates():
    memory = PairMemory.from_arrays(np.zeros((5, 2)), np.array([1.0, 3.0, 6.0, 2.0, 0.0]),
                                    np.array([False, False, True, False, True]))
    np.testing.assert_allclose(memory.reward_variation, [2.0, 3.0, 0.0, -2.0, 0.0])
    np.testing.assert_array_equal(memory.candidates, [0, 1, 3])


# One episode of stored rewards r_{t+1} for samples t = 0..4 ending in a collision, then a second episode.
R = np.array([0.1, -0.2, 0.3, 0.0, -10.0, 0.5, 0.2, 0.4])  # reward[t] = r_{t+1}
END = np.array([False, False, False, False, True, False, False, True])


def test_the_readings_of_the_reward_variation_follow_their_own_equations():
    # The thesis, 3.2: eq. 3.5 and 3.6 "Where  $\\Delta r_t = r_{t+1} - r_t$" (beside Delta s_t = s_{t+1} - s_t);
    # algorithm 4: "$\\Delta r_{\\gamma} = ||r_{S_{\\gamma}+1} - r_{S_{\\gamma}}||$" over memory entries.
    # algorithm 4 over entries that store r_{t+1}: Delta r_t = reward[t+1] - reward[t] = r_{t+2} - r_{t+1}
    nxt = PairMemory.from_arrays(np.zeros((8, 2)), R, END, reward_variation="next").reward_variation
    want_next = [R[t + 1] - R[t] if not END[t] else 0.0 for t in range(8)]
    np.testing.assert_allclose(nxt, want_next, rtol=1e-6)
    assert nxt[3] == pytest.approx(-10.0)  # the step before the collision carries the terminal jump
    # eq. 3.5: Delta r_t = r_{t+1} - r_t = reward[t] - reward[t-1]; r_t of an episode's first sample is unknown
    eq = PairMemory.from_arrays(np.zeros((8, 2)), R, END, reward_variation="eq3_5").reward_variation
    start = np.r_[True, END[:-1]]
    want_eq = [0.0 if start[t] else R[t] - R[t - 1] for t in range(8)]
    np.testing.assert_allclose(eq, want_eq, rtol=1e-6)
    assert eq[3] == pytest.approx(-0.3) and eq[5] == 0.0  # no terminal jump before the end; a new episode starts
    # the candidates (samples with an o_{t+1}) are the same under both readings
    np.testing.assert_array_equal(PairMemory.from_arrays(np.zeros((8, 2)), R, END, reward_variation="eq3_5")
                                  .candidates, [0, 1, 2, 3, 5, 6])
    # algorithm 4 as printed takes the norm: ||r_{S+1} - r_S||, the "next" reading's size
    alg = PairMemory.from_arrays(np.zeros((8, 2)), R, END, reward_variation="algorithm4").reward_variation
    np.testing.assert_allclose(alg, np.abs(want_next), rtol=1e-6)
    assert alg[3] == pytest.approx(10.0) and (alg >= 0).all()
    with pytest.raises(ValueError, match="reward_variation must be one of next, eq3_5, algorithm4"):
        PairMemory.from_arrays(np.zeros((8, 2)), R, END, reward_variation="previous")


def test_naming_the_default_reading_names_the_same_run_and_another_reading_another():
    from omegaconf import OmegaConf

    from srlcli.config import compose_config
    from srlcli.runs import config_identity

    default = config_identity(compose_config("train_srl", ["priors=set2"]), ())
    named = config_identity(compose_config("train_srl", ["priors=set2", "priors.reward_variation=next"]), ())
    other = config_identity(compose_config("train_srl", ["priors=set2", "priors.reward_variation=eq3_5"]), ())
    assert default["priors"]["reward_variation"] == "next" and default == named
    assert other["priors"]["reward_variation"] == "eq3_5" and other != default
    # likewise the DDPG and state options: at their defaults in a train-rl identity, another value another run
    rl = config_identity(compose_config("train_rl", ["state=srl"]), ())
    assert rl["rl"]["reward"]["shaping"] == 0.0 and rl["state"]["standardize"] is False and rl["state"]["append"] == []
    shaped = config_identity(compose_config("train_rl", ["state=srl", "rl.reward.shaping=1"]), ())
    assert shaped["rl"]["reward"] == {"collision": "thesis", "shaping": 1.0, "distance": "euclidean"}
    before = OmegaConf.to_container(compose_config("train_srl", ["priors=set2"]).priors)
    assert before["reward_variation"] == "next"  # the config and the identity name it alike


@pytest.mark.parametrize("condition", ["action", "action_reward", "reward_variation"])
def test_found_partners_satisfy_the_condition_and_never_end_an_episode(condition):
    memory, episode_end = synthetic_memory()
    rng = np.random.default_rng(1)
    anchors = rng.choice(memory.candidates, size=256, replace=False)
    eps, kappa, mu = 0.02, 0.01, 0.1
    partners, found = find_partners(memory, anchors, condition, rng, eps=eps, kappa=kappa, mu=mu, split_size=700)
    assert found.mean() > 0.9  # the memory is dense enough that nearly every anchor has a partner
    assert not episode_end[partners].any()
    assert (partners != anchors)[found].all()
    a, p = anchors[found], partners[found]
    if condition in ("action", "action_reward"):
        assert (np.linalg.norm(memory.action[a] - memory.action[p], axis=1) < eps).all()
    if condition == "action_reward":
        assert (np.abs(memory.reward[a] - memory.reward[p]) > mu).all()
    if condition == "reward_variation":
        assert (np.abs(memory.reward_variation[a] - memory.reward_variation[p]) < kappa).all()


def test_the_scan_covers_the_whole_memory_to_find_a_lone_match():
    n = 4000
    action = np.tile([0.5, 0.5], (n, 1))
    action[123] = [0.0, 0.0]
    action[3877] = [0.001, 0.0]  # the only sample within eps of sample 123
    memory = PairMemory.from_arrays(action, np.zeros(n), np.r_[np.zeros(n - 1, bool), True])
    rng = np.random.default_rng(0)
    for _ in range(5):  # whatever split the scan starts from
        partners, found = find_partners(memory, np.array([123]), "action", rng, eps=0.01, split_size=500)
        assert found[0] and partners[0] == 3877


def test_anchor_without_any_partner_is_reported_not_found_with_a_valid_partner():
    memory, episode_end = synthetic_memory()
    rng = np.random.default_rng(0)
    anchors = memory.candidates[:32]
    partners, found = find_partners(memory, anchors, "action", rng, eps=0.0)
    assert not found.any()
    assert not episode_end[partners].any()


def test_unconditioned_partners_are_random_candidates():
    memory, episode_end = synthetic_memory()
    rng = np.random.default_rng(0)
    partners, found = find_partners(memory, memory.candidates[:1000], "none", rng)
    assert found.all() and not episode_end[partners].any()
    assert len(np.unique(partners)) > 800


def test_partner_search_is_reproducible_with_the_same_generator():
    memory, _ = synthetic_memory()
    anchors = memory.candidates[:100]
    first = find_partners(memory, anchors, "action_reward", np.random.default_rng(5), eps=0.02)
    again = find_partners(memory, anchors, "action_reward", np.random.default_rng(5), eps=0.02)
    np.testing.assert_array_equal(first[0], again[0])
    np.testing.assert_array_equal(first[1], again[1])


def test_the_last_sample_of_a_cut_memory_is_never_a_candidate():
    memory = PairMemory.from_arrays(np.zeros((4, 2)), np.zeros(4), np.zeros(4, dtype=bool))
    np.testing.assert_array_equal(memory.candidates, [0, 1, 2])


def test_algorithm_3_partners_satisfy_their_conditions_and_keep_uniform_marginals():
    memory, episode_end = synthetic_memory(n=3000)
    rng = np.random.default_rng(2)
    anchors = rng.choice(memory.candidates, size=200, replace=False)
    eps, mu = 0.03, 0.3
    c1, c2, found = find_action_partners(memory, anchors, rng, eps=eps, mu=mu, split_size=3000)
    assert found.mean() > 0.9 and not episode_end[c1].any() and not episode_end[c2].any()
    a = anchors[found]
    assert (np.linalg.norm(memory.action[a] - memory.action[c1[found]], axis=1) < eps).all()
    assert (np.linalg.norm(memory.action[a] - memory.action[c2[found]], axis=1) < eps).all()
    assert (np.abs(memory.reward[a] - memory.reward[c2[found]]) > mu).all()
    # c1 must not inherit c2's reward condition: over many draws for one anchor, c1 hits every member of C1.
    eps = 0.008  # small C1 sets, so that 600 draws visit all of them

    def sets(anchor):
        diff = memory.action[memory.candidates] - memory.action[anchor]
        c1_set = set(memory.candidates[(diff**2).sum(axis=1) < eps * eps].tolist()) - {int(anchor)}
        return c1_set, {c for c in c1_set if abs(memory.reward[c] - memory.reward[anchor]) > mu}

    anchor = next(a for a in memory.candidates
                  if 6 <= len(sets(a)[0]) <= 20 and 2 <= len(sets(a)[1]) <= len(sets(a)[0]) - 2)
    c1_set, c2_set = sets(anchor)
    draws = [find_action_partners(memory, np.array([anchor]), rng, eps=eps, mu=mu, split_size=3000)
             for _ in range(600)]
    assert {int(d[1][0]) for d in draws} == c2_set
    assert {int(d[0][0]) for d in draws} == c1_set
    # Coupled: c1 = c2 exactly as often as a uniform c1 would land in C2.
    share = np.mean([d[0][0] == d[1][0] for d in draws])
    assert abs(share - len(c2_set) / len(c1_set)) < 0.08


# -- pinning the partner search: today's outputs and random stream, bit for bit ------------------------------
#
# Training must stay bit-identical when the search gets faster: the same partners, the same found masks, and the
# generator left in the same state (anchors, permutations and later steps draw from it). The reference below is
# the plain implementation of algorithms 3 and 4 as it stood before the search was vectorised; keep it frozen.


def _reference_rounds(memory, anchors, fields, rng, split_size, found):
    cands = memory.candidates
    m = len(cands)
    split = min(split_size, m)
    per_sample = {"v": memory.action[:, 0], "w": memory.action[:, 1], "r": memory.reward,
                  "dr": memory.reward_variation}
    window = np.lib.stride_tricks.sliding_window_view
    views = {"index": window(np.concatenate([cands, cands[:split]]), split)}
    views |= {f: window(np.concatenate([per_sample[f][cands], per_sample[f][cands][:split]]), split) for f in fields}
    offsets = rng.integers(m, size=len(anchors))
    for k in range(-(-m // split)):
        todo = np.flatnonzero(~found)
        if len(todo) == 0:
            return
        start = (offsets[todo] + k * split) % m
        row = {name: view[start] for name, view in views.items()}
        row["valid"] = row["index"] != anchors[todo, None]
        yield todo, row, {f: per_sample[f][anchors[todo], None] for f in fields}


def _reference_pick(ok, keys):
    return np.argmax(np.where(ok, keys, np.float32(-1.0)), axis=1)


def reference_find_partners(memory, anchors, condition, rng, eps=0.01, kappa=0.01, mu=0.1, split_size=1000):
    cands = memory.candidates
    partners = cands[rng.integers(len(cands), size=len(anchors))]
    found = np.zeros(len(anchors), dtype=bool)
    if condition == "none":
        return partners, ~found
    fields = {"action": ("v", "w"), "action_reward": ("v", "w", "r"), "reward_variation": ("dr",)}[condition]
    for todo, row, col in _reference_rounds(memory, anchors, fields, rng, split_size, found):
        if condition == "reward_variation":
            ok = np.abs(row["dr"] - col["dr"]) < kappa
        else:
            ok = (row["v"] - col["v"]) ** 2 + (row["w"] - col["w"]) ** 2 < eps * eps
            if condition == "action_reward":
                ok &= np.abs(row["r"] - col["r"]) > mu
        ok &= row["valid"]
        rows = np.flatnonzero(ok.any(axis=1))
        pick = _reference_pick(ok[rows], rng.random(ok.shape, dtype=np.float32)[rows])
        partners[todo[rows]] = row["index"][rows, pick]
        found[todo[rows]] = True
    return partners, found


def reference_find_action_partners(memory, anchors, rng, eps=0.01, mu=0.1, split_size=1000):
    cands = memory.candidates
    c1 = cands[rng.integers(len(cands), size=len(anchors))]
    c2 = c1.copy()
    found = np.zeros(len(anchors), dtype=bool)
    for todo, row, col in _reference_rounds(memory, anchors, ("v", "w", "r"), rng, split_size, found):
        in_c1 = ((row["v"] - col["v"]) ** 2 + (row["w"] - col["w"]) ** 2 < eps * eps) & row["valid"]
        in_c2 = in_c1 & (np.abs(row["r"] - col["r"]) > mu)
        rows = np.flatnonzero(in_c2.any(axis=1))
        if len(rows) == 0:
            continue
        in_c1, in_c2, index = in_c1[rows], in_c2[rows], row["index"][rows]
        keys = rng.random(in_c1.shape, dtype=np.float32)
        pick2 = _reference_pick(in_c2, keys)
        only_c1 = in_c1 & ~in_c2
        share = rng.random(len(rows)) * in_c1.sum(axis=1) < in_c2.sum(axis=1)
        pick1 = np.where(share | ~only_c1.any(axis=1), pick2, _reference_pick(only_c1, keys))
        hit = todo[rows]
        c2[hit] = index[np.arange(len(rows)), pick2]
        c1[hit] = index[np.arange(len(rows)), pick1]
        found[hit] = True
    return c1, c2, found


def recorded_memory(n: int = 6000, seed: int = 3, context: int = 0, nan: bool = False) -> PairMemory:
    """A memory shaped like collected data: sparse action matches (several scan rounds), a reward that moves in
    small steps with plateaus (exact zero variations) and rare large jumps (the +-20 of reaching or crashing);
    with ``nan``, a few NaN actions and rewards (no condition holds for them)."""
    rng = np.random.default_rng(seed)
    action = np.stack([rng.uniform(0, 0.15, n), rng.uniform(-0.2, 0.2, n)], axis=1)
    action[rng.choice(n, n // 10, replace=False)] = [0.15, 0.0]  # a saturated command, repeated exactly
    steps = rng.normal(0.0, 0.03, n) * (rng.random(n) < 0.8)
    reward = np.cumsum(steps) % 2.0 - 1.0
    jumps = rng.choice(n, n // 50, replace=False)
    reward[jumps] = rng.choice([-20.0, 20.0], len(jumps))
    episode_end = np.zeros(n, dtype=bool)
    episode_end[jumps] = True
    episode_end[rng.choice(n, n // 40, replace=False)] = True
    if nan:
        action[rng.choice(n, 20, replace=False), rng.integers(2, size=20)] = np.nan
        reward[rng.choice(n, 20, replace=False)] = np.nan
    return PairMemory.from_arrays(action, reward, episode_end, context)


def _same_state(a: np.random.Generator, b: np.random.Generator) -> bool:
    def flat(state):
        return [(k, flat(v) if isinstance(v, dict) else np.asarray(v).tolist()) for k, v in sorted(state.items())]
    return flat(a.bit_generator.state) == flat(b.bit_generator.state)


# (memory, split_size, anchor count, eps, kappa, mu): several rounds with unfound anchors, a split bigger than
# the memory, an odd split (odd draws leave half a 64-bit word buffered), a recurrent memory, loose and strict.
PIN_CASES = {
    "several_rounds": (dict(), 1000, 256, 0.01, 0.01, 0.1),
    "small_splits": (dict(), 333, 64, 0.006, 0.002, 0.3),
    "one_split": (dict(n=700), 1000, 128, 0.01, 0.01, 0.1),
    "odd_split": (dict(n=2001), 501, 97, 0.015, 0.004, 0.1),
    "recurrent": (dict(context=7), 1000, 256, 0.01, 0.01, 0.1),
    "loose": (dict(n=3000), 1000, 256, 0.05, 0.05, 0.05),
    "none_found": (dict(n=2500), 700, 40, 0.0, 0.0, 1e9),
    "nan_values": (dict(n=3000, nan=True), 1000, 256, 0.01, 0.01, 0.1),
}


@pytest.mark.parametrize("buffered", [False, True], ids=["word_aligned", "half_word_buffered"])
@pytest.mark.parametrize("case", list(PIN_CASES))
def test_partner_search_matches_the_reference_bit_for_bit(case, buffered):
    kwargs, split, count, eps, kappa, mu = PIN_CASES[case]
    memory = recorded_memory(**kwargs)
    for seed in range(3):
        pick = np.random.default_rng([seed, 9])
        anchors = pick.choice(memory.candidates, size=min(count, len(memory.candidates)), replace=False)
        if seed == 2:  # anchors need not be candidates: an episode end, the memory's last sample
            anchors[:2] = [np.flatnonzero(~np.isin(np.arange(len(memory.reward)), memory.candidates))[0],
                           len(memory.reward) - 1]
        rng, ref = np.random.default_rng(seed), np.random.default_rng(seed)
        if buffered:  # one float32 leaves the upper half of a 64-bit draw waiting in the generator
            rng.random(1, dtype=np.float32), ref.random(1, dtype=np.float32)
        for step in range(3):  # consecutive steps on one generator, as in training
            for condition in ("none", "action", "action_reward", "reward_variation"):
                got = find_partners(memory, anchors, condition, rng, eps=eps, kappa=kappa, mu=mu, split_size=split)
                want = reference_find_partners(memory, anchors, condition, ref, eps=eps, kappa=kappa, mu=mu,
                                               split_size=split)
                for g, w in zip(got, want, strict=True):
                    np.testing.assert_array_equal(g, w, err_msg=f"{case} seed {seed} step {step} {condition}")
                assert _same_state(rng, ref), f"{case} seed {seed} step {step} {condition}: random stream differs"
            got = find_action_partners(memory, anchors, rng, eps=eps, mu=mu, split_size=split)
            want = reference_find_action_partners(memory, anchors, ref, eps=eps, mu=mu, split_size=split)
            for g, w in zip(got, want, strict=True):
                np.testing.assert_array_equal(g, w, err_msg=f"{case} seed {seed} step {step} algorithm 3")
            assert _same_state(rng, ref), f"{case} seed {seed} step {step} algorithm 3: random stream differs"
            # The stream goes on from where the search left it.
            anchors, again = rng.permutation(anchors), ref.permutation(anchors)
            np.testing.assert_array_equal(anchors, again)


@pytest.mark.parametrize("case", ["several_rounds", "odd_split", "loose"])
def test_partner_search_matches_the_reference_with_another_bit_generator(case):
    kwargs, split, count, eps, kappa, mu = PIN_CASES[case]
    memory = recorded_memory(**kwargs)
    anchors = np.random.default_rng(0).choice(memory.candidates, size=count, replace=False)
    rng, ref = (np.random.Generator(np.random.MT19937(7)) for _ in range(2))
    for condition in ("action_reward", "reward_variation"):
        got = find_partners(memory, anchors, condition, rng, eps=eps, kappa=kappa, mu=mu, split_size=split)
        want = reference_find_partners(memory, anchors, condition, ref, eps=eps, kappa=kappa, mu=mu, split_size=split)
        np.testing.assert_array_equal(np.stack(got), np.stack(want))
    got = find_action_partners(memory, anchors, rng, eps=eps, mu=mu, split_size=split)
    want = reference_find_action_partners(memory, anchors, ref, eps=eps, mu=mu, split_size=split)
    np.testing.assert_array_equal(np.stack(got), np.stack(want))
    assert _same_state(rng, ref)


def test_pcg64_outputs_computed_at_any_step_are_the_generators():
    from srlcli.srl.pairing import _pcg64_steps

    bits = np.random.default_rng(12).bit_generator
    state = bits.state["state"]
    steps = np.array([1, 2, 3, 4095, 4096, 4097, 9000, 20001, 5])
    np.testing.assert_array_equal(_pcg64_steps(state["state"], state["inc"], steps),
                                  bits.random_raw(steps.max())[steps - 1])


def test_empty_batches_draw_what_the_reference_draws():
    memory = recorded_memory(n=500)
    rng, ref = np.random.default_rng(1), np.random.default_rng(1)
    for condition in ("action", "reward_variation"):
        got = find_partners(memory, np.zeros(0, np.int64), condition, rng)
        want = reference_find_partners(memory, np.zeros(0, np.int64), condition, ref)
        assert got[0].shape == want[0].shape == (0,)
    assert find_action_partners(memory, np.zeros(0, np.int64), rng)[2].shape == (0,)
    reference_find_action_partners(memory, np.zeros(0, np.int64), ref)
    assert _same_state(rng, ref)


def test_partner_search_reproduces_recorded_partners():
    """Literal outputs recorded before the search was vectorised (numpy's PCG64 stream), sets 1, 2 and 4."""
    memory = recorded_memory()
    anchors = np.random.default_rng(11).choice(memory.candidates, size=12, replace=False)
    rng = np.random.default_rng(4)
    got = {c: find_partners(memory, anchors, c, rng, eps=0.006, mu=0.6)
           for c in ("none", "action_reward", "reward_variation")}
    c1, c2, found = find_action_partners(memory, anchors, rng, eps=0.006, mu=0.6)
    recorded = RECORDED.get(NUMERICS_VERSION)
    assert recorded is not None, (f"numerics version {NUMERICS_VERSION} has no record of the partner search: "
                                  "record its partners under the new version (see RECORDED)")
    changed = (f"the partner search's partners changed at numerics version {NUMERICS_VERSION}: if on purpose, bump "
               "srlcli.NUMERICS_VERSION and record them under it in the same commit")
    assert {c: (p.tolist(), f.tolist()) for c, (p, f) in got.items()} == recorded["find_partners"], changed
    assert (c1.tolist(), c2.tolist(), found.tolist()) == recorded["algorithm_3"], changed
    assert rng.integers(1 << 30) == recorded["next_draw"], changed


# The partners per numerics version (srlcli.NUMERICS_VERSION); version 2 changed SAC alone.
RECORDED = {1: {
    "find_partners": {
        "none": ([4357, 5661, 5285, 3069, 5645, 5857, 5823, 486, 2720, 3648, 1697, 2255], [True] * 12),
        "action_reward": ([1200, 5054, 3053, 5741, 5807, 75, 1317, 3156, 5553, 338, 4874, 124],
                          [True] * 6 + [False] + [True] * 5),
        "reward_variation": ([4884, 680, 4898, 2282, 4235, 3743, 4742, 1453, 4902, 4378, 5421, 3539], [True] * 12),
    },
    "algorithm_3": ([4987, 5054, 4541, 4454, 3523, 75, 2567, 1387, 3516, 338, 1646, 1510],
                    [4619, 5054, 4541, 4454, 3523, 75, 2567, 1387, 3591, 338, 1646, 1510],
                    [True] * 6 + [False] + [True] * 5),
    "next_draw": 868625467,
}}
RECORDED[2] = RECORDED[1]


def test_lone_matches_and_the_wrapping_last_split_match_the_reference():
    """One reward-matched partner among samples that all match on action: the scan finds it in any round,
    including the last, whose split wraps around onto the first split's samples (all in C1 for algorithm 3)."""
    n = 2350  # 2349 candidates in splits of 500: the fifth split wraps around by 151
    action = np.tile([0.05, 0.1], (n, 1)) + np.linspace(0, 0.004, n)[:, None]
    reward = np.zeros(n)
    reward[[17, 1900]] = [1.0, -1.05]  # 1900: the one reward more than mu = 1.02 from every anchor's
    memory = PairMemory.from_arrays(action, reward, np.r_[np.zeros(n - 1, bool), True])
    anchors = np.array([400, 1200, 2000, 17, 16])  # 17, 16: one reward-variation match each (1899, 1900)
    for seed in range(40):
        rng, ref = np.random.default_rng(seed), np.random.default_rng(seed)
        for condition in ("action_reward", "reward_variation"):
            got = find_partners(memory, anchors, condition, rng, eps=0.01, kappa=0.1, mu=1.02, split_size=500)
            want = reference_find_partners(memory, anchors, condition, ref, eps=0.01, kappa=0.1, mu=1.02,
                                           split_size=500)
            np.testing.assert_array_equal(np.stack(got), np.stack(want))
        got = find_action_partners(memory, anchors, rng, eps=0.01, mu=1.02, split_size=500)
        want = reference_find_action_partners(memory, anchors, ref, eps=0.01, mu=1.02, split_size=500)
        np.testing.assert_array_equal(np.stack(got), np.stack(want))
        assert _same_state(rng, ref)


def test_an_unknown_reading_of_the_reward_variation_is_refused_naming_the_key():
    from srlcli.config import compose_config
    from srlcli.errors import ConfigError
    from srlcli.schema import TrainSrlConfig, to_object, validate_train_srl

    cfg = to_object(compose_config("train_srl", ["priors=set4", "priors.reward_variation=previous"]), TrainSrlConfig)
    with pytest.raises(ConfigError, match=r"priors.reward_variation.*next .*eq3_5"):
        validate_train_srl(cfg)
