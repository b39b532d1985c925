"""Each metric on constructed data with a known answer."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from srlcli.analysis.metrics import (
    explained_variance,
    gtc,
    knn_mse,
    near_wall,
    pc_correlation,
    previous_action_r2,
    representation_metrics,
    reward_smoothness,
    target_probe,
)
from srlcli.analysis.outcomes import rl_metrics


@pytest.fixture(scope="module")
def pose() -> np.ndarray:
    rng = np.random.default_rng(0)
    return np.column_stack([rng.uniform(-1, 1, 3000), rng.uniform(-1, 1, 3000), rng.uniform(-np.pi, np.pi, 3000)])


def episodes(outcomes: str) -> pd.DataFrame:
    names = {"t": "target", "c": "collision", "o": "timeout"}
    rows = [{"episode": i + 1, "outcome": names[o], "reward": 10.0 if o == "t" else -30.0, "steps": 20,
             "terminal_reward": {"t": 20.0, "c": -20.0, "o": -0.5}[o]} for i, o in enumerate(outcomes)]
    return pd.DataFrame(rows)


def test_rl_metrics_count_hits_rewards_and_outcomes_over_the_last_episodes():
    m = rl_metrics(episodes("c" * 50 + "t" * 40 + "o" * 10), last=20)
    assert m["hits_last"] == 10 and m["last"] == 20 and m["episodes"] == 100
    assert m["mean_reward_last"] == pytest.approx((10 * 10 - 30 * 10) / 20)
    assert m["mean_terminal_reward_last"] == pytest.approx((20 * 10 - 0.5 * 10) / 20)
    assert m["outcomes"] == {"collision": 50, "target": 40, "timeout": 10}


def test_solved_after_is_where_the_10_episode_hit_rate_stays_at_or_above_0_9():
    # hits from episode 31 on, with one miss at episode 45 (a 10-window holding it still has rate 0.9)
    outcomes = list("c" * 30 + "t" * 70)
    outcomes[44] = "c"
    m = rl_metrics(episodes("".join(outcomes)))
    assert m["solved_after_episode"] == 39  # episodes 30..39 hold 9 hits; every later window holds >= 9
    assert rl_metrics(episodes("t" * 20))["solved_after_episode"] == 10
    assert rl_metrics(episodes("t" * 50 + "c" * 5))["solved_after_episode"] is None  # lost at the end
    assert rl_metrics(episodes("t" * 5))["solved_after_episode"] is None  # shorter than the window


def test_a_state_equal_to_the_ground_truth_gives_gtc_1_and_knn_mse_near_0(pose):
    states = np.column_stack([pose, np.zeros((len(pose), 2))])  # two dead dimensions
    g = gtc(states, pose)
    assert g["x"] == pytest.approx(1) and g["y"] == pytest.approx(1) and g["theta"] == pytest.approx(1)
    assert g["mean"] == pytest.approx(1)
    # only the spacing of the samples: 3000 points on [-1, 1]^2 put the 5th neighbour about 0.05 m away,
    # against 4/3 for random neighbours (next test)
    assert knn_mse(pose[:, :2], pose[:, :2]) < 0.005


def test_a_random_state_gives_gtc_near_0_and_a_large_knn_mse(pose):
    states = np.random.default_rng(1).standard_normal((len(pose), 5))
    g = gtc(states, pose)
    assert g["mean"] < 0.06
    # random neighbours: E||p_i - p_j||^2 for uniform [-1, 1]^2 is 4/3
    assert knn_mse(states, pose[:, :2]) == pytest.approx(4 / 3, rel=0.1)


def test_pc_correlation_has_the_layout_of_tables_e1_to_e4(pose):
    states = np.column_stack([3 * pose[:, 0], pose[:, 1], 0.1 * pose[:, 2], np.zeros((len(pose), 2))])
    table = pc_correlation(states, pose)
    assert list(table.index) == ["x", "y", "theta"] and list(table.columns) == ["PC1", "PC2", "PC3", "PC4"]
    # PCs ordered by variance: PC1 is x (scale 3), PC2 y, PC3 theta (0.1 * pi-wide has variance 0.033 < 1/3)
    assert abs(table.loc["x", "PC1"]) > 0.99 and abs(table.loc["y", "PC2"]) > 0.99
    assert abs(table.loc["theta", "PC3"]) > 0.99 and abs(table.loc["x", "PC2"]) < 0.05


def test_explained_variance_ratios_sum_to_one_and_fall():
    rng = np.random.default_rng(2)
    states = rng.standard_normal((2000, 4)) * np.array([4.0, 2.0, 1.0, 0.5])
    ratios = explained_variance(states)
    assert ratios.sum() == pytest.approx(1.0) and np.all(np.diff(ratios) < 0)
    assert ratios[0] == pytest.approx(16 / 21.25, abs=0.03)


def test_reward_smoothness_is_small_when_reward_follows_the_state(pose):
    reward = -np.hypot(pose[:, 0] - 0.5, pose[:, 1] - 0.5)
    smooth = reward_smoothness(pose[:, :2], reward).mean()
    scrambled = reward_smoothness(np.random.default_rng(3).standard_normal((len(pose), 2)), reward).mean()
    assert smooth < 0.05 < scrambled


def test_near_wall_selects_samples_by_their_closest_lidar_reading():
    lidar = np.array([[1.0, 0.4, 2.0], [1.0, 1.2, 0.9], [3.5, 3.5, 0.5]])
    assert near_wall(lidar, 0.6).tolist() == [True, False, True]


def test_representation_metrics_gathers_every_number(pose):
    reward = -np.hypot(pose[:, 0], pose[:, 1])
    m = representation_metrics(np.column_stack([pose, pose[:, :2] ** 2]), pose, reward)
    assert set(m) == {"samples", "explained_variance", "pc_correlation", "gtc", "knn_mse_xy",
                      "knn_mse_xy_reference", "neighbour_reward_difference"}
    assert len(m["explained_variance"]) == 5 and m["gtc"]["mean"] == pytest.approx(1)
    assert set(m["pc_correlation"]) == {"x", "y", "theta"}


def test_the_knn_mse_reference_is_the_ground_truth_scored_as_its_own_state(pose):
    rng = np.random.default_rng(3)
    noisy = pose[:, :2] + rng.normal(0, 0.3, (len(pose), 2))
    m = representation_metrics(noisy, pose, np.zeros(len(pose)), seed=4)
    assert m["knn_mse_xy_reference"] == pytest.approx(knn_mse(pose[:, :2], pose[:, :2], seed=4))
    # the neighbours of the ground truth itself are its closest samples: no state does better
    assert m["knn_mse_xy_reference"] < m["knn_mse_xy"]


def _episodes(outcomes: list[str], steps: list[int]) -> pd.DataFrame:
    return pd.DataFrame({"episode": np.arange(1, len(steps) + 1), "steps": steps, "outcome": outcomes,
                         "reward": np.zeros(len(steps)), "terminal_reward": np.zeros(len(steps))})


def test_the_crash_optimum_is_collisions_that_come_ever_sooner():
    from srlcli.analysis.outcomes import crash_optimum, crash_warning

    # the L-shape's failure: a search of about 40 steps collapses into collisions after about 7
    crashing = _episodes(["collision", "timeout", "collision", "target"] * 25 + ["collision"] * 46 + ["timeout"] * 4,
                         [40] * 100 + [7] * 46 + [150] * 4)
    found = crash_optimum(crashing)
    assert found["detected"] and found["window"] == 50 and found["collisions_last"] == 46
    assert found["mean_steps_last"] == pytest.approx((46 * 7 + 4 * 150) / 50) and found["mean_steps_first"] == 40
    assert "46 of the last 50 episodes ended in a collision" in crash_warning(found)
    # a solved run also gets shorter, but by reaching the target: no crash optimum
    solved = _episodes(["collision"] * 50 + ["target"] * 50, [40] * 50 + [12] * 50)
    assert not crash_optimum(solved)["detected"] and crash_warning(crash_optimum(solved)) == ""
    # collisions that do not come sooner (a room the policy never learns at all) are not the crash optimum
    assert not crash_optimum(_episodes(["collision"] * 100, [30] * 100))["detected"]
    # a short run compares its halves; a run of one episode has nothing to compare
    assert crash_optimum(_episodes(["timeout"] * 4 + ["collision"] * 4, [150] * 4 + [5] * 4))["detected"]
    assert not crash_optimum(_episodes(["collision"], [5]))["detected"]
    assert rl_metrics(crashing)["crash_optimum"]["detected"]


def test_under_a_start_curriculum_the_crash_check_compares_with_the_shortest_drive_not_the_first_episodes():
    from srlcli.analysis.outcomes import crash_optimum, crash_warning

    # a curriculum's first episodes start next to the target (hits after 5 steps); from the room's start the
    # policy then crashes after 7 steps, where the shortest drive to the target takes 27.5 (u_shape: 5.5 m at
    # 0.2 m a step)
    crashing = _episodes(["target"] * 100 + ["collision"] * 100, [5] * 100 + [7] * 100)
    assert not crash_optimum(crashing)["detected"]  # against the first episodes, 7 steps is no collapse
    found = crash_optimum(crashing, baseline_steps=27.5)
    assert found["detected"] and found["baseline"] == "shortest path" and found["baseline_steps"] == 27.5
    assert "(the shortest path from the start takes 28)" in crash_warning(found)
    assert rl_metrics(crashing, crash_baseline_steps=27.5)["crash_optimum"]["detected"]
    # collisions on the way, after more than half the shortest drive, are no crash optimum; nor is a solved run
    assert not crash_optimum(_episodes(["target"] * 100 + ["collision"] * 100, [5] * 100 + [20] * 100),
                             baseline_steps=27.5)["detected"]
    assert not crash_optimum(_episodes(["target"] * 200, [5] * 100 + [30] * 100), baseline_steps=27.5)["detected"]
    assert crash_optimum(crashing)["baseline"] == "first episodes"


def test_previous_action_r2_is_high_where_the_state_shows_the_last_action_and_near_zero_where_it_does_not():
    rng = np.random.default_rng(0)
    n = 3000
    action = rng.uniform(-2, 2, (n, 1))
    episode = np.repeat(np.arange(n // 200), 200)
    world = rng.normal(size=(n, 2))  # a state of the world alone, independent of the actions
    shows = np.hstack([world, np.roll(action, 1, axis=0)])  # s_t holds a_{t-1}, as a frame that draws it
    assert previous_action_r2(shows, action, episode) > 0.9
    assert abs(previous_action_r2(world, action, episode)) < 0.1
    # a_{t-1} of an episode's first sample is the previous episode's: those samples are left out
    first = np.flatnonzero(np.diff(episode, prepend=-1))
    crossing = shows.copy()
    crossing[first, 2] = rng.uniform(-2, 2, len(first))
    assert previous_action_r2(crossing, action, episode) == pytest.approx(previous_action_r2(shows, action, episode))
    assert previous_action_r2(world[:20], action[:20], episode[:20]) is None  # too few samples



def test_the_target_probe_reads_a_remembered_target_and_nothing_from_a_state_that_forgot_it():
    rng = np.random.default_rng(0)
    episode = np.repeat(np.arange(100), 30)
    step = np.tile(np.arange(30), 100)
    arm = rng.integers(0, 2, 100)[episode]  # the target drawn per episode
    target = np.where(arm[:, None] == 1, [[1.85, 1.75]], [[-1.85, 1.75]])
    pose = np.column_stack([rng.uniform(-1, 1, len(episode)), rng.uniform(0, 2, len(episode)),
                            rng.uniform(-np.pi, np.pi, len(episode))])
    cue = np.where(step < 2, 2.0 * arm - 1, 0.0)  # an observation shows the target in the first 2 steps only
    forgets = np.column_stack([pose[:, :2], cue])  # a single observation's state
    remembers = np.column_stack([pose[:, :2], 2.0 * arm - 1 + rng.normal(0, 0.3, len(arm))])
    kept = target_probe(remembers, pose, target, episode, after=2)
    lost = target_probe(forgets, pose, target, episode, after=2)
    assert kept["samples"] == lost["samples"] == 100 * 28 and kept["from_step"] == 2
    assert kept["accuracy"] > 0.95
    assert lost["accuracy"] < 0.6 and lost["pose_accuracy"] < 0.6  # the pose of random drives says nothing
    assert 0.5 <= lost["chance"] < 0.6
    assert target_probe(forgets, pose, target, episode, after=0)["accuracy"] > lost["accuracy"]  # sees the cue
    assert target_probe(forgets, pose, np.zeros_like(target), episode) is None  # one target: nothing to probe
