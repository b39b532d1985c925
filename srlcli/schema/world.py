"""The robot (conf/robot/) and the room (conf/env/): their schemas and checks, the room's geometry included."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import Enum
from typing import Any

from omegaconf import MISSING

from srlcli.errors import ConfigError
from srlcli.schema.checks import check


class DriveMode(str, Enum):
    kinematic = "kinematic"
    wheels = "wheels"


# An env step's outcome, stored as its index in datasets and named in info["outcome"], episodes.csv and metrics.
# "wrong_target": another of the room's targets reached, in a room whose wrong targets end the episode.
OUTCOMES = ("running", "collision", "target", "timeout", "wrong_target")


@dataclass
class LidarConfig:
    num_beams: int = MISSING
    min_range_m: float = MISSING
    max_range_m: float = MISSING
    noise_std_m: float = MISSING


@dataclass
class CameraConfig:
    width_px: int = MISSING
    height_px: int = MISSING
    hfov_deg: float = MISSING
    # Rendered at render_scale x the observation size, then area-averaged down (anti-aliasing).
    render_scale: int = MISSING
    near_m: float = MISSING
    far_m: float = MISSING


@dataclass
class RobotConfig:
    name: str = MISSING
    urdf: str = MISSING
    wheel_radius_m: float = MISSING
    wheel_separation_m: float = MISSING
    max_v_mps: float = MISSING
    max_w_radps: float = MISSING
    drive: DriveMode = MISSING
    physics_dt_s: float = MISSING
    wheel_max_torque_nm: float = MISSING
    collision_distance_m: float = MISSING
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
class CueConfig:
    """A panel seen by the camera alone (no collision shape, so the lidar does not see it) whose colour names the
    episode's active target: ``colors[i]`` while target i is active. With ``visible_steps`` n it shows that
    colour in an episode's first n observations only (the reset's and the first n - 1 steps'), then
    ``hidden_color``: after that no observation tells the targets apart, wherever the robot is."""

    center: list[float] = MISSING
    size_m: list[float] = MISSING
    colors: list[Any] = MISSING  # [r, g, b] per target, in the order of env.targets (Any: [1, 0, 0] is taken)
    yaw_rad: float = 0.0
    visible_steps: int | None = None  # unset: always shown
    hidden_color: list[float] | None = None  # [r, g, b] after visible_steps (the colour of the wall behind it)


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
class GymTaskConfig:
    """A Gymnasium task seen from its rendered frames (thesis 5.4.3): ``env.gym`` in conf/env/pendulum.yaml and
    conf/env/lunar_lander.yaml. The frames are rendered headless (``rgb_array``) and area-resized to
    ``image_hw``; the task's own observation vector is the ground truth, kept for evaluation only (or for
    DDPG's ground-truth baseline)."""

    id: str = MISSING  # a Gymnasium id: Pendulum-v1, LunarLanderContinuous-v3
    image_hw: list[int] = field(default_factory=lambda: [100, 100])  # the camera observation (H, W)
    ground_truth: list[str] = MISSING  # names of the task's observation vector's entries, in order
    # what a terminated episode's last reward says: at least target_reward is the goal reached (the lander at
    # rest, +100), anything else a failure (a crash, -100); null: the task has no goal (the pendulum)
    target_reward: float | None = None
    samples: int = 30000  # what srl collect stores by default for this task (the thesis's count)
    # Gymnasium draws the pendulum's last torque as an arrow round the pivot, so its frame shows the agent's
    # own previous action beside the pole; false renders the pole alone (the pendulum only)
    draw_action: bool = True


@dataclass
class EnvConfig:
    name: str = MISSING
    description: str = ""
    # set for a Gymnasium pixel task instead of a room: then the room keys below (walls, targets, start,
    # reward, action, target_radius_m) are unused and max_steps is the task's episode length
    gym: GymTaskConfig | None = None
    walls: list[WallConfig] = MISSING
    blocks: list[BlockConfig] = field(default_factory=list)
    shading: bool = True
    floor_color: list[float] = field(default_factory=lambda: [0.55, 0.55, 0.55])
    start: PoseConfig = field(default_factory=PoseConfig)
    targets: list[list[Any]] = MISSING  # [x, y] each; Any so that env.targets=[[1,1]] is taken (checked below)
    target: int = 0
    # "episode": each episode's active target is drawn uniformly from ``targets`` with the env's seeded RNG
    # (``target`` then unused); unset (None): every episode drives to targets[target]. Unset keys are left out
    # of artefact identities, as ``cues`` below.
    target_draw: str | None = None
    cues: list[CueConfig] | None = None
    wrong_target_ends: bool | None = None  # true: reaching a target that is not the active one ends the episode
    target_radius_m: float = 0.25
    reward: RewardConfig = field(default_factory=RewardConfig)
    action: ActionLimits = field(default_factory=ActionLimits)
    max_steps: int = 150
    control_dt_s: float = 1.0
    # Training length L of a recurrent encoder in this room (4.2.3); unset: 8. Unset keys (None) are left
    # out of artefact identities, so rooms without one keep the identity they had.
    sequence_length: int | None = None


def wall_extent(env: EnvConfig) -> tuple[tuple[float, float], tuple[float, float]]:
    """((x_min, x_max), (y_min, y_max)) of a room's walls' centre lines."""
    xs = [c for w in env.walls for c in (w.start[0], w.end[0])]
    ys = [c for w in env.walls for c in (w.start[1], w.end[1])]
    return (min(xs), max(xs)), (min(ys), max(ys))


def ground_truth_names(env: EnvConfig) -> tuple[str, ...]:
    """The names of the ground truth a dataset stores as "pose": (x, y, theta) in a room, a gym task's own."""
    return tuple(env.gym.ground_truth) if env.gym is not None else ("x", "y", "theta")


def observed_shapes(env: EnvConfig, robot: RobotConfig) -> tuple[list[int], int | None]:
    """What an encoder sees in this env: the camera's [H, W, 3] and the lidar's beams (None: a gym task has
    the camera alone)."""
    if env.gym is not None:
        return [*env.gym.image_hw, 3], None
    return [robot.camera.height_px, robot.camera.width_px, 3], robot.lidar.num_beams


def _check_xy(key: str, value: list[float]) -> None:
    numbers = all(isinstance(v, int | float) and not isinstance(v, bool) for v in value)
    check(len(value) == 2 and numbers and all(math.isfinite(v) for v in value), key, value, "need [x, y]")


def _check_color(key: str, value: list[float]) -> None:
    numbers = not isinstance(value, str) and all(isinstance(c, int | float) and not isinstance(c, bool)
                                                 for c in value)
    check(numbers and len(value) == 3 and all(0.0 <= c <= 1.0 for c in value), key, value,
          "need [r, g, b] in [0, 1]")


def validate_robot(robot: RobotConfig, prefix: str = "robot") -> None:
    """Raises ConfigError naming the first robot key outside its range."""
    for key in ("wheel_radius_m", "wheel_separation_m", "max_v_mps", "max_w_radps", "physics_dt_s",
                "wheel_max_torque_nm", "collision_distance_m"):
        value = getattr(robot, key)
        check(value > 0, f"{prefix}.{key}", value, "must be > 0")
    lidar, cam = robot.lidar, robot.camera
    check(lidar.num_beams >= 1, f"{prefix}.lidar.num_beams", lidar.num_beams, "must be >= 1")
    check(0 <= lidar.min_range_m < lidar.max_range_m, f"{prefix}.lidar.min_range_m", lidar.min_range_m,
          f"must be in [0, lidar.max_range_m={lidar.max_range_m})")
    check(lidar.noise_std_m >= 0, f"{prefix}.lidar.noise_std_m", lidar.noise_std_m, "must be >= 0")
    check(cam.width_px >= 1, f"{prefix}.camera.width_px", cam.width_px, "must be >= 1")
    check(cam.height_px >= 1, f"{prefix}.camera.height_px", cam.height_px, "must be >= 1")
    check(0 < cam.hfov_deg < 180, f"{prefix}.camera.hfov_deg", cam.hfov_deg, "must be in (0, 180)")
    check(1 <= cam.render_scale <= 8, f"{prefix}.camera.render_scale", cam.render_scale, "must be in [1, 8]")
    check(0 < cam.near_m < cam.far_m, f"{prefix}.camera.near_m", cam.near_m, "must be in (0, camera.far_m)")


def validate_env(env: EnvConfig, robot: RobotConfig, prefix: str = "env") -> None:
    """Raises ConfigError naming the first room key outside its range or the robot's limits (a gym task's keys,
    for ``env.gym``)."""
    if env.gym is not None:
        _validate_gym_task(env, prefix)
        return
    act = env.action
    check(0 < act.v_max_mps <= robot.max_v_mps, f"{prefix}.action.v_max_mps", act.v_max_mps,
          f"must be in (0, robot.max_v_mps={robot.max_v_mps}]")
    check(0 < act.w_max_radps <= robot.max_w_radps, f"{prefix}.action.w_max_radps", act.w_max_radps,
          f"must be in (0, robot.max_w_radps={robot.max_w_radps}]")
    check(env.control_dt_s > 0, f"{prefix}.control_dt_s", env.control_dt_s, "must be > 0")
    # A step longer than the collision distance could carry the robot through a wall unseen.
    step_m = act.v_max_mps * env.control_dt_s
    check(step_m < robot.collision_distance_m, f"{prefix}.control_dt_s", env.control_dt_s,
          f"v_max_mps * control_dt_s = {step_m:.3f} m must stay below "
          f"robot.collision_distance_m={robot.collision_distance_m}")
    check(env.max_steps >= 1, f"{prefix}.max_steps", env.max_steps, "must be >= 1")
    check(env.target_radius_m > 0, f"{prefix}.target_radius_m", env.target_radius_m, "must be > 0")
    check(env.reward.terminal > 0, f"{prefix}.reward.terminal", env.reward.terminal, "must be > 0")
    check(env.reward.a > 0, f"{prefix}.reward.a", env.reward.a, "must be > 0")
    check(len(env.walls) >= 1, f"{prefix}.walls", len(env.walls), "need at least one wall")
    for i, wall in enumerate(env.walls):
        _check_xy(f"{prefix}.walls[{i}].start", wall.start)
        _check_xy(f"{prefix}.walls[{i}].end", wall.end)
        _check_color(f"{prefix}.walls[{i}].color", wall.color)
        check(wall.thickness_m > 0, f"{prefix}.walls[{i}].thickness_m", wall.thickness_m, "must be > 0")
        check(wall.height_m > 0, f"{prefix}.walls[{i}].height_m", wall.height_m, "must be > 0")
    for i, block in enumerate(env.blocks):
        _check_xy(f"{prefix}.blocks[{i}].center", block.center)
        check(len(block.size_m) == 3 and all(s > 0 for s in block.size_m), f"{prefix}.blocks[{i}].size_m",
              block.size_m, "need [sx, sy, sz], each > 0")
        _check_color(f"{prefix}.blocks[{i}].color", block.color)
    for i, cue in enumerate(env.cues or []):
        _check_xy(f"{prefix}.cues[{i}].center", cue.center)
        check(len(cue.size_m) == 3 and all(s > 0 for s in cue.size_m), f"{prefix}.cues[{i}].size_m", cue.size_m,
              "need [sx, sy, sz], each > 0")
        check(len(cue.colors) == len(env.targets), f"{prefix}.cues[{i}].colors", len(cue.colors),
              f"need one [r, g, b] per target ({len(env.targets)})")
        for j, color in enumerate(cue.colors):
            _check_color(f"{prefix}.cues[{i}].colors[{j}]", color)
        if cue.visible_steps is not None:
            check(cue.visible_steps >= 1, f"{prefix}.cues[{i}].visible_steps", cue.visible_steps, "must be >= 1")
            check(cue.hidden_color is not None, f"{prefix}.cues[{i}].hidden_color", None,
                  "a cue shown for visible_steps needs the [r, g, b] it shows afterwards")
            _check_color(f"{prefix}.cues[{i}].hidden_color", cue.hidden_color)
    check(env.target_draw in (None, "episode"), f"{prefix}.target_draw", env.target_draw,
          "choose episode (a target drawn per episode) or leave it unset (always env.target)")
    if env.wrong_target_ends:
        check(len(env.targets) >= 2, f"{prefix}.targets", len(env.targets),
              "wrong_target_ends needs at least two targets: the active one and another to end at")
    if env.target_draw == "episode":
        check(len(env.targets) >= 2, f"{prefix}.targets", len(env.targets),
              "target_draw=episode needs at least two targets to draw from")
    _check_color(f"{prefix}.floor_color", env.floor_color)
    check(len(env.targets) >= 1, f"{prefix}.targets", len(env.targets), "need at least one target")
    for i, target in enumerate(env.targets):
        _check_xy(f"{prefix}.targets[{i}]", target)
    check(0 <= env.target < len(env.targets), f"{prefix}.target", env.target,
          f"room '{env.name}' has targets 0..{len(env.targets) - 1}")
    check(math.isfinite(env.start.x) and math.isfinite(env.start.y), f"{prefix}.start",
          (env.start.x, env.start.y), "need finite x and y")
    _check_inside(f"{prefix}.start", (env.start.x, env.start.y), env)
    for i, target in enumerate(env.targets):
        _check_inside(f"{prefix}.targets[{i}]", (target[0], target[1]), env)
    _check_start_clearance(env, robot, prefix)
    _check_targets_reachable(env, robot, prefix)


def _validate_gym_task(env: EnvConfig, prefix: str) -> None:
    task = env.gym
    check(isinstance(task.id, str) and bool(task.id), f"{prefix}.gym.id", task.id, "need a Gymnasium id")
    check(len(task.image_hw) == 2 and all(isinstance(v, int) and v >= 8 for v in task.image_hw),
          f"{prefix}.gym.image_hw", list(task.image_hw), "need [height, width], each >= 8 pixels")
    check(len(task.ground_truth) >= 1 and len(set(task.ground_truth)) == len(task.ground_truth),
          f"{prefix}.gym.ground_truth", list(task.ground_truth), "need distinct names, one per observation entry")
    check(env.max_steps >= 1, f"{prefix}.max_steps", env.max_steps, "must be >= 1")
    check(env.target == 0, f"{prefix}.target", env.target, f"task '{env.name}' has no targets to choose from")
    check(task.draw_action or task.id.startswith("Pendulum-"), f"{prefix}.gym.draw_action", task.draw_action,
          f"only the pendulum's arrow can be left out; {task.id} draws its frame as it is: use true")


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


def _nearest_obstacle(p: tuple[float, float], env: EnvConfig, prefix: str) -> tuple[str, float]:
    """The wall or solid block nearest to ``p`` and the distance in metres to its surface (<= 0 inside it)."""
    obstacles = [(f"{prefix}.walls[{i}]", _distance_to_segment(p, w.start, w.end) - w.thickness_m / 2)
                 for i, w in enumerate(env.walls)]
    obstacles += [(f"{prefix}.blocks[{i}]", _distance_to_block(p, b)) for i, b in enumerate(env.blocks) if b.collision]
    return min(obstacles, key=lambda o: o[1])


def _check_start_clearance(env: EnvConfig, robot: RobotConfig, prefix: str) -> None:
    """Refuses a start pose closer to a wall or solid block than the collision distance: every episode would
    end in a collision at its first step."""
    p = (env.start.x, env.start.y)
    limit = robot.collision_distance_m
    name, clearance = _nearest_obstacle(p, env, prefix)
    if clearance < limit:
        where = "inside" if clearance <= 0 else f"{clearance:.2f} m from"
        raise ConfigError(f"{prefix}.start=({p[0]:g}, {p[1]:g}) is {where} {name}, within robot.collision_distance_m="
                          f"{limit}: every episode would end in a collision at its first step; move the start")


def _check_targets_reachable(env: EnvConfig, robot: RobotConfig, prefix: str) -> None:
    """Refuses a target the robot cannot reach: its centre stays robot.collision_distance_m from every wall and
    block, so a target nearer to one than that less env.target_radius_m is never hit."""
    for i, target in enumerate(env.targets):
        p = (float(target[0]), float(target[1]))
        name, clearance = _nearest_obstacle(p, env, prefix)
        if clearance + env.target_radius_m < robot.collision_distance_m:
            where = "inside" if clearance <= 0 else f"{clearance:.2f} m from"
            raise ConfigError(f"{prefix}.targets[{i}]=({p[0]:g}, {p[1]:g}) is {where} {name}: the robot's centre "
                              f"stays {robot.collision_distance_m} m from it (robot.collision_distance_m), so within "
                              f"target_radius_m={env.target_radius_m} of the target it is never; move the target")
