"""srl evaluate's, plot's, compare's and report's schemas, and their checks."""

from __future__ import annotations

from dataclasses import dataclass, field

from omegaconf import MISSING

from srlcli.schema.checks import check, check_out_root, check_run_name
from srlcli.schema.logger import LoggerConfig, validate_logger
from srlcli.schema.rl import StateConfig
from srlcli.schema.srl import EncoderConfig, PriorSetConfig
from srlcli.schema.world import EnvConfig, RobotConfig


@dataclass
class KnnConfig:
    k: int = MISSING  # neighbours in state space
    samples: int = MISSING  # random query samples (SRL Zoo's KNN-MSE)


@dataclass
class EvaluateConfig:
    env: EnvConfig = MISSING
    robot: RobotConfig = MISSING
    priors: PriorSetConfig = MISSING
    encoder: EncoderConfig = MISSING
    state: StateConfig = MISSING
    what: str = MISSING  # srl | rl | all
    seed: int = MISSING
    srl_run: str = MISSING  # outputs/<env>/srl/<srl_run>/
    learner: str = MISSING  # the RL run's rl.name (ddpg, td3, sac), which its default name carries
    rl_seed: int | None = MISSING  # the RL run's rl.seed (None: seed), which its default name carries where it differs
    rl_run: str = MISSING  # outputs/<env>/rl/<rl_run>/
    test_dataset: str = MISSING  # outputs/<env>/data/<name>.npz to test the encoder on (generalisation, E.1)
    near_wall_m: float = MISSING  # near-wall subset: closest lidar reading below this (5.20)
    last_episodes: int = MISSING
    knn: KnnConfig = field(default_factory=KnnConfig)
    out_root: str = MISSING


VIDEO_EPISODE_WORDS = ("first", "median", "last")  # first: episode 1, last: the run's last, median: between
VIDEO_FORMATS = ("gif", "mp4")


@dataclass
class VideoConfig:
    """Episode videos of the RL run: the room map with the track so far, the camera and the lidar, per step."""

    episodes: list[str] = MISSING  # episode numbers or first/median/last; []: no video
    format: str = MISSING  # gif | mp4 (mp4 needs ffmpeg)
    fps: int = MISSING  # video frames, one per episode step, per second


@dataclass
class PlotConfig(EvaluateConfig):
    tsne_samples: int = MISSING  # samples in the t-SNE figure
    logger: LoggerConfig = MISSING  # the experiment tracker the figures are reported to, with their runs
    video: VideoConfig = field(default_factory=VideoConfig)


@dataclass
class CompareConfig:
    """SRL runs of one room side by side, with the RL runs on them (5.3, appendix E)."""

    env: EnvConfig = MISSING
    robot: RobotConfig = MISSING
    seed: int = MISSING
    runs: list[str] = MISSING  # SRL run names under outputs/<env>/srl/
    rl_runs: list[str] = MISSING  # [] : each SRL run's train-rl run for env.target, if any
    name: str = MISSING  # outputs/<env>/compare/<name>/
    test_dataset: str = MISSING  # outputs/<env>/data/<name>.npz, e.g. gathered with `srl collect policy=actor`
    near_wall_m: float = MISSING
    tsne_samples: int = MISSING
    out_root: str = MISSING


@dataclass
class ReportConfig:
    """Results over seeds from one or more sweep folders: IQM, bootstrap intervals, the thesis beside them."""

    sweeps: list[str] = MISSING  # multirun folders (hydra.sweep.dir), each with <n>/job.json
    archive: list[str] = MISSING  # archive folders (results/<name>/), written by srl archive
    name: str = MISSING  # outputs/report/<name>/
    out: str = MISSING  # the report's folder; "": <out_root>/report/<name>
    markdown: str = MISSING  # also write the report's markdown here (docs/results.md), figure links relative to it
    out_root: str = MISSING
    confidence: float = MISSING  # of the bootstrap intervals
    resamples: int = MISSING  # bootstrap resamples
    seed: int = MISSING  # of the bootstrap
    solved_hits: int = MISSING  # a room counts as solved with at least this many hits in the last 100 episodes
    min_seeds: int = MISSING  # fewer seeds than this give numbers but no verdict
    window: int = MISSING  # moving average of the reward curves
    figures: bool = MISSING  # false: the tables and the markdown (its figure links as ever), no PNG drawn


def validate_evaluate(cfg: EvaluateConfig) -> None:
    """Raises ConfigError naming the first evaluate key outside its range."""
    check_out_root(cfg.out_root)
    check(cfg.what in ("srl", "rl", "all"), "what", cfg.what, "use srl, rl or all")
    check(cfg.knn.k >= 1, "knn.k", cfg.knn.k, "must be >= 1")
    check(cfg.knn.samples >= 1, "knn.samples", cfg.knn.samples, "must be >= 1")
    check(cfg.near_wall_m > 0, "near_wall_m", cfg.near_wall_m, "must be > 0")
    check(cfg.last_episodes >= 1, "last_episodes", cfg.last_episodes, "must be >= 1")
    for key in ("srl_run", "rl_run"):
        value = getattr(cfg, key)
        check(bool(value) and "/" not in value and not value.startswith("."), key, value, "need a plain folder name")


def validate_plot(cfg: PlotConfig) -> None:
    """Raises ConfigError naming the first plot key outside its range."""
    validate_evaluate(cfg)
    check(cfg.tsne_samples >= 10, "tsne_samples", cfg.tsne_samples, "must be >= 10")
    validate_logger(cfg.logger)
    validate_video(cfg)


def validate_video(cfg: PlotConfig) -> None:
    """Raises ConfigError naming the first video key outside its range; the episode numbers are checked
    against the run's episodes where the run is read."""
    v = cfg.video
    for word in v.episodes:
        check(word in VIDEO_EPISODE_WORDS or word.isdigit() and int(word) >= 1, "video.episodes", list(v.episodes),
              f"'{word}' is neither an episode number (1, 2, ...) nor one of {', '.join(VIDEO_EPISODE_WORDS)}")
    check(v.format in VIDEO_FORMATS, "video.format", v.format, "use gif, or mp4 (needs ffmpeg)")
    check(v.fps >= 1, "video.fps", v.fps, "must be >= 1 video frames (episode steps) per second")
    if v.episodes:
        check(cfg.what in ("rl", "all"), "what", cfg.what,
              "video.episodes draws episodes of the RL run: use what=rl or what=all, or video.episodes=[]")
        check(cfg.env.gym is None, "video.episodes", list(v.episodes),
              f"env '{cfg.env.name}' is a gym task with no room to draw, and its RL run stores no frames: "
              "videos are of rooms only; leave video.episodes=[]")


def validate_compare(cfg: CompareConfig) -> None:
    """Raises ConfigError naming the first compare key outside its range."""
    check_out_root(cfg.out_root)
    check(len(cfg.runs) >= 1, "runs", list(cfg.runs), "name at least one SRL run")
    check(len(set(cfg.runs)) == len(cfg.runs), "runs", list(cfg.runs), "each run once")
    for run in cfg.runs:
        check_run_name(run)
    check(not cfg.rl_runs or len(cfg.rl_runs) == len(cfg.runs), "rl_runs", list(cfg.rl_runs),
          f"name one RL run per SRL run ({len(cfg.runs)}), or none")
    check_run_name(cfg.name)
    check(0 <= cfg.env.target < len(cfg.env.targets), "env.target", cfg.env.target,
          f"room '{cfg.env.name}' has targets 0..{len(cfg.env.targets) - 1}")
    check(cfg.near_wall_m > 0, "near_wall_m", cfg.near_wall_m, "must be > 0")
    check(cfg.tsne_samples >= 10, "tsne_samples", cfg.tsne_samples, "must be >= 10")


def validate_report(cfg: ReportConfig) -> None:
    """Raises ConfigError naming the first report key outside its range."""
    check_out_root(cfg.out_root)
    check(len(cfg.sweeps) + len(cfg.archive) >= 1, "sweeps", list(cfg.sweeps),
          "name at least one sweep folder, e.g. sweeps=[outputs/multirun/sweep], or archive=[results/<name>]")
    check(len(set(cfg.sweeps)) == len(cfg.sweeps), "sweeps", list(cfg.sweeps), "each folder once")
    check(len(set(cfg.archive)) == len(cfg.archive), "archive", list(cfg.archive), "each folder once")
    check_run_name(cfg.name)
    check(0.5 <= cfg.confidence < 1, "confidence", cfg.confidence, "must be in [0.5, 1)")
    check(cfg.resamples >= 100, "resamples", cfg.resamples, "must be >= 100")
    check(0 <= cfg.solved_hits <= 100, "solved_hits", cfg.solved_hits, "must be in 0..100")
    check(cfg.min_seeds >= 1, "min_seeds", cfg.min_seeds, "must be >= 1")
    check(cfg.window >= 1, "window", cfg.window, "must be >= 1")
    check(not cfg.markdown or cfg.markdown.endswith(".md"), "markdown", cfg.markdown, "must end in .md, or be empty")


@dataclass
class ArchiveConfig:
    """The finished runs of sweep folders into the repository's archive: <root>/<name>/, one file per run."""

    sweeps: list[str] = MISSING  # multirun folders (hydra.sweep.dir)
    name: str = MISSING  # the collection: results/<name>/
    root: str = MISSING


def validate_archive(cfg: ArchiveConfig) -> None:
    """Raises ConfigError naming the first archive key outside its range."""
    check(len(cfg.sweeps) >= 1, "sweeps", list(cfg.sweeps), "name at least one sweep folder, e.g. "
          "sweeps=[outputs/multirun/sweep]")
    check(len(set(cfg.sweeps)) == len(cfg.sweeps), "sweeps", list(cfg.sweeps), "each folder once")
    check_run_name(cfg.name)


@dataclass
class PagesConfig:
    """Every results page of the repository, made again from the archive by the report commands of a manifest."""

    manifest: str = MISSING
    check: bool = MISSING  # make the pages into a scratch folder and compare them with the committed ones
