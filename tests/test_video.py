"""Episode videos from `srl plot`: one per chosen episode, one frame per step, sensors rendered again exactly
as the env observed them, and the refusals of bad video keys."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import torch
from conftest import ok, refused
from PIL import Image

from srlcli.config import compose_config
from srlcli.errors import ConfigError, SrlError
from srlcli.plots.video import chosen_episodes
from srlcli.rl.loop import RlLoop
from srlcli.rl.state import GroundTruthState
from srlcli.schema import PlotConfig, TrainRlConfig, to_object, validate_plot
from srlcli.sim.env import NavigationEnv
from srlcli.sim.replay import drawn_targets, episode_observations, episode_target, logged_target

RUN = "outputs/small_square/rl/gt-target0-seed0"
# Five short episodes that end differently: started 0.6 m below the north wall facing it, the robot crashes
# into it after a few steps or times out after 8.
TINY = ("rl.episodes=5", "env.max_steps=8", "rl.batch_size=16", "env.start.y=0.6", "env.start.theta_rad=1.5708")
DRIVE = [(0.15, 0.2)] * 3 + [(0.1, -0.2)] * 3  # (v, w) per step: a curve that turns the view away and back


def drive(env, target: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Plays DRIVE from the room's start with ``target`` active; returns the env's pose before each step
    [T, 3] (float64; the RL loop logs it as float32), the reward of each step and what the env observed at
    those poses."""
    obs, info = env.reset(seed=0, options={"target": target})
    poses, rewards, camera, lidar = [], [], [], []
    for action in DRIVE:
        poses.append(info["pose"])
        camera.append(obs["camera"])
        lidar.append(obs["lidar"])
        obs, reward, terminated, truncated, info = env.step(np.array(action))
        rewards.append(reward)
        assert not (terminated or truncated)
    return np.asarray(poses), np.asarray(rewards, np.float32), np.asarray(camera), np.asarray(lidar)


@pytest.mark.parametrize("room_name, target", [("small_square", 0), ("t_maze", 0), ("t_maze", 1)])
def test_rendered_again_at_the_envs_poses_the_sensors_read_what_the_env_observed(make_env, room_name, target):
    env = make_env(room_name)
    poses, _, camera, lidar = drive(env, target)
    camera_again, lidar_again = episode_observations(env.room, env.robot_cfg, poses, target)
    assert camera_again.shape == camera.shape and camera_again.dtype == np.uint8
    assert np.array_equal(camera_again, camera)
    assert np.array_equal(lidar_again, lidar)
    assert not np.array_equal(camera[0], camera[-1])  # the drive turns the view: frames are not all alike


def test_from_the_logged_float32_poses_only_pixels_at_overlapping_wall_corners_may_differ(make_env):
    """trajectories.npz keeps poses as float32. Where two walls' boxes overlap at a corner the room has
    coplanar faces, and a pixel column there takes one wall's colour or the other's with the pose's last
    bits (the t-maze's corridor mouth); everything else reads the same."""
    square = make_env("small_square")
    poses, _, camera, lidar = drive(square, 0)
    camera_again, lidar_again = episode_observations(square.room, square.robot_cfg, poses.astype(np.float32), 0)
    assert np.array_equal(camera_again, camera)
    assert np.allclose(lidar_again, lidar, atol=1e-5)
    maze = make_env("t_maze")
    poses, _, camera, lidar = drive(maze, 1)
    camera_again, lidar_again = episode_observations(maze.room, maze.robot_cfg, poses.astype(np.float32), 1)
    assert np.allclose(lidar_again, lidar, atol=1e-5)
    for seen, again in zip(camera, camera_again, strict=True):
        columns = np.flatnonzero((seen != again).any(axis=(0, 2)))
        assert len(columns) <= 3, columns


def test_the_memory_room_cue_is_rendered_for_the_episodes_target_while_it_shows(make_env):
    env = make_env("t_maze")
    poses, *_ = drive(env, 1)
    east, _ = episode_observations(env.room, env.robot_cfg, poses, 0)
    west, _ = episode_observations(env.room, env.robot_cfg, poses, 1)
    shown = env.room.cues[0].visible_steps
    assert all(not np.array_equal(east[k], west[k]) for k in range(shown))  # red cue, blue cue
    assert np.array_equal(east[shown:], west[shown:])  # the hidden cue is the same for both


@pytest.mark.parametrize("target", [0, 1])
def test_a_memory_room_episodes_target_is_the_one_its_rewards_were_paid_for(make_env, target):
    env = make_env("t_maze")
    poses, rewards, *_ = drive(env, target)
    poses = poses.astype(np.float32)  # as trajectories.npz keeps them
    assert episode_target(env.room, poses, rewards, episode=7) == target
    assert episode_target(env.room, poses, rewards, episode=7, drawn=target) == target
    with pytest.raises(SrlError, match="episode 7's rewards were not paid for target"):
        episode_target(env.room, poses, rewards, episode=7, drawn=1 - target)
    # an episode that ended at its first step was paid no distance reward: only the replayed draw tells
    with pytest.raises(SrlError, match="episode 7: it ended at its first step"):
        episode_target(env.room, poses[:1], rewards[:1], episode=7)
    assert episode_target(env.room, poses[:1], rewards[:1], episode=7, drawn=target) == target


@pytest.mark.parametrize("seed", [0, 3])
def test_replaying_the_envs_draws_gives_the_target_of_each_rl_episode(room, robot, seed):
    maze = room("t_maze", "max_steps=3")
    env = NavigationEnv(maze, robot(), camera=False)
    rl = to_object(compose_config("train_rl", ["rl.batch_size=4"]), TrainRlConfig).rl
    try:
        loop = RlLoop(env, GroundTruthState(), 5, rl, seed, torch.device("cpu"))
        active = []
        for _ in range(8):
            loop.run_episode()
            active.append([list(t) for t in maze.targets].index(env.target.tolist()))
    finally:
        env.close()
    assert set(active) == {0, 1}  # both arms drawn: the replay is not right by always naming one
    assert drawn_targets(maze, robot(), seed, 8) == active
    traj = loop.trajectory_arrays()  # the loop logs the active target at every step
    assert [logged_target(maze, traj["target"][traj["episode"] == n]) for n in range(1, 9)] == active
    assert logged_target(maze, np.full((3, 2), np.nan, np.float32)) is None  # unknown: a resumed older run
    assert drawn_targets(maze, robot("lidar.noise_std_m=0.01"), seed, 8) is None  # noise draws in between
    assert drawn_targets(room("small_square"), robot(), seed, 8) is None


def test_a_room_with_one_target_needs_no_rewards_to_tell_it(room):
    small = room("small_square")
    assert episode_target(small, np.zeros((1, 3), np.float32), np.array([-20.0], np.float32), episode=1) == 0


@pytest.mark.parametrize("words, episodes, numbers", [
    (["first", "median", "last"], 5, [1, 3, 5]),
    (["first", "median", "last"], 4, [1, 2, 4]),
    (["first", "median", "last"], 1, [1]),
    (["last", "2", "2"], 5, [2, 5]),
])
def test_first_median_and_last_name_the_runs_first_middle_and_last_episodes(words, episodes, numbers):
    assert chosen_episodes(words, episodes) == numbers


def test_an_episode_the_run_does_not_have_is_refused_naming_its_range():
    with pytest.raises(ConfigError, match=r"has episodes 1\.\.5, not 6"):
        chosen_episodes(["first", "6"], 5)


@pytest.mark.parametrize("overrides, needle", [
    (["video.episodes=[first,middle]"], "'middle' is neither an episode number"),
    (["video.episodes=[0]"], "'0' is neither an episode number"),
    (["video.fps=-1"], "video.fps=-1 is out of range"),
    (["video.format=avi"], "use gif, or mp4"),
    (["what=srl", "video.episodes=[first]"], "use what=rl or what=all"),
    (["env=pendulum", "state=gt", "video.episodes=[last]"], "env 'pendulum' is a gym task"),
])
def test_bad_video_keys_are_refused_naming_the_fix(overrides, needle):
    c = to_object(compose_config("plot", overrides), PlotConfig)
    with pytest.raises(ConfigError, match=needle):
        validate_plot(c)


def test_the_default_plot_makes_no_video():
    c = to_object(compose_config("plot"), PlotConfig)
    validate_plot(c)
    assert c.video.episodes == [] and c.video.format == "gif"


@pytest.fixture(scope="module")
def rl_run(tmp_path_factory, srl) -> Path:
    """A folder with a real five-episode ground-truth RL run in the small square."""
    cwd = tmp_path_factory.mktemp("video")
    ok(srl("train-rl", *TINY, cwd=cwd))
    return cwd


@pytest.mark.slow
@pytest.mark.xdist_group("video_rl_run")  # one worker builds the run they share
def test_plot_writes_one_gif_per_chosen_episode_with_a_frame_per_step(srl, rl_run):
    proc = ok(srl("plot", "state=gt", "what=rl", "video.episodes=[first,median,last]", "video.fps=4", cwd=rl_run))
    figures = rl_run / RUN / "figures"
    assert sorted(p.name for p in figures.glob("*.gif")) == ["episode_0001.gif", "episode_0003.gif",
                                                            "episode_0005.gif"]
    steps = pd.read_csv(rl_run / RUN / "episodes.csv").set_index("episode")["steps"]
    assert steps.nunique() > 1  # episodes of different lengths: a frame count cannot fit them all by chance
    for episode in (1, 3, 5):
        with Image.open(figures / f"episode_{episode:04d}.gif") as gif:
            assert gif.n_frames == steps[episode]
            assert gif.info["duration"] == 250  # ms per frame at video.fps=4
            assert gif.size[0] > 2 * gif.size[1]  # map, camera and lidar side by side
    assert f"wrote 3 videos in {RUN}/figures: episode_0001.gif, episode_0003.gif, episode_0005.gif" in proc.stderr
    again = ok(srl("plot", "state=gt", "what=rl", "video.episodes=[first,median,last]", cwd=rl_run))
    assert "RL videos are up to date" in again.stderr


@pytest.mark.slow
@pytest.mark.xdist_group("video_rl_run")  # one worker builds the run they share
def test_plot_refuses_an_episode_the_run_does_not_have_and_mp4_without_ffmpeg(srl, rl_run, tmp_path):
    figures = rl_run / RUN / "figures"
    before = sorted(figures.iterdir()) if figures.exists() else []
    refused(srl("plot", "state=gt", "what=rl", "video.episodes=[2,9]", cwd=rl_run),
            "the RL run has episodes 1..5, not 9")
    # an empty PATH: no ffmpeg, whatever this machine has installed
    refused(srl("plot", "state=gt", "what=rl", "video.episodes=[first]", "video.format=mp4", cwd=rl_run,
                env={"PATH": str(tmp_path)}), "video.format=mp4 needs ffmpeg, which is not on PATH")
    after = sorted(figures.iterdir()) if figures.exists() else []
    assert after == before  # refused before anything is drawn
