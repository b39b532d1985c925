"""Typed config schemas (structured configs) and their range checks.

Hydra merges every YAML file into these dataclasses, so a misspelt key or a wrong type fails during
composition. Ranges and cross-field limits (v_max above the robot's 0.26 m/s, say) are checked by
``validate_*`` right after composition, before any work, with the full key in the message.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import Enum
from typing import Any

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING, DictConfig, OmegaConf

from srlcli.errors import ConfigError


class DriveMode(str, Enum):
    kinematic = "kinematic"
    wheels = "wheels"


@dataclass
class LidarConfig:
    num_beams: int = 40
    min_range_m: float = 0.12
    max_range_m: float = 3.5
    noise_std_m: float = 0.0


@dataclass
class CameraConfig:
    width_px: int = 32
    height_px: int = 24
    hfov_deg: float = 62.2
    # Rendered at render_scale x the observation size, then area-averaged down (anti-aliasing).
    render_scale: int = 2
    near_m: float = 0.01
    far_m: float = 20.0


@dataclass
class RobotConfig:
    name: str = "waffle_pi"
    urdf: str = "turtlebot3_waffle_pi.urdf"
    wheel_radius_m: float = 0.033
    wheel_separation_m: float = 0.287
    max_v_mps: float = 0.26
    max_w_radps: float = 1.82
    drive: DriveMode = DriveMode.kinematic
    physics_dt_s: float = 1.0 / 240.0
    wheel_max_torque_nm: float = 1.5
    collision_distance_m: float = 0.26
    lidar: LidarConfig = field(default_factory=LidarConfig)
    camera: CameraConfig = field(default_factory=CameraConfig)


@dataclass
class WallConfig:
    """A straight wall along its centre line from ``start`` to ``end`` (x, y in metres)."""

    start: list[float] = MISSING
    end: list[float] = MISSING
    color: list[float] = MISSING
    thickness_m: float = 0.1
    height_m: float = 1.0


@dataclass
class BlockConfig:
    """A box standing on the floor; ``collision: false`` makes it a visual-only feature."""

    center: list[float] = MISSING
    size_m: list[float] = MISSING
    color: list[float] = MISSING
    yaw_rad: float = 0.0
    collision: bool = True


@dataclass
class PoseConfig:
    x: float = 0.0
    y: float = 0.0
    theta_rad: float = 0.0


@dataclass
class RewardConfig:
    """Eq. 4.3: -terminal on collision, +terminal at the target, else 1 - exp(a * distance)."""

    terminal: float = 20.0
    a: float = 0.5


@dataclass
class ActionLimits:
    """v in [0, v_max_mps] (zeta), w in [-w_max_radps, w_max_radps]."""

    v_max_mps: float = 0.15
    w_max_radps: float = 0.2


@dataclass
class EnvConfig:
    name: str = MISSING
    description: str = ""
    walls: list[WallConfig] = MISSING
    blocks: list[BlockConfig] = field(default_factory=list)
    shading: bool = True
    floor_color: list[float] = field(default_factory=lambda: [0.55, 0.55, 0.55])
    start: PoseConfig = field(default_factory=PoseConfig)
    targets: list[list[Any]] = MISSING  # [x, y] each; Any so that env.targets=[[1,1]] is taken (checked below)
    target: int = 0
    target_radius_m: float = 0.25
    reward: RewardConfig = field(default_factory=RewardConfig)
    action: ActionLimits = field(default_factory=ActionLimits)
    max_steps: int = 150
    control_dt_s: float = 1.0
    # Training length L of a recurrent encoder in this room (4.2.3); unset: 8. Unset keys (None) are left
    # out of artefact identities, so rooms without one keep the identity they had.
    sequence_length: int | None = None


@dataclass
class OUNoiseConfig:
    """Eq. 4.1 in normalised action units: x in [-1, 1] maps linearly onto [low, high] of each action."""

    theta: float = 0.05
    sigma: float = 0.2
    mu: float = 0.0
    dt: float = 1.0


@dataclass
class CollectConfig:
    env: EnvConfig = MISSING
    robot: RobotConfig = MISSING
    samples: int = 30000
    name: str = "train"
    seed: int = 0
    overwrite: bool = False
    out_root: str = "outputs"
    noise: OUNoiseConfig = field(default_factory=OUNoiseConfig)
    preview_frames: int = 8
    policy: str = "random"  # random: OU exploration; actor: a train-rl actor plus its noise schedule (E.1)
    actor_run: str = ""  # policy=actor: outputs/<env>/rl/<actor_run>/actor.pt


@dataclass
class EncoderConfig:
    """One of conf/encoder/: the architecture (fig. 4.5-4.7) and its widths."""

    name: str = MISSING
    arch: str = MISSING  # late_fusion | early_fusion | rgb_pooled
    state_dim: int = 5
    camera_channels: list[int] = field(default_factory=lambda: [4, 8])
    lidar_channels: list[int] = field(default_factory=lambda: [8])
    stream_width: int = 64  # early fusion: width of each stream before fusing
    hidden: list[int] = field(default_factory=list)  # layers after fusion (early fusion, rgb_pooled)
    output_noise_std: float = 1e-6
    # The recurrent encoder (fig. 4.8) only; None elsewhere (and then left out of artefact identities).
    base: str | None = None  # whose conv streams feed the LSTM: late_fusion | early_fusion
    lstm_hidden: int | None = None  # units per LSTM layer (256)
    lstm_layers: int | None = None  # 2
    dropout: float | None = None  # between and after the LSTM layers
    sequence_length: int | None = None  # training length L; None: the room's env.sequence_length
    context: str | None = None  # what a state has seen at rollout: episode (None) | window (the last L steps)


@dataclass
class PriorSetConfig:
    """One of conf/priors/: which priors with which weights (w1-w4), L2 weight w5, parameters, training."""

    name: str = MISSING
    description: str = ""
    weights: dict[str, float] = MISSING  # prior name (srlcli.srl.priors.PRIORS) -> weight
    l2_weight: float = 0.0
    eps: float = 0.01
    kappa: float = 0.01
    mu: float = 0.1
    alpha: float = 2.0
    beta: float = 10.0
    lr: float = 5e-4
    batch_size: int = 256
    epochs: int = 20
    split_size: int = 1000  # memory split scanned per step of the partner search (algorithms 3, 4)
    # Delta r_t of the reward-variation priors (sets 2, 4): "next" r_{t+2} - r_{t+1} as algorithm 4 indexes
    # memory entries, "eq3_5" r_{t+1} - r_t as eq. 3.5 defines it
    reward_variation: str = "next"


@dataclass
class TrainSrlConfig:
    env: EnvConfig = MISSING
    robot: RobotConfig = MISSING
    priors: PriorSetConfig = MISSING
    encoder: EncoderConfig = MISSING
    dataset: str = "train"  # outputs/<env>/data/<dataset>.npz, written by srl collect
    seed: int = 0
    device: str = "auto"  # auto (CUDA when present), cpu, cuda, cuda:1, ...
    precision: str = "auto"  # the encoder's conv streams: auto (bf16 where the hardware has it), fp32, bf16
    run: str = MISSING  # run folder name under outputs/<env>/srl/
    overwrite: bool = False
    resume: bool = False  # continue an interrupted run from its last finished epoch
    out_root: str = "outputs"
    max_samples: int = 0  # use only the first N dataset samples (0: all)


class StateSource(str, Enum):
    gt = "gt"  # ground truth (x_r, y_r, theta_r, x_t, y_t): the thesis's baseline
    srl = "srl"  # the encoder of a train-srl run


@dataclass
class DdpgNoiseConfig:
    """OU exploration noise of eq. 4.1, sigma decayed linearly over ``decay_episodes`` (4.2.1)."""

    theta: float = 0.35
    mu: float = 0.0
    dt: float = 1.0
    sigma_max: float = 0.15
    sigma_min: float = 0.02
    decay_episodes: int = 250


@dataclass
class RlRewardConfig:
    """What DDPG learns from beside eq. 4.3 (srlcli/rl/reward.py); the defaults are the thesis's reward."""

    collision: str = "thesis"  # thesis: -r_t; timeout: -r_t plus the step rewards a time-out would still collect
    shaping: float = 0.0  # k of potential-based shaping with Phi = -k * distance to the target; 0: none
    distance: str = "euclidean"  # euclidean (eq. 4.3) or path: the step reward, time-out charge and shaping on the path


@dataclass
class DdpgConfig:
    """conf/rl/: DDPG's networks and hyperparameters (4.2.1)."""

    name: str = "ddpg"
    episodes: int = 250
    hidden: list[int] = field(default_factory=lambda: [256, 256])
    gamma: float = 0.99
    rho: float = 0.995  # Polyak: target <- rho * target + (1 - rho) * online
    batch_size: int = 64
    replay_size: int = 5000
    lr_critic: float = 1e-3
    lr_actor: float = 1e-4
    updates_per_step: int = 1  # minibatch updates per env step, all taken when the episode ends
    noise: DdpgNoiseConfig = field(default_factory=DdpgNoiseConfig)
    reward: RlRewardConfig = field(default_factory=RlRewardConfig)


@dataclass
class OnlineSrlConfig:
    """Algorithm 5: retrain the encoder during RL from an SRL memory filled by the RL episodes."""

    enabled: bool = False
    every: int = 50  # retrain after every N episodes
    memory: int = 30000  # SRL memory size (FIFO)
    epochs: int = 5  # epochs of each retraining, with the priors group's other settings
    init: str = "run"  # run: start from the train-srl run's encoder; random: from random weights


@dataclass
class StateConfig:
    """conf/state/: what DDPG sees as its state."""

    source: StateSource = StateSource.gt
    tag: str = "gt"  # names the run folder
    encoder_run: str = ""  # state=srl: outputs/<env>/srl/<encoder_run>/encoder.pt
    encoder_path: str = ""  # state=srl: an explicit encoder.pt (wins over encoder_run)
    online: OnlineSrlConfig = field(default_factory=OnlineSrlConfig)
    # state=srl: DDPG sees (s - mean) / std, per dimension, with the mean and std of the encoder's states on its
    # own training data (states.npz); off: phi(o) as the thesis feeds it
    standardize: bool = False
    # extras after the state, from the env: "target" (x_t, y_t), "previous_action" (v, w); []: the state alone
    append: list[str] = field(default_factory=list)


@dataclass
class TrainRlConfig:
    env: EnvConfig = MISSING
    robot: RobotConfig = MISSING
    rl: DdpgConfig = MISSING
    state: StateConfig = MISSING
    priors: PriorSetConfig = MISSING  # state=srl: which train-srl run, and online retraining
    encoder: EncoderConfig = MISSING
    seed: int = 0
    device: str = "auto"
    precision: str = "auto"  # the encoder at rollout and in online retraining: auto, fp32, bf16
    run: str = MISSING  # run folder name under outputs/<env>/rl/
    overwrite: bool = False
    resume: bool = False  # continue an interrupted run from its checkpoint
    checkpoint_every: int = 10  # episodes between checkpoints
    threads: int = 1  # torch CPU threads (0: torch's default); 1 is fastest for 2 x 256 networks
    out_root: str = "outputs"


@dataclass
class KnnConfig:
    k: int = 5  # neighbours in state space
    samples: int = 2000  # random query samples (SRL Zoo's KNN-MSE)


@dataclass
class EvaluateConfig:
    env: EnvConfig = MISSING
    robot: RobotConfig = MISSING
    priors: PriorSetConfig = MISSING
    encoder: EncoderConfig = MISSING
    state: StateConfig = MISSING
    what: str = "all"  # srl | rl | all
    seed: int = 0
    srl_run: str = MISSING  # outputs/<env>/srl/<srl_run>/
    rl_run: str = MISSING  # outputs/<env>/rl/<rl_run>/
    test_dataset: str = ""  # outputs/<env>/data/<name>.npz to test the encoder on (generalisation, E.1)
    near_wall_m: float = 0.5  # near-wall subset: closest lidar reading below this (5.20)
    last_episodes: int = 100
    knn: KnnConfig = field(default_factory=KnnConfig)
    out_root: str = "outputs"


@dataclass
class PlotConfig(EvaluateConfig):
    tsne_samples: int = 3000  # samples in the t-SNE figure


@dataclass
class CompareConfig:
    """SRL runs of one room side by side, with the RL runs on them (5.3, appendix E)."""

    env: EnvConfig = MISSING
    robot: RobotConfig = MISSING
    seed: int = 0
    runs: list[str] = MISSING  # SRL run names under outputs/<env>/srl/
    rl_runs: list[str] = field(default_factory=list)  # [] : each SRL run's train-rl run for env.target, if any
    name: str = "rq2"  # outputs/<env>/compare/<name>/
    test_dataset: str = ""  # outputs/<env>/data/<name>.npz, e.g. gathered with `srl collect policy=actor`
    near_wall_m: float = 0.5
    tsne_samples: int = 3000
    out_root: str = "outputs"


@dataclass
class SweepConfig:
    """One pipeline job: the choices of every stage, and per-stage extra keys (``collect.samples=...``)."""

    env: EnvConfig = MISSING
    robot: RobotConfig = MISSING
    priors: PriorSetConfig = MISSING
    encoder: EncoderConfig = MISSING
    rl: DdpgConfig = MISSING
    state: StateConfig = MISSING
    seed: int = 0
    dataset: str = "train"
    threads: int = 1  # torch CPU threads per job, so parallel jobs don't oversubscribe the cores
    precision: str = "auto"  # train-srl's and train-rl's precision
    out_root: str = "outputs"
    stages: list[str] = field(default_factory=lambda: ["collect", "train_srl", "train_rl", "evaluate", "plot"])
    collect: dict[str, Any] = field(default_factory=dict)
    train_srl: dict[str, Any] = field(default_factory=dict)
    train_rl: dict[str, Any] = field(default_factory=dict)
    evaluate: dict[str, Any] = field(default_factory=dict)
    plot: dict[str, Any] = field(default_factory=dict)


@dataclass
class CalibrateConfig:
    """DDPG on the ground-truth state over seeds in one room, and a verdict per seed (srl calibrate)."""

    env: EnvConfig = MISSING
    robot: RobotConfig = MISSING
    rl: DdpgConfig = MISSING
    seeds: list[int] = field(default_factory=lambda: [0, 1, 2])
    name: str = "default"  # outputs/<env>/calibrate/<name>/ (its RL runs in runs/ there)
    solved_hits: int = 90  # solved: at least this many target hits in the last 100 episodes
    threads: int = 1
    overwrite: bool = False  # replace this calibration's RL runs made with another config
    out_root: str = "outputs"


@dataclass
class ReportConfig:
    """Results over seeds from one or more sweep folders: IQM, bootstrap intervals, the thesis beside them."""

    sweeps: list[str] = field(default_factory=list)  # multirun folders (hydra.sweep.dir), each with <n>/job.json
    name: str = "report"  # outputs/report/<name>/
    out: str = ""  # the report's folder; "": <out_root>/report/<name>
    markdown: str = ""  # also write the report's markdown here (docs/results.md), figure links relative to it
    out_root: str = "outputs"
    confidence: float = 0.95  # of the bootstrap intervals
    resamples: int = 10000  # bootstrap resamples
    seed: int = 0  # of the bootstrap
    solved_hits: int = 90  # a room counts as solved with at least this many hits in the last 100 episodes
    min_seeds: int = 3  # fewer seeds than this give numbers but no verdict
    window: int = 10  # moving average of the reward curves
    allow_mixed_commits: bool = False  # report runs made at different commits (the report says so)


def register_schemas() -> None:
    """Registers the schemas with Hydra's ConfigStore so primary configs can name them as defaults."""
    cs = ConfigStore.instance()
    # Group files (env/, robot/) are checked through the typed fields of the primary schema they merge into.
    cs.store(name="collect_schema", node=CollectConfig)
    cs.store(name="train_srl_schema", node=TrainSrlConfig)
    cs.store(name="train_rl_schema", node=TrainRlConfig)
    cs.store(name="evaluate_schema", node=EvaluateConfig)
    cs.store(name="sweep_schema", node=SweepConfig)
    cs.store(name="plot_schema", node=PlotConfig)
    cs.store(name="compare_schema", node=CompareConfig)
    cs.store(name="report_schema", node=ReportConfig)
    cs.store(name="calibrate_schema", node=CalibrateConfig)


def to_object(cfg: DictConfig | Any, schema: type) -> Any:
    """Returns the config as a typed dataclass instance (merging it over ``schema`` first)."""
    merged = OmegaConf.merge(OmegaConf.structured(schema), cfg)
    return OmegaConf.to_object(merged)


def _check(ok: bool, key: str, value: Any, need: str) -> None:
    if not ok:
        raise ConfigError(f"{key}={value!r} is out of range: {need}")


def _check_xy(key: str, value: list[float]) -> None:
    numbers = all(isinstance(v, int | float) and not isinstance(v, bool) for v in value)
    _check(len(value) == 2 and numbers and all(math.isfinite(v) for v in value), key, value, "need [x, y]")


def _check_color(key: str, value: list[float]) -> None:
    _check(len(value) == 3 and all(0.0 <= c <= 1.0 for c in value), key, value, "need [r, g, b] in [0, 1]")


def validate_robot(robot: RobotConfig, prefix: str = "robot") -> None:
    """Raises ConfigError naming the first robot key outside its range."""
    for key in ("wheel_radius_m", "wheel_separation_m", "max_v_mps", "max_w_radps", "physics_dt_s",
                "wheel_max_torque_nm", "collision_distance_m"):
        value = getattr(robot, key)
        _check(value > 0, f"{prefix}.{key}", value, "must be > 0")
    lidar, cam = robot.lidar, robot.camera
    _check(lidar.num_beams >= 1, f"{prefix}.lidar.num_beams", lidar.num_beams, "must be >= 1")
    _check(0 <= lidar.min_range_m < lidar.max_range_m, f"{prefix}.lidar.min_range_m", lidar.min_range_m,
           f"must be in [0, lidar.max_range_m={lidar.max_range_m})")
    _check(lidar.noise_std_m >= 0, f"{prefix}.lidar.noise_std_m", lidar.noise_std_m, "must be >= 0")
    _check(cam.width_px >= 1, f"{prefix}.camera.width_px", cam.width_px, "must be >= 1")
    _check(cam.height_px >= 1, f"{prefix}.camera.height_px", cam.height_px, "must be >= 1")
    _check(0 < cam.hfov_deg < 180, f"{prefix}.camera.hfov_deg", cam.hfov_deg, "must be in (0, 180)")
    _check(1 <= cam.render_scale <= 8, f"{prefix}.camera.render_scale", cam.render_scale, "must be in [1, 8]")
    _check(0 < cam.near_m < cam.far_m, f"{prefix}.camera.near_m", cam.near_m, "must be in (0, camera.far_m)")


def validate_env(env: EnvConfig, robot: RobotConfig, prefix: str = "env") -> None:
    """Raises ConfigError naming the first room key outside its range or the robot's limits."""
    act = env.action
    _check(0 < act.v_max_mps <= robot.max_v_mps, f"{prefix}.action.v_max_mps", act.v_max_mps,
           f"must be in (0, robot.max_v_mps={robot.max_v_mps}]")
    _check(0 < act.w_max_radps <= robot.max_w_radps, f"{prefix}.action.w_max_radps", act.w_max_radps,
           f"must be in (0, robot.max_w_radps={robot.max_w_radps}]")
    _check(env.control_dt_s > 0, f"{prefix}.control_dt_s", env.control_dt_s, "must be > 0")
    # A step longer than the collision distance could carry the robot through a wall unseen.
    step_m = act.v_max_mps * env.control_dt_s
    _check(step_m < robot.collision_distance_m, f"{prefix}.control_dt_s", env.control_dt_s,
           f"v_max_mps * control_dt_s = {step_m:.3f} m must stay below "
           f"robot.collision_distance_m={robot.collision_distance_m}")
    _check(env.max_steps >= 1, f"{prefix}.max_steps", env.max_steps, "must be >= 1")
    _check(env.target_radius_m > 0, f"{prefix}.target_radius_m", env.target_radius_m, "must be > 0")
    _check(env.reward.terminal > 0, f"{prefix}.reward.terminal", env.reward.terminal, "must be > 0")
    _check(env.reward.a > 0, f"{prefix}.reward.a", env.reward.a, "must be > 0")
    _check(len(env.walls) >= 1, f"{prefix}.walls", len(env.walls), "need at least one wall")
    for i, wall in enumerate(env.walls):
        _check_xy(f"{prefix}.walls[{i}].start", wall.start)
        _check_xy(f"{prefix}.walls[{i}].end", wall.end)
        _check_color(f"{prefix}.walls[{i}].color", wall.color)
        _check(wall.thickness_m > 0, f"{prefix}.walls[{i}].thickness_m", wall.thickness_m, "must be > 0")
        _check(wall.height_m > 0, f"{prefix}.walls[{i}].height_m", wall.height_m, "must be > 0")
    for i, block in enumerate(env.blocks):
        _check_xy(f"{prefix}.blocks[{i}].center", block.center)
        _check(len(block.size_m) == 3 and all(s > 0 for s in block.size_m), f"{prefix}.blocks[{i}].size_m",
               block.size_m, "need [sx, sy, sz], each > 0")
        _check_color(f"{prefix}.blocks[{i}].color", block.color)
    _check_color(f"{prefix}.floor_color", env.floor_color)
    _check(len(env.targets) >= 1, f"{prefix}.targets", len(env.targets), "need at least one target")
    for i, target in enumerate(env.targets):
        _check_xy(f"{prefix}.targets[{i}]", target)
    _check(0 <= env.target < len(env.targets), f"{prefix}.target", env.target,
           f"room '{env.name}' has targets 0..{len(env.targets) - 1}")
    _check(math.isfinite(env.start.x) and math.isfinite(env.start.y), f"{prefix}.start",
           (env.start.x, env.start.y), "need finite x and y")
    _check_inside(f"{prefix}.start", (env.start.x, env.start.y), env)
    for i, target in enumerate(env.targets):
        _check_inside(f"{prefix}.targets[{i}]", (target[0], target[1]), env)
    _check_start_clearance(env, robot, prefix)


def _distance_to_segment(p: tuple[float, float], a: list[float], b: list[float]) -> float:
    """Distance in metres from point ``p`` to the segment ``a``-``b``."""
    ax, ay = a
    dx, dy = b[0] - ax, b[1] - ay
    length2 = dx * dx + dy * dy
    t = 0.0 if length2 == 0 else max(0.0, min(1.0, ((p[0] - ax) * dx + (p[1] - ay) * dy) / length2))
    return math.hypot(p[0] - ax - t * dx, p[1] - ay - t * dy)


def _distance_to_block(p: tuple[float, float], block: BlockConfig) -> float:
    """Distance in metres from ``p`` to a (yawed) block's footprint; 0 inside it."""
    c, s = math.cos(-block.yaw_rad), math.sin(-block.yaw_rad)
    x, y = p[0] - block.center[0], p[1] - block.center[1]
    local = (c * x - s * y, s * x + c * y)
    halves = (block.size_m[0] / 2, block.size_m[1] / 2)
    outside = [max(0.0, abs(v) - half) for v, half in zip(local, halves, strict=True)]
    return math.hypot(*outside)


def _ray_meets_a_wall(p: tuple[float, float], angle: float, walls: list[WallConfig]) -> bool:
    """Whether the ray from ``p`` at ``angle`` crosses any wall's centre line."""
    ux, uy = math.cos(angle), math.sin(angle)
    for wall in walls:
        (ax, ay), (bx, by) = wall.start, wall.end
        ex, ey = bx - ax, by - ay
        denominator = ux * ey - uy * ex
        if abs(denominator) < 1e-12:
            continue
        wx, wy = ax - p[0], ay - p[1]
        along_ray = (wx * ey - wy * ex) / denominator
        along_wall = (wx * uy - wy * ux) / denominator
        if along_ray > 0 and -1e-9 <= along_wall <= 1 + 1e-9:
            return True
    return False


def _check_inside(key: str, p: tuple[float, float], env: EnvConfig) -> None:
    """Refuses a point the walls do not enclose: some of 16 rays from it leave the room without a wall."""
    for k in range(16):
        angle = 2 * math.pi * k / 16
        if not _ray_meets_a_wall(p, angle, env.walls):
            raise ConfigError(f"{key}=({p[0]:g}, {p[1]:g}) is outside the walls of room '{env.name}' (a ray from "
                              f"it at {math.degrees(angle):.0f} degrees meets no wall); put it inside the room")


def _check_start_clearance(env: EnvConfig, robot: RobotConfig, prefix: str) -> None:
    """Refuses a start pose closer to a wall or solid block than the collision distance: every episode would
    end in a collision at its first step."""
    p = (env.start.x, env.start.y)
    limit = robot.collision_distance_m
    obstacles = [(f"{prefix}.walls[{i}]", _distance_to_segment(p, w.start, w.end) - w.thickness_m / 2)
                 for i, w in enumerate(env.walls)]
    obstacles += [(f"{prefix}.blocks[{i}]", _distance_to_block(p, b)) for i, b in enumerate(env.blocks) if b.collision]
    name, clearance = min(obstacles, key=lambda o: o[1])
    if clearance < limit:
        where = "inside" if clearance <= 0 else f"{clearance:.2f} m from"
        raise ConfigError(f"{prefix}.start=({p[0]:g}, {p[1]:g}) is {where} {name}, within robot.collision_distance_m="
                          f"{limit}: every episode would end in a collision at its first step; move the start")


def validate_collect(cfg: CollectConfig) -> None:
    """Raises ConfigError naming the first collect key outside its range."""
    validate_robot(cfg.robot)
    validate_env(cfg.env, cfg.robot)
    _check(cfg.samples >= 1, "samples", cfg.samples, "must be >= 1")
    _check(bool(cfg.name) and "/" not in cfg.name and not cfg.name.startswith("."), "name", cfg.name,
           "need a plain file name")
    _check(cfg.seed >= 0, "seed", cfg.seed, "must be >= 0")
    _check(cfg.noise.theta >= 0, "noise.theta", cfg.noise.theta, "must be >= 0")
    _check(cfg.noise.sigma >= 0, "noise.sigma", cfg.noise.sigma, "must be >= 0")
    _check(cfg.noise.dt > 0, "noise.dt", cfg.noise.dt, "must be > 0")
    _check(cfg.preview_frames >= 1, "preview_frames", cfg.preview_frames, "must be >= 1")
    _check(cfg.policy in ("random", "actor"), "policy", cfg.policy, "use random or actor")
    _check(cfg.policy == "random" or bool(cfg.actor_run), "actor_run", cfg.actor_run,
           "policy=actor needs actor_run=<an RL run under outputs/<env>/rl/>")


def validate_encoder(e: EncoderConfig, env: EnvConfig) -> None:
    """Raises ConfigError naming the first encoder key (or the room's sequence length) outside its range."""
    from srlcli.srl.encoders import ARCHITECTURES, CONTEXTS

    if e.arch not in ARCHITECTURES:
        raise ConfigError(f"encoder.arch={e.arch!r} is unknown; known: {', '.join(ARCHITECTURES)}")
    _check(e.state_dim >= 1, "encoder.state_dim", e.state_dim, "must be >= 1")
    for key in ("camera_channels", "lidar_channels", "hidden"):
        _check(all(c >= 1 for c in getattr(e, key)), f"encoder.{key}", list(getattr(e, key)), "each must be >= 1")
    _check(e.output_noise_std >= 0, "encoder.output_noise_std", e.output_noise_std, "must be >= 0")
    if env.sequence_length is not None:
        _check(env.sequence_length >= 1, "env.sequence_length", env.sequence_length, "must be >= 1")
    if e.arch != "recurrent":
        return
    _check(e.base in ("late_fusion", "early_fusion"), "encoder.base", e.base, "use late_fusion or early_fusion")
    for key in ("lstm_hidden", "lstm_layers"):
        _check(getattr(e, key) is not None and getattr(e, key) >= 1, f"encoder.{key}", getattr(e, key),
               "must be >= 1")
    _check(e.dropout is not None and 0 <= e.dropout < 1, "encoder.dropout", e.dropout, "must be in [0, 1)")
    _check(e.context is None or e.context in CONTEXTS, "encoder.context", e.context,
           "use episode (carry the hidden state through the episode) or window (the last L observations)")
    if e.sequence_length is not None:
        _check(e.sequence_length >= 1, "encoder.sequence_length", e.sequence_length,
               "must be >= 1 (or null: the room's env.sequence_length)")


def validate_train_srl(cfg: TrainSrlConfig) -> None:
    """Raises ConfigError naming the first train-srl key outside its range or an unknown prior."""
    from srlcli.srl.priors import PRIORS

    validate_robot(cfg.robot)
    validate_env(cfg.env, cfg.robot)
    p, e = cfg.priors, cfg.encoder
    _check(len(p.weights) >= 1, "priors.weights", dict(p.weights), "need at least one prior")
    for prior, weight in p.weights.items():
        if prior not in PRIORS:
            raise ConfigError(f"priors.weights.{prior}: unknown prior '{prior}'; known priors: {', '.join(PRIORS)}")
        _check(weight >= 0, f"priors.weights.{prior}", weight, "must be >= 0")
    for key in ("eps", "kappa", "mu", "alpha", "beta", "l2_weight"):
        _check(getattr(p, key) >= 0, f"priors.{key}", getattr(p, key), "must be >= 0")
    _check(p.lr > 0, "priors.lr", p.lr, "must be > 0")
    _check(p.batch_size >= 2, "priors.batch_size", p.batch_size, "must be >= 2")
    _check(p.epochs >= 1, "priors.epochs", p.epochs, "must be >= 1")
    _check(p.split_size >= 1, "priors.split_size", p.split_size, "must be >= 1")
    from srlcli.srl.pairing import REWARD_VARIATIONS

    _check(p.reward_variation in REWARD_VARIATIONS, "priors.reward_variation", p.reward_variation,
           "must be next (r_{t+2} - r_{t+1}, algorithm 4) or eq3_5 (r_{t+1} - r_t, eq. 3.5)")
    validate_encoder(e, cfg.env)
    _check(cfg.seed >= 0, "seed", cfg.seed, "must be >= 0")
    _check(cfg.max_samples >= 0, "max_samples", cfg.max_samples, "must be >= 0 (0: all)")
    _check(bool(cfg.run) and "/" not in cfg.run and not cfg.run.startswith("."), "run", cfg.run,
           "need a plain folder name")
    _check(cfg.device == "auto" or cfg.device == "cpu" or cfg.device.startswith("cuda"), "device", cfg.device,
           "use auto, cpu or cuda[:N]")
    _check_precision(cfg.precision)


def _check_precision(precision: str) -> None:
    _check(precision in ("auto", "fp32", "bf16"), "precision", precision,
           "use auto (bf16 where the hardware computes it natively), fp32 or bf16")


def _check_run_name(run: str) -> None:
    _check(bool(run) and "/" not in run and not run.startswith("."), "run", run, "need a plain folder name")


def _check_device(device: str) -> None:
    _check(device in ("auto", "cpu") or device.startswith("cuda"), "device", device, "use auto, cpu or cuda[:N]")


def validate_train_rl(cfg: TrainRlConfig) -> None:
    """Raises ConfigError naming the first train-rl key outside its range."""
    validate_robot(cfg.robot)
    validate_env(cfg.env, cfg.robot)
    validate_encoder(cfg.encoder, cfg.env)
    rl, noise, online = cfg.rl, cfg.rl.noise, cfg.state.online
    for key in ("episodes", "batch_size", "replay_size", "updates_per_step"):
        _check(getattr(rl, key) >= 1, f"rl.{key}", getattr(rl, key), "must be >= 1")
    _check(len(rl.hidden) >= 1 and all(h >= 1 for h in rl.hidden), "rl.hidden", list(rl.hidden),
           "need at least one layer, each >= 1")
    _check(0 <= rl.gamma <= 1, "rl.gamma", rl.gamma, "must be in [0, 1]")
    _check(0 <= rl.rho < 1, "rl.rho", rl.rho, "must be in [0, 1)")
    _check(rl.lr_critic > 0, "rl.lr_critic", rl.lr_critic, "must be > 0")
    _check(rl.lr_actor > 0, "rl.lr_actor", rl.lr_actor, "must be > 0")
    _check(noise.theta >= 0, "rl.noise.theta", noise.theta, "must be >= 0")
    _check(noise.dt > 0, "rl.noise.dt", noise.dt, "must be > 0")
    _check(0 <= noise.sigma_min, "rl.noise.sigma_min", noise.sigma_min, "must be >= 0")
    _check(noise.sigma_max >= noise.sigma_min, "rl.noise.sigma_max", noise.sigma_max,
           f"must be >= rl.noise.sigma_min={noise.sigma_min}")
    _check(noise.decay_episodes >= 1, "rl.noise.decay_episodes", noise.decay_episodes, "must be >= 1")
    _check(rl.reward.collision in ("thesis", "timeout"), "rl.reward.collision", rl.reward.collision,
           "must be thesis (-r_t, eq. 4.3) or timeout (at least what a time-out from there collects)")
    _check(rl.reward.shaping >= 0, "rl.reward.shaping", rl.reward.shaping, "must be >= 0 (0: no shaping)")
    _check(rl.reward.distance in ("euclidean", "path"), "rl.reward.distance", rl.reward.distance,
           "must be euclidean (the straight line to the target) or path (the shortest way around walls)")
    from srlcli.rl.state import APPENDABLE

    for extra in cfg.state.append:
        _check(extra in APPENDABLE, "state.append", list(cfg.state.append), f"each one of {', '.join(APPENDABLE)}")
    _check(len(set(cfg.state.append)) == len(cfg.state.append), "state.append", list(cfg.state.append), "each once")
    _check(not (cfg.state.source == StateSource.gt and "target" in cfg.state.append), "state.append",
           list(cfg.state.append), "the ground-truth state already holds the target")
    if cfg.state.standardize:
        _check(cfg.state.source == StateSource.srl, "state.standardize", True, "needs state=srl (an encoder)")
        _check(not online.enabled, "state.standardize", True,
               "not with online retraining (the training states' statistics go stale); use state=srl")
    if online.enabled:
        _check(cfg.state.source == StateSource.srl, "state.online.enabled", True, "needs state=srl (an encoder)")
        _check(online.every >= 1, "state.online.every", online.every, "must be >= 1")
        _check(online.memory >= 2, "state.online.memory", online.memory, "must be >= 2")
        _check(online.epochs >= 1, "state.online.epochs", online.epochs, "must be >= 1")
        _check(online.init in ("run", "random"), "state.online.init", online.init, "use run or random")
    _check(cfg.seed >= 0, "seed", cfg.seed, "must be >= 0")
    _check(cfg.checkpoint_every >= 1, "checkpoint_every", cfg.checkpoint_every, "must be >= 1")
    _check(cfg.threads >= 0, "threads", cfg.threads, "must be >= 0 (0: torch's default)")
    _check_run_name(cfg.run)
    _check_device(cfg.device)
    _check_precision(cfg.precision)


def validate_evaluate(cfg: EvaluateConfig) -> None:
    """Raises ConfigError naming the first evaluate key outside its range."""
    _check(cfg.what in ("srl", "rl", "all"), "what", cfg.what, "use srl, rl or all")
    _check(cfg.knn.k >= 1, "knn.k", cfg.knn.k, "must be >= 1")
    _check(cfg.knn.samples >= 1, "knn.samples", cfg.knn.samples, "must be >= 1")
    _check(cfg.near_wall_m > 0, "near_wall_m", cfg.near_wall_m, "must be > 0")
    _check(cfg.last_episodes >= 1, "last_episodes", cfg.last_episodes, "must be >= 1")
    for key in ("srl_run", "rl_run"):
        value = getattr(cfg, key)
        _check(bool(value) and "/" not in value and not value.startswith("."), key, value, "need a plain folder name")


SWEEP_STAGES = ("collect", "train_srl", "train_rl", "evaluate", "plot")


def validate_sweep(cfg: SweepConfig) -> None:
    """Raises ConfigError naming the first sweep key outside its range (each stage checks its own keys)."""
    for stage in cfg.stages:
        _check(stage in SWEEP_STAGES, "stages", list(cfg.stages), f"each must be one of {', '.join(SWEEP_STAGES)}")
    _check(len(cfg.stages) >= 1, "stages", list(cfg.stages), "need at least one stage")
    _check(cfg.threads >= 0, "threads", cfg.threads, "must be >= 0 (0: torch's default)")
    _check(cfg.seed >= 0, "seed", cfg.seed, "must be >= 0")
    _check_precision(cfg.precision)


def validate_plot(cfg: PlotConfig) -> None:
    """Raises ConfigError naming the first plot key outside its range."""
    validate_evaluate(cfg)
    _check(cfg.tsne_samples >= 10, "tsne_samples", cfg.tsne_samples, "must be >= 10")


def validate_compare(cfg: CompareConfig) -> None:
    """Raises ConfigError naming the first compare key outside its range."""
    _check(len(cfg.runs) >= 1, "runs", list(cfg.runs), "name at least one SRL run")
    _check(len(set(cfg.runs)) == len(cfg.runs), "runs", list(cfg.runs), "each run once")
    for run in cfg.runs:
        _check_run_name(run)
    _check(not cfg.rl_runs or len(cfg.rl_runs) == len(cfg.runs), "rl_runs", list(cfg.rl_runs),
           f"name one RL run per SRL run ({len(cfg.runs)}), or none")
    _check_run_name(cfg.name)
    _check(0 <= cfg.env.target < len(cfg.env.targets), "env.target", cfg.env.target,
           f"room '{cfg.env.name}' has targets 0..{len(cfg.env.targets) - 1}")
    _check(cfg.near_wall_m > 0, "near_wall_m", cfg.near_wall_m, "must be > 0")
    _check(cfg.tsne_samples >= 10, "tsne_samples", cfg.tsne_samples, "must be >= 10")


def validate_report(cfg: ReportConfig) -> None:
    """Raises ConfigError naming the first report key outside its range."""
    _check(len(cfg.sweeps) >= 1, "sweeps", list(cfg.sweeps),
           "name at least one sweep folder, e.g. sweeps=[outputs/multirun/sweep]")
    _check(len(set(cfg.sweeps)) == len(cfg.sweeps), "sweeps", list(cfg.sweeps), "each folder once")
    _check_run_name(cfg.name)
    _check(0.5 <= cfg.confidence < 1, "confidence", cfg.confidence, "must be in [0.5, 1)")
    _check(cfg.resamples >= 100, "resamples", cfg.resamples, "must be >= 100")
    _check(0 <= cfg.solved_hits <= 100, "solved_hits", cfg.solved_hits, "must be in 0..100")
    _check(cfg.min_seeds >= 1, "min_seeds", cfg.min_seeds, "must be >= 1")
    _check(cfg.window >= 1, "window", cfg.window, "must be >= 1")
    _check(not cfg.markdown or cfg.markdown.endswith(".md"), "markdown", cfg.markdown, "must end in .md, or be empty")


def validate_calibrate(cfg: CalibrateConfig) -> None:
    """Raises ConfigError naming the first calibrate key outside its range (train-rl checks the rest)."""
    _check(len(cfg.seeds) >= 1, "seeds", list(cfg.seeds), "name at least one seed, e.g. seeds=[0,1,2]")
    _check(len(set(cfg.seeds)) == len(cfg.seeds) and all(x >= 0 for x in cfg.seeds), "seeds", list(cfg.seeds),
           "distinct seeds >= 0")
    _check_run_name(cfg.name)
    _check(0 <= cfg.solved_hits <= 100, "solved_hits", cfg.solved_hits, "must be in 0..100")
    _check(cfg.threads >= 0, "threads", cfg.threads, "must be >= 0")
