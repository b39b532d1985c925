"""The dataset preview: a map of the visited positions and a strip of camera frames with lidar scans."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from srlcli.plots import save_figure
from srlcli.plots.room import draw_room
from srlcli.schema import EnvConfig


def dataset_preview(arrays: dict[str, np.ndarray], room: EnvConfig, max_range_m: float, path: Path,
                    frames: int = 8) -> None:
    """Writes a PNG: top-down map with start, targets and visited positions; ``frames`` camera images
    evenly spread over the dataset, each above its lidar scan (polar, beam 0 straight ahead). A gym task
    (no lidar, no map) gets its frames above the reward of every sample."""
    if room.gym is not None:
        _task_preview(arrays, room, path, frames)
        return
    pose = arrays["pose"]
    n = len(pose)
    picks = np.linspace(0, n - 1, num=min(frames, n)).astype(int)
    cols = len(picks)
    fig = Figure(figsize=(max(10.0, 1.6 * cols), 9.0))
    grid = fig.add_gridspec(3, cols, height_ratios=[4.0, 1.0, 1.3], hspace=0.35)
    ax = fig.add_subplot(grid[0, :])
    visited = ax.scatter(pose[:, 0], pose[:, 1], s=1, c=np.arange(n), cmap="viridis", alpha=0.4, zorder=2,
                         label=f"visited ({n} samples)")
    fig.colorbar(visited, ax=ax, location="left", label="sample index (collection order)", fraction=0.03, pad=0.14)
    draw_room(ax, room)
    ax.plot(pose[picks, 0], pose[picks, 1], "r+", markersize=10, zorder=6, label="frames below")
    episodes = int(arrays["episode"][-1]) + 1
    hits = int((arrays["outcome"] == 2).sum())
    ax.set_title(f"{room.description or room.name}: {n} samples, {episodes} episodes, {hits} target hits")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    for col, i in enumerate(picks):
        cam = fig.add_subplot(grid[1, col])
        cam.imshow(arrays["camera"][i], interpolation="nearest")
        cam.set_title(f"#{i}", fontsize=8)
        cam.axis("off")
        scan = fig.add_subplot(grid[2, col], projection="polar")
        beams = arrays["lidar"][i]
        angles = np.arange(len(beams)) * 2 * np.pi / len(beams)
        scan.set_theta_zero_location("N")  # beam 0 (ahead) points up, matching the camera above it
        scan.plot(np.append(angles, angles[0]), np.append(beams, beams[0]), linewidth=1)
        scan.set_ylim(0, max_range_m)
        scan.set_xticks([])
        scan.set_yticks([])
    save_figure(fig, path)


def _task_preview(arrays: dict[str, np.ndarray], task: EnvConfig, path: Path, frames: int) -> None:
    reward = arrays["reward"]
    n = len(reward)
    picks = np.linspace(0, n - 1, num=min(frames, n)).astype(int)
    fig = Figure(figsize=(max(10.0, 1.6 * len(picks)), 5.0))
    grid = fig.add_gridspec(2, len(picks), height_ratios=[1.2, 1.0], hspace=0.4)
    for col, i in enumerate(picks):
        cam = fig.add_subplot(grid[0, col])
        cam.imshow(arrays["camera"][i], interpolation="nearest")
        cam.set_title(f"#{i}", fontsize=8)
        cam.axis("off")
    ax = fig.add_subplot(grid[1, :])
    ax.plot(np.arange(n), reward, linewidth=0.5)
    ax.plot(picks, reward[picks], "r+", markersize=10, label="frames above")
    ax.set_xlabel("sample")
    ax.set_ylabel("reward r_{t+1}")
    ax.legend(loc="lower right", fontsize=8)
    episodes = int(arrays["episode"][-1]) + 1
    fig.suptitle(f"{task.description or task.name}: {n} samples, {episodes} episodes")
    save_figure(fig, path)
