"""NavigationEnv step throughput against a bare pybullet floor, in the same run.

Measured, each ``--repeats`` times (best kept), interleaved so that machine noise hits all alike:

* floor:     the same room built by ``srlcli.sim.world.World`` (identical bodies), and per step exactly one
             ``getCameraImage`` (TinyRenderer, the env's render size, projection, light and flags) plus one
             ``rayTestBatch`` of the lidar's beams, at poses the kinematic env run visits. Nothing else: view
             matrices and ray end points are precomputed, no image conversion, no downsampling.
* kinematic: ``NavigationEnv.step`` in kinematic drive mode (camera + lidar + reward), seeded random actions,
             ``env.reset()`` on episode end (resets are not timed).
* wheels:    the same with the robot override ``drive=wheels`` (physics sub-steps every control period).

Run: ``.venv/bin/python bench/bench_env.py [--env small_square] [--steps 1500]``. Always exits 0 unless
something raises; the bar on kinematic/floor is informative (PASS / MISS).
"""

from __future__ import annotations

import argparse
import cProfile
import io
import math
import pstats
import statistics
import time
from dataclasses import dataclass, field

import srlcli.sim  # noqa: F401  (first: it imports pybullet with its build-time banner silenced)

# isort: split
import numpy as np
import pybullet
from rich.console import Console
from rich.table import Table

from srlcli.config import load_robot, load_room
from srlcli.schema import EnvConfig, RobotConfig, validate_env, validate_robot
from srlcli.sim.env import NavigationEnv
from srlcli.sim.sensors import ROOM_GROUP, area_downsample
from srlcli.sim.world import Pose, World

BAR = 0.7  # kinematic env steps/s must be at least this fraction of the bare floor's


@dataclass
class Result:
    name: str
    steps: int
    times_s: list[float] = field(default_factory=list)
    resets: int = 0

    @property
    def best_s(self) -> float:
        return min(self.times_s)

    @property
    def median_s(self) -> float:
        return statistics.median(self.times_s)

    @property
    def rate(self) -> float:
        """Steps per second of the best repeat."""
        return self.steps / self.best_s


# -- the bare floor -------------------------------------------------------------------------------------
class Floor:
    """A room built by World, rendered and ray-cast at fixed poses with bare pybullet calls only."""

    def __init__(self, room: EnvConfig, robot: RobotConfig, poses: list[Pose]):
        self.world = World(room, robot)
        w = self.world
        # Park the robot beyond the far plane: its own camera never sees it (checked in scene_check), so the
        # rendered scene is the env's, and the floor needs no per-step robot motion.
        w.bullet.resetBasePositionAndOrientation(w.robot, [0.0, 0.0, -1000.0], [0.0, 0.0, 0.0, 1.0])
        cam = w.camera
        s = robot.camera.render_scale
        self.width, self.height = robot.camera.width_px * s, robot.camera.height_px * s
        # The env camera's own projection matrix and light: the floor renders with exactly its settings.
        self.projection = cam._projection
        self.light = dict(cam._light)
        self.client = w.client
        self.max_range = robot.lidar.max_range_m
        angles0 = w.lidar.beam_angles
        self.views, self.starts, self.ends = [], [], []
        for pose in poses:
            w.pose = pose
            cx, cy, cz = w._mount_pose(w.camera_mount)
            look = (cx + math.cos(pose.theta), cy + math.sin(pose.theta), cz)
            self.views.append(pybullet.computeViewMatrix((cx, cy, cz), look, (0.0, 0.0, 1.0),
                                                         physicsClientId=self.client))
            lx, ly, lz = w._mount_pose(w.lidar_mount)
            angles = pose.theta + angles0
            self.starts.append([[lx, ly, lz]] * len(angles))
            self.ends.append([[lx + self.max_range * math.cos(a), ly + self.max_range * math.sin(a), lz]
                              for a in angles])

    def run(self, lo: int, hi: int) -> float:
        """Renders and ray-casts poses lo..hi-1; returns the elapsed seconds."""
        get_image, ray_batch = pybullet.getCameraImage, pybullet.rayTestBatch
        width, height, proj, light, client = self.width, self.height, self.projection, self.light, self.client
        renderer, flags = pybullet.ER_TINY_RENDERER, pybullet.ER_NO_SEGMENTATION_MASK
        views, starts, ends = self.views, self.starts, self.ends
        t0 = time.perf_counter()
        for i in range(lo, hi):
            get_image(width, height, views[i], proj, shadow=0, renderer=renderer, flags=flags,
                      physicsClientId=client, **light)
            ray_batch(starts[i], ends[i], collisionFilterMask=ROOM_GROUP, physicsClientId=client)
        return time.perf_counter() - t0

    def observe(self, i: int, scale: int) -> tuple[np.ndarray, np.ndarray]:
        """The camera image and lidar ranges at pose i, the env's way (for the scene check only)."""
        _, _, rgba, _, _ = pybullet.getCameraImage(
            self.width, self.height, self.views[i], self.projection, shadow=0,
            renderer=pybullet.ER_TINY_RENDERER, flags=pybullet.ER_NO_SEGMENTATION_MASK,
            physicsClientId=self.client, **self.light)
        rgb = np.asarray(rgba, dtype=np.uint8).reshape(self.height, self.width, 4)[:, :, :3]
        hits = pybullet.rayTestBatch(self.starts[i], self.ends[i], collisionFilterMask=ROOM_GROUP,
                                     physicsClientId=self.client)
        ranges = np.array([h[2] for h in hits]) * self.max_range
        return area_downsample(rgb, scale), ranges

    def close(self) -> None:
        self.world.close()


# -- the env --------------------------------------------------------------------------------------------
def env_run(env: NavigationEnv, actions: np.ndarray, seed: int, warmup: int) -> tuple[float, int]:
    """Runs env.step over actions (the first ``warmup`` untimed); returns (timed seconds, resets)."""
    env.reset(seed=seed)
    resets = 0
    elapsed = 0.0
    clock = time.perf_counter
    for k, action in enumerate(actions):
        t0 = clock()
        _, _, terminated, truncated, _ = env.step(action)
        t1 = clock()
        if k >= warmup:
            elapsed += t1 - t0
        if terminated or truncated:
            env.reset()
            resets += k >= warmup
    return elapsed, resets


def record(env: NavigationEnv, actions: np.ndarray, seed: int, keep: int):
    """Returns the poses after every step, and the first ``keep`` observations, of a kinematic run."""
    env.reset(seed=seed)
    poses, obs_kept = [], []
    for action in actions:
        obs, _, terminated, truncated, _ = env.step(action)
        p = env.world.pose
        poses.append(Pose(p.x, p.y, p.theta))
        if len(obs_kept) < keep:
            obs_kept.append((obs["camera"].copy(), obs["lidar"].copy()))
        if terminated or truncated:
            env.reset()
    return poses, obs_kept


def scene_check(floor: Floor, obs_kept, scale: int) -> tuple[int, int]:
    """Counts the kept env observations that the floor reproduces (camera exactly, lidar within 1e-4 m)."""
    same = 0
    for i, (camera, lidar) in enumerate(obs_kept):
        image, ranges = floor.observe(i, scale)
        lo, hi = floor.world.robot_cfg.lidar.min_range_m, floor.max_range
        same += bool(np.array_equal(image, camera) and np.allclose(np.clip(ranges, lo, hi), lidar, atol=1e-4))
    return same, len(obs_kept)


def profile_env(env: NavigationEnv, actions: np.ndarray, seed: int, top: int) -> str:
    """cProfile of env.step over actions; returns the top functions by internal time."""
    env.reset(seed=seed)
    prof = cProfile.Profile()
    prof.enable()
    for action in actions:
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            env.reset()
    prof.disable()
    buf = io.StringIO()
    pstats.Stats(prof, stream=buf).sort_stats("tottime").print_stats(top)
    return buf.getvalue()


# -- main -----------------------------------------------------------------------------------------------
def parse_args(argv=None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--env", default="small_square", help="room, conf/env/<name>.yaml (default small_square)")
    p.add_argument("--steps", type=int, default=1500, help="timed steps per repeat, floor and kinematic")
    p.add_argument("--wheels-steps", type=int, default=500,
                   help="timed steps per repeat in wheels mode (about 14 ms a step; default 500)")
    p.add_argument("--warmup", type=int, default=50, help="untimed steps before each measurement")
    p.add_argument("--repeats", type=int, default=3, help="repeats per measurement; the best is kept")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--profile", action="store_true", help="also print a cProfile of kinematic env.step")
    args = p.parse_args(argv)
    if min(args.steps, args.wheels_steps, args.repeats) < 1 or args.warmup < 0:
        p.error("--steps, --wheels-steps and --repeats must be >= 1, --warmup >= 0")
    return args


def main(argv=None) -> int:
    args = parse_args(argv)
    console = Console()
    if not console.is_terminal:  # piped (make, CI): rich would wrap the table at 80 columns
        console.width = 110
    room = load_room(args.env)
    robots = {"kinematic": load_robot("waffle_pi"), "wheels": load_robot("waffle_pi", ["drive=wheels"])}
    for robot in robots.values():
        validate_robot(robot)
        validate_env(room, robot)
    envs = {name: NavigationEnv(room, robot) for name, robot in robots.items()}
    n_total = args.warmup + max(args.steps, args.wheels_steps)
    space = envs["kinematic"].action_space
    actions = np.random.default_rng(args.seed).uniform(space.low, space.high, size=(n_total, 2))
    actions = actions.astype(np.float32)

    # The kinematic run is deterministic given the actions: its poses are the floor's poses.
    poses, obs_kept = record(envs["kinematic"], actions[: args.warmup + args.steps], args.seed, keep=8)
    floor = Floor(room, robots["kinematic"], poses)
    same, checked = scene_check(floor, obs_kept, robots["kinematic"].camera.render_scale)

    results = {
        "floor": Result("floor (bare pybullet)", args.steps),
        "kinematic": Result("env kinematic", args.steps),
        "wheels": Result("env wheels", args.wheels_steps),
    }
    try:
        for _ in range(args.repeats):  # interleaved rounds: floor, kinematic, wheels
            floor.run(0, args.warmup)
            results["floor"].times_s.append(floor.run(args.warmup, args.warmup + args.steps))
            for name, n in (("kinematic", args.steps), ("wheels", args.wheels_steps)):
                elapsed, resets = env_run(envs[name], actions[: args.warmup + n], args.seed, args.warmup)
                results[name].times_s.append(elapsed)
                results[name].resets = resets
        profile = (profile_env(envs["kinematic"], actions[: args.warmup + args.steps], args.seed, top=25)
                   if args.profile else None)
    finally:
        floor.close()
        for env in envs.values():
            env.close()

    cam = robots["kinematic"].camera
    s = cam.render_scale
    console.print(f"room [bold]{room.name}[/]: camera {cam.width_px}x{cam.height_px} rendered at "
                  f"{cam.width_px * s}x{cam.height_px * s} (ER_TINY_RENDERER), "
                  f"lidar {robots['kinematic'].lidar.num_beams} rays")
    console.print(f"best of {args.repeats} repeats, {args.warmup} warm-up steps each, seed {args.seed}; "
                  "env resets are not timed")
    console.print(f"scene check: floor reproduces the env's camera and lidar at {same}/{checked} poses")
    floor_rate = results["floor"].rate
    table = Table(title=f"env step throughput, {room.name}")
    for col, justify in (("measurement", "left"), ("steps", "right"), ("resets", "right"),
                         ("best s", "right"), ("median s", "right"), ("steps/s", "right"),
                         ("ms/step", "right"), ("vs floor", "right")):
        table.add_column(col, justify=justify)
    for key, r in results.items():
        table.add_row(r.name, str(r.steps), "-" if key == "floor" else str(r.resets), f"{r.best_s:.3f}",
                      f"{r.median_s:.3f}", f"{r.rate:,.0f}", f"{1e3 / r.rate:.3f}", f"{r.rate / floor_rate:.2f}x")
    console.print(table)
    if profile is not None:
        print(profile, flush=True)
    kin = results["kinematic"].rate / floor_rate
    whe = results["wheels"].rate / floor_rate
    console.print(f"wheels/floor = {whe:.2f}x (informative, no bar)", markup=False, highlight=False)
    console.print(f"kinematic/floor = {kin:.2f}x (bar: >= {BAR}x) {'PASS' if kin >= BAR else 'MISS'}",
                  markup=False, highlight=False)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
