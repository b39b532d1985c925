"""srl plot: the thesis's figures for an SRL run and an RL run, as PNGs in each run's ``figures/`` folder.

SRL run: dataset positions coloured by reward (5.6), PCA in 2 and 3 components (5.7), t-SNE (5.7, B.x),
explained variance (5.15a), the near-wall PCA (5.21), the neighbours' reward difference (5.20). RL run:
episode and terminal reward (5.1), visited positions coloured by time (5.2), Q-value against position (E.3).
A gym task has no map and no lidar: its SRL run gets the state figures (the PCA coloured by reward is fig.
5.30a), its RL run the rewards. Figures newer than their inputs are kept (the stage then does nothing).
With ``video.episodes``, videos of those RL episodes too, kept the same way: the simulator replays each
episode's sensors at its logged poses (srlcli/sim/replay.py), srlcli/plots/video.py draws them.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np
import pandas as pd
from omegaconf import DictConfig, OmegaConf
from rich.console import Console

from srlcli.analysis.metrics import explained_variance, near_wall, reward_smoothness
from srlcli.outcome import StageResult
from srlcli.plots import figures
from srlcli.plots.rewards import episode_rewards, neighbour_reward_difference
from srlcli.plots.video import EpisodeVideo, check_writer, chosen_episodes, video_name, write_episode_video
from srlcli.progress import progress_bar, stderr_console
from srlcli.runs import rl_run_dir, srl_run_dir
from srlcli.runs.finished import rl_run_files, srl_run_files, training_representation
from srlcli.schema import EnvConfig, PlotConfig, RobotConfig, to_object, validate_plot
from srlcli.sim.replay import drawn_targets, episode_observations, episode_target, logged_target
from srlcli.tracking import check_tracker, log_figures

SRL_FIGURES = ("positions_reward.png", "pca.png", "tsne.png", "explained_variance.png", "near_wall_pca.png",
               "neighbour_reward_difference.png")
RL_FIGURES = ("rewards.png", "visited_positions.png", "q_values.png")
MAP_FIGURES = ("positions_reward.png", "near_wall_pca.png", "visited_positions.png", "q_values.png")  # rooms only


def figure_names(env: EnvConfig, names: tuple[str, ...]) -> tuple[str, ...]:
    """The figures of ``names`` that the env has: a gym task has no room map and no lidar."""
    return names if env.gym is None else tuple(n for n in names if n not in MAP_FIGURES)


def _up_to_date(folder: Path, names: tuple[str, ...], inputs: list[Path]) -> bool:
    newest_input = max(p.stat().st_mtime for p in inputs)
    return all((folder / n).exists() and (folder / n).stat().st_mtime >= newest_input for n in names)


def plot_srl(c: PlotConfig, tick: Callable[[str], None] = lambda name: None) -> list[Path]:
    """Draws the SRL run's figures, calling ``tick(name)`` after each; returns them ([] if up to date)."""
    files = srl_run_files(c)
    out = files["encoder"].parent / "figures"
    if _up_to_date(out, figure_names(c.env, SRL_FIGURES), [files["encoder"], files["states"]]):
        return []
    rep = training_representation(c, files)
    out.mkdir(exist_ok=True)
    title = f"{c.env.name}: {c.priors.name}, {c.encoder.name}, seed {c.seed}"
    wall = near_wall(rep.lidar, c.near_wall_m)
    room = c.env.gym is None
    if room:
        figures.positions_by_reward(rep.pose, rep.reward, c.env, f"{c.env.name}: dataset positions by reward",
                                    out / "positions_reward.png")
        tick("positions_reward.png")
    figures.state_projection(rep.states, rep.reward, f"{title}: principal components", out / "pca.png")
    tick("pca.png")
    figures.state_tsne(rep.states, rep.reward, f"{title}: t-SNE", out / "tsne.png", samples=c.tsne_samples,
                       seed=c.seed)
    tick("tsne.png")
    figures.explained_variance(explained_variance(rep.states), f"{title}: explained variance",
                               out / "explained_variance.png")
    tick("explained_variance.png")
    differences = {"all samples": reward_smoothness(rep.states, rep.reward, seed=c.seed)}
    if wall.sum() > 5:
        figures.near_wall_projection(rep.states, rep.reward, wall,
                                     f"{title}: near the walls (lidar < {c.near_wall_m} m)", out / "near_wall_pca.png")
        differences["near the walls"] = reward_smoothness(rep.states[wall], rep.reward[wall], seed=c.seed)
    if room:
        tick("near_wall_pca.png")
    neighbour_reward_difference(differences, f"{title}: reward difference between neighbours",
                                out / "neighbour_reward_difference.png")
    tick("neighbour_reward_difference.png")
    return sorted(out.glob("*.png"))


def plot_rl(c: PlotConfig, tick: Callable[[str], None] = lambda name: None) -> list[Path]:
    """Draws the RL run's figures, calling ``tick(name)`` after each; returns them ([] if up to date)."""
    files = rl_run_files(c)
    out = files["actor"].parent / "figures"
    if _up_to_date(out, figure_names(c.env, RL_FIGURES), [files["episodes"], files["trajectories"]]):
        return []
    out.mkdir(exist_ok=True)
    episodes = pd.read_csv(files["episodes"])
    with np.load(files["trajectories"]) as npz:
        traj = {k: npz[k] for k in npz.files}
    where = c.env.name if c.env.gym is not None else f"{c.env.name}, target {c.env.target}"
    title = f"{where}: state {c.state.tag}, seed {c.seed}"
    episode_rewards(episodes, title, out / "rewards.png")
    tick("rewards.png")
    if c.env.gym is not None:
        return sorted(out.glob("*.png"))
    figures.visited_positions(traj["pose"], traj["episode"], c.env, f"{title}: visited positions",
                              out / "visited_positions.png")
    tick("visited_positions.png")
    figures.q_value_map(traj["pose"], traj["q"], c.env, f"{title}: Q(s, pi(s))", out / "q_values.png")
    tick("q_values.png")
    return sorted(out.glob("*.png"))


def run(cfg: DictConfig) -> StageResult:
    """Returns the StageResult of the stage for a composed ``plot`` config, with the figures and videos written
    as its files (none where all were up to date). Raises SrlError for bad input, before anything is drawn."""
    c: PlotConfig = to_object(cfg, PlotConfig)
    validate_plot(c)
    console = stderr_console()
    if c.what in ("srl", "all"):
        srl_run_files(c)  # every input checked before any figure is drawn
    if c.what in ("rl", "all"):
        rl_run_files(c)
    check_tracker(c.logger)
    videos = planned_videos(c, rl_run_files(c)) if c.video.episodes else []  # checked before drawing, too
    written: list[Path] = []
    kinds = [(w, draw, figure_names(c.env, names))
             for w, draw, names in (("srl", plot_srl, SRL_FIGURES), ("rl", plot_rl, RL_FIGURES))
             if c.what in (w, "all")]
    with progress_bar("plot", sum(len(names) for *_, names in kinds), unit="figures", plain_every=1) as bar:
        done = 0
        for what, draw, names in kinds:
            def tick(name: str, what: str = what) -> None:
                nonlocal done
                done += 1
                bar.update(0, completed=done, status=f"{what} {name}")

            paths = draw(c, tick)
            written += paths
            if paths:  # into the tracker's record of the run they are drawn from (logger=csv: nowhere)
                run_dir = (srl_run_dir(c.out_root, c.env.name, c.srl_run) if what == "srl"
                           else rl_run_dir(c.out_root, c.env.name, c.rl_run))
                log_figures(c.logger, c.out_root, run_dir, paths)
            if not paths:
                done += len(names)
                bar.update(0, completed=done, status=f"{what} figures up to date")
                console.print(f"{what.upper()} figures are up to date; nothing to do")
    if written:
        folders = sorted({str(p.parent) for p in written})
        console.print(f"wrote {len(written)} figures in " + ", ".join(f"[bold]{f}[/]" for f in folders))
    if c.video.episodes:
        written += _write_videos(videos, console)
    return StageResult("plot", files=tuple(written))


def run_world(files: dict[str, Path]) -> tuple[EnvConfig, RobotConfig, int]:
    """Returns the room, robot and seed an RL run trained with, from its config.yaml."""
    saved = OmegaConf.load(files["config"])
    return to_object(saved.env, EnvConfig), to_object(saved.robot, RobotConfig), int(saved.seed)


def planned_videos(c: PlotConfig, files: dict[str, Path]) -> list[EpisodeVideo]:
    """Returns the videos ``c.video`` asks of the RL run with ``files``, leaving out those newer than its
    trajectories.npz. Raises ConfigError for an episode the run does not have or a format that cannot be
    written here, SrlError for an episode whose target cannot be told: all before anything is drawn."""
    check_writer(c.video.format)
    log = pd.read_csv(files["episodes"])
    numbers = chosen_episodes(list(c.video.episodes), len(log))
    room, robot, seed = run_world(files)
    drawn = drawn_targets(room, robot, seed, len(log))
    out = files["actor"].parent / "figures"
    newest_input = files["trajectories"].stat().st_mtime
    with np.load(files["trajectories"]) as npz:
        episode, pose, reward = npz["episode"], npz["pose"], npz["reward"]
        logged = npz["target"] if "target" in npz.files else None  # runs before targets were logged have none
    videos = []
    for n in numbers:
        path = out / video_name(n, c.video.format)
        if path.exists() and path.stat().st_mtime >= newest_input:
            continue
        row = log[log["episode"] == n].iloc[0]
        at = episode == n
        target = logged_target(room, logged[at]) if logged is not None else None
        if target is None:
            target = episode_target(room, pose[at], reward[at], n, None if drawn is None else drawn[n - 1])
        steps = f"{row['steps']} step" + ("s" if row["steps"] != 1 else "")
        title = (f"{room.name}, target T{target + 1}: state {c.state.tag}, seed {c.seed}; episode {n} of {len(log)} "
                 f"({row['outcome']} after {steps})")
        videos.append(EpisodeVideo(n, path, pose[at], reward[at], str(row["outcome"]), target, title, room, robot,
                                   c.video.fps))
    return videos


def _write_videos(videos: list[EpisodeVideo], console: Console) -> list[Path]:
    """Writes the planned episode videos with a progress bar over their frames; returns them."""
    if not videos:
        console.print("RL videos are up to date (newer than trajectories.npz); nothing to do")
        return []
    with progress_bar("plot videos", sum(v.frames for v in videos), unit="frames") as bar:
        done = 0
        for video in videos:
            def tick(video: EpisodeVideo = video) -> None:
                nonlocal done
                done += 1
                bar.update(0, completed=done, status=video.path.name)

            camera, lidar = episode_observations(video.room, video.robot, video.poses, video.target)
            write_episode_video(video, camera, lidar, tick)
    console.print(f"wrote {len(videos)} videos in [bold]{videos[0].path.parent}[/]: "
                  + ", ".join(v.path.name for v in videos))
    return [v.path for v in videos]
