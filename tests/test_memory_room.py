"""The memory room (conf/env/t_maze.yaml): a target drawn per episode, named by a cue that only the episode's first
observations show, so that past them camera and lidar are the same for both targets."""

from __future__ import annotations

import json

import numpy as np
import pytest

from srlcli.config import load_room
from srlcli.data.dataset import load_dataset
from srlcli.data.episodes import steps_in_episode
from srlcli.errors import ConfigError
from srlcli.rl.state import GroundTruthState
from srlcli.runs import dataset_path
from srlcli.schema import validate_env

FORWARD = np.array([0.2, 0.0], dtype=np.float32)
TURN_RIGHT = np.array([0.0, -0.2], dtype=np.float32)  # in place, towards the east arm
EAST, WEST = 0, 1  # conf/env/t_maze.yaml's targets


def _drive_to_the_junction(env, target: int) -> list[dict]:
    """The observations of one open-loop episode: up the corridor into the junction, then a quarter turn
    to face the east arm; the same actions whatever the target."""
    obs, info = env.reset(seed=0, options={"target": target})
    assert info["target"].tolist() == env.room.targets[target]
    seen = [obs]
    for action in [FORWARD] * 6 + [TURN_RIGHT] * 8:
        obs, _, terminated, truncated, info = env.step(action)
        assert not (terminated or truncated), info["outcome"]
        seen.append(obs)
    assert 1.5 < info["pose"][1] < 1.9 and abs(info["pose"][0]) < 0.1  # at the junction of the T
    return seen


def test_only_the_first_observations_tell_the_targets_apart(make_env):
    env = make_env("t_maze")
    east, west = _drive_to_the_junction(env, EAST), _drive_to_the_junction(env, WEST)
    visible = env.room.cues[0].visible_steps
    for t in range(visible):  # the cue names the arm: red for the east, blue for the west
        assert not np.array_equal(east[t]["camera"], west[t]["camera"])
        np.testing.assert_array_equal(east[t]["lidar"], west[t]["lidar"])  # the lidar never sees the cue
    red_minus_blue = lambda img: img[..., 0].astype(int).sum() - img[..., 2].astype(int).sum()  # noqa: E731
    assert red_minus_blue(east[0]["camera"]) > red_minus_blue(west[0]["camera"])
    for t in range(visible, len(east)):  # from then on, up the corridor and at the junction facing the arm
        np.testing.assert_array_equal(east[t]["camera"], west[t]["camera"])
        np.testing.assert_array_equal(east[t]["lidar"], west[t]["lidar"])


def test_the_target_is_drawn_per_episode_from_the_env_seed(make_env):
    def draws(env, seed: int) -> list[int]:
        env.reset(seed=seed)
        return [int(env.reset()[1]["target"][0] > 0) for _ in range(40)]

    a, b = make_env("t_maze"), make_env("t_maze")
    first = draws(a, 5)
    assert first == draws(b, 5)  # reproducible from the seed
    assert 10 <= sum(first) <= 30  # both arms, about equally often
    assert first != draws(a, 6)


@pytest.mark.parametrize(("target", "outcome", "reward"), [(WEST, "target", 20.0), (EAST, "wrong_target", -20.0)])
def test_the_wrong_arm_ends_the_episode_as_a_failure(make_env, target, outcome, reward):
    env = make_env("t_maze")
    env.reset(seed=0, options={"target": target, "start": (-1.85, 1.25, np.pi / 2)})  # 0.5 m below the west end
    _, r, terminated, _, info = env.step(FORWARD)  # 0.2 m north: inside the west target's circle
    assert (info["outcome"], r, terminated) == (outcome, reward, True)


def test_the_ground_truth_state_holds_the_active_target(make_env):
    env = make_env("t_maze")
    state = GroundTruthState()
    for target in (EAST, WEST):
        obs, info = env.reset(seed=0, options={"target": target})
        assert state(obs, info)[3:].tolist() == pytest.approx(env.room.targets[target])
    pose = GroundTruthState(keep=("x_r", "y_r", "theta_r"))  # state=gt_pose: what never learns the target
    states = [pose(*env.reset(seed=0, options={"target": target})) for target in (EAST, WEST)]
    assert pose.dim == 3 and states[0].tolist() == states[1].tolist() == pytest.approx([0.0, 0.5, np.pi / 2])


def test_a_dataset_records_each_episodes_target(srl, tmp_path):
    proc = srl("collect", "env=t_maze", "samples=400", "preview_frames=2", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    data = load_dataset(dataset_path(tmp_path / "outputs", "t_maze", "train"))
    targets, episodes = np.asarray(data["target"]), np.asarray(data["episode"])
    for e in np.unique(episodes):
        assert len(np.unique(targets[episodes == e], axis=0)) == 1  # one target per episode
    np.testing.assert_allclose(np.unique(targets, axis=0), [[-1.85, 1.75], [1.85, 1.75]])
    # evaluate reads what a learned state remembers of them once the cue is gone (2 steps)
    for stage in (("train-srl", "env=t_maze", "priors.epochs=1", "priors.batch_size=32"),
                  ("evaluate", "env=t_maze", "what=srl")):
        proc = srl(*stage, cwd=tmp_path)
        assert proc.returncode == 0, proc.stderr
    assert "target probe" in proc.stderr
    metrics = json.loads((tmp_path / "outputs/t_maze/srl/set3-early_fusion-seed0/metrics.json").read_text())
    probe = metrics["train"]["target_probe"]
    after_cue = steps_in_episode(np.asarray(data["episode_end"])) >= 2
    assert probe["from_step"] == 2 and probe["samples"] == int(after_cue.sum())
    assert 0.0 <= probe["accuracy"] <= 1.0 and 0.5 <= probe["chance"] <= 1.0
    assert "target_probe" not in metrics["train_near_wall"]  # the whole data's episodes only


@pytest.mark.parametrize(("overrides", "needle"), [
    (("targets=[[1.85,1.75]]", "cues=null", "wrong_target_ends=null"),
     "target_draw=episode needs at least two targets"),
    (("targets=[[1.85,1.75]]", "cues=null", "target_draw=null"), "wrong_target_ends needs at least two targets"),
    (("target_draw=always",), "env.target_draw='always'"),
    (("cues.0.colors=[[1,0,0]]",), "env.cues[0].colors=1 is out of range: need one [r, g, b] per target (2)"),
    (("cues.0.hidden_color=null",), "env.cues[0].hidden_color"),
])
def test_a_broken_memory_room_is_refused(room, robot, overrides, needle):
    with pytest.raises(ConfigError, match=None) as error:
        validate_env(room("t_maze", *overrides), robot())
    assert needle in str(error.value)


def test_a_start_curriculum_runs_where_the_target_is_drawn(srl, tmp_path):
    """Once refused (a curriculum walked back from one target); now each curriculum episode walks back from its
    own drawn target (tests/test_curriculum.py follows the starts into the arms)."""
    proc = srl("train-rl", "env=t_maze", "state=gt", "rl.episodes=4", "rl.start_curriculum=2", "env.max_steps=10",
               "rl.batch_size=4", "rl.evaluation.episodes=0", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    traj = np.load(tmp_path / "outputs/t_maze/rl/gt-target0-seed0/trajectories.npz")
    first = np.r_[True, np.diff(traj["episode"]) != 0]
    poses, targets = traj["pose"][first], traj["target"][first]
    start = load_room("t_maze").start
    at_start = np.isclose(poses[:, :2], [start.x, start.y], atol=1e-6).all(axis=1)
    assert at_start.tolist() == [False, False, True, True]
    # the first, half the path from its target: in the drawn target's arm (the arms begin 0.6 m off the axis)
    assert np.linalg.norm(poses[0, :2] - targets[0]) < 1.5 and abs(poses[0, 0]) > 0.6
    assert np.sign(poses[0, 0]) == np.sign(targets[0, 0])
