"""Partner search (algorithms 3 and 4): only pairs that satisfy the condition, never an episode end."""

from __future__ import annotations

import numpy as np
import pytest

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
