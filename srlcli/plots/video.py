"""Episode videos of an RL run: the room from above with the robot's track so far and the episode's target,
beside the camera frame and the lidar scan at that step; one video frame per episode step.

The frames are given: srlcli/sim/replay.py renders the sensors again at the logged poses and tells the active
target; this module only draws and writes. GIFs are written with matplotlib's PillowWriter (always
available), MP4s with its FFMpegWriter (ffmpeg on PATH). A gym task has no room and its run stores no frames:
the plot schema refuses videos of it.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from matplotlib.animation import FFMpegWriter, PillowWriter
from matplotlib.figure import Figure
from matplotlib.patches import Circle, Wedge

from srlcli.errors import ConfigError
from srlcli.plots.room import draw_room
from srlcli.schema import EnvConfig, RobotConfig

WRITERS = {"gif": PillowWriter, "mp4": FFMpegWriter}
ROBOT_RADIUS_M = 0.15  # about the Waffle Pi's footprint (0.28 x 0.31 m), as drawn on the map


def video_name(episode: int, fmt: str) -> str:
    """Returns the file name of an episode's video: episode_0001.gif."""
    return f"episode_{episode:04d}.{fmt}"


def chosen_episodes(words: list[str], episodes: int) -> list[int]:
    """Returns the episode numbers (1-based, ascending, each once) that ``words`` name in a run of ``episodes``
    episodes: a number is itself, first is 1, last is ``episodes``, median the middle one, (episodes + 1) // 2.
    Raises ConfigError for a number the run does not have."""
    named = {"first": 1, "median": (episodes + 1) // 2, "last": episodes}
    numbers = sorted({named[w] if w in named else int(w) for w in words})
    outside = [n for n in numbers if not 1 <= n <= episodes]
    if outside:
        raise ConfigError(f"video.episodes={list(words)!r} is out of range: the RL run has episodes 1..{episodes}, "
                          f"not {', '.join(map(str, outside))}; name episodes in 1..{episodes} or first, median, last")
    return numbers


def check_writer(fmt: str) -> None:
    """Raises ConfigError when the writer of ``fmt`` cannot run here: mp4 without ffmpeg on PATH."""
    if not WRITERS[fmt].isAvailable():
        raise ConfigError(f"video.format={fmt} needs ffmpeg, which is not on PATH; install it (apt install ffmpeg, "
                          "or conda install ffmpeg) or use video.format=gif")


@dataclass
class EpisodeVideo:
    """One episode's video, with what it shows: its poses [T, 3], rewards [T], outcome and target, in the
    run's room with its robot."""

    episode: int
    path: Path
    poses: np.ndarray
    rewards: np.ndarray
    outcome: str
    target: int
    title: str
    room: EnvConfig
    robot: RobotConfig
    fps: int

    @property
    def frames(self) -> int:
        return len(self.poses)


def write_episode_video(video: EpisodeVideo, camera: np.ndarray, lidar: np.ndarray,
                        tick: Callable[[], None] = lambda: None) -> Path:
    """Writes the episode's video from its camera frames [T, H, W, 3] uint8 and lidar scans [T, beams] (one
    per pose: srlcli.sim.replay.episode_observations), one frame per step, calling ``tick`` after each frame;
    returns the video's path."""
    frame = _Frame(video)
    video.path.parent.mkdir(parents=True, exist_ok=True)
    # the writers choose the container from the file's suffix, so the partial file keeps it (paths'
    # atomic_write appends its own suffix)
    partial = video.path.with_name(f".{video.path.stem}.partial-{os.getpid()}{video.path.suffix}")
    try:
        writer = WRITERS[video.path.suffix[1:]](fps=video.fps)
        with writer.saving(frame.fig, str(partial), dpi=100):
            for step in range(video.frames):
                frame.show(step, camera[step], lidar[step])
                writer.grab_frame()
                tick()
        os.replace(partial, video.path)
    finally:
        partial.unlink(missing_ok=True)
    return video.path


class _Frame:
    """The video's figure: the map with the track (left), the camera (middle), the lidar (right); ``show``
    moves them to one step."""

    def __init__(self, video: EpisodeVideo):
        room, robot = video.room, video.robot
        self.video, self.robot = video, robot
        fig = self.fig = Figure(figsize=(11.0, 4.2))
        grid = fig.add_gridspec(1, 3, width_ratios=[1.15, 1.1, 0.9], left=0.06, right=0.97, bottom=0.12,
                                top=0.76, wspace=0.3)
        self.map = fig.add_subplot(grid[0])
        draw_room(self.map, room, show_targets=False)
        for i, (tx, ty) in enumerate(room.targets):
            active = i == video.target
            self.map.add_patch(Circle((tx, ty), room.target_radius_m, facecolor="gold" if active else "none",
                                      edgecolor="darkgoldenrod", linestyle="-" if active else ":", alpha=0.8,
                                      zorder=4))
            self.map.annotate(f"T{i + 1}", (tx, ty), ha="center", va="center", fontsize=8, zorder=6)
        # titles at a fixed height: placing them above the tick labels anew costs a third of each frame
        self.map.set_title("room from above: track so far", fontsize=10, y=1.02)
        (self.track,) = self.map.plot([], [], color="tab:purple", linewidth=1.5, zorder=6)
        half_fov = robot.camera.hfov_deg / 2
        self.view = Wedge((0, 0), 0.6, -half_fov, half_fov, facecolor="tab:purple", alpha=0.15, zorder=6)
        self.body = Circle((0, 0), ROBOT_RADIUS_M, facecolor="white", edgecolor="tab:purple", linewidth=1.5,
                           zorder=7)
        self.map.add_patch(self.view)
        self.map.add_patch(self.body)
        (self.heading,) = self.map.plot([], [], color="tab:purple", linewidth=2, zorder=8)

        self.camera = fig.add_subplot(grid[1])
        height, width = robot.camera.height_px, robot.camera.width_px
        self.image = self.camera.imshow(np.zeros((height, width, 3), np.uint8), interpolation="nearest")
        self.camera.set_xticks([])
        self.camera.set_yticks([])
        self.camera.set_title(f"camera ({width} x {height}, {robot.camera.hfov_deg:g} deg)", fontsize=10, y=1.02)

        lidar = robot.lidar
        self.lidar = fig.add_subplot(grid[2], projection="polar")
        self.lidar.set_theta_zero_location("N")  # beam 0 points ahead, beams turn counter-clockwise as on the map
        self.lidar.set_ylim(0, lidar.max_range_m)
        self.angles = np.arange(lidar.num_beams + 1) * (2 * math.pi / lidar.num_beams)  # closed around
        circle = np.linspace(0, 2 * math.pi, 73)
        self.lidar.plot(circle, np.full_like(circle, robot.collision_distance_m), color="tab:red", linestyle="--",
                        linewidth=1, label=f"collision ({robot.collision_distance_m:g} m)")
        (self.scan,) = self.lidar.plot([], [], color="tab:blue", marker=".", markersize=4, linewidth=1)
        self.lidar.set_title(f"lidar ({lidar.num_beams} beams, {lidar.max_range_m:g} m)", fontsize=10, y=1.08)
        self.lidar.set_thetagrids([0, 90, 180, 270], ["ahead", "left", "behind", "right"], fontsize=8)
        self.lidar.set_rticks([r for r in (1.0, 2.0, 3.0, 4.0, 5.0) if r < lidar.max_range_m])
        self.lidar.set_rlabel_position(135)
        self.lidar.tick_params(labelsize=7)
        self.lidar.legend(loc="lower center", bbox_to_anchor=(0.5, -0.22), fontsize=7, frameon=False)
        self.fill = None
        fig.suptitle(video.title, fontsize=10, y=0.97)
        self.status = fig.text(0.5, 0.875, "", ha="center", fontsize=10)

    def show(self, step: int, camera: np.ndarray, lidar: np.ndarray) -> None:
        x, y, theta = (float(v) for v in self.video.poses[step])
        self.track.set_data(self.video.poses[: step + 1, 0], self.video.poses[: step + 1, 1])
        self.body.center = (x, y)
        self.view.set_center((x, y))
        self.view.set_theta1(math.degrees(theta) - self.robot.camera.hfov_deg / 2)
        self.view.set_theta2(math.degrees(theta) + self.robot.camera.hfov_deg / 2)
        self.heading.set_data([x, x + 0.25 * math.cos(theta)], [y, y + 0.25 * math.sin(theta)])
        self.image.set_data(camera)
        ranges = np.append(lidar, lidar[0])
        self.scan.set_data(self.angles, ranges)
        if self.fill is not None:
            self.fill.remove()
        self.fill = self.lidar.fill(self.angles, ranges, color="tab:blue", alpha=0.15)[0]
        last = step == self.video.frames - 1
        reward = f"reward {self.video.rewards[step]:+.2f}" + (f" ({self.video.outcome})" if last else "")
        self.status.set_text(f"step {step + 1} of {self.video.frames}   x {x:+.2f} m, y {y:+.2f} m, "
                             f"theta {math.degrees(theta):+.0f} deg   {reward}")
