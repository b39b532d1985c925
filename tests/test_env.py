"""NavigationEnv episodes (reward eq. 4.3, outcomes, seeding), the Gymnasium ids and every room in conf/env."""

from __future__ import annotations

import math
import subprocess
import sys

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from srlcli.paths import conf_dir
from srlcli.sim import register_envs
from srlcli.sim.env import NavigationEnv
from srlcli.sim.registration import env_id, shipped_rooms, shipped_tasks
from srlcli.sim.world import Pose, World

ENV_FILES = sorted(p.stem for p in (conf_dir() / "env").glob("*.yaml"))  # the rooms and the gym tasks
STOP = np.array([0.0, 0.0], dtype=np.float32)


def forward(v: float) -> np.ndarray:
    return np.array([v, 0.0], dtype=np.float32)


def distance_to_target(info) -> float:
    return float(math.hypot(*(info["pose"][:2] - info["target"])))


# -- reward and outcomes ----------------------------------------------------------------------------------
def test_driving_into_a_wall_ends_with_a_collision(make_env):
    env = make_env("small_square")
    env.reset(seed=0)
    # Facing the east wall: the lidar mount is 1.2 - (0.8 - 0.064) = 0.464 m from its face.
    env.world.reset_robot(Pose(0.8, 0.0, 0.0))
    v = env.room.action.v_max_mps
    obs, reward, terminated, truncated, info = env.step(forward(v))  # mount 0.314 m from the wall
    assert not terminated and info["outcome"] == "running"
    assert obs["lidar"].min() >= env.robot_cfg.collision_distance_m
    obs, reward, terminated, truncated, info = env.step(forward(v))  # mount 0.164 m from the wall
    assert terminated and not truncated
    assert reward == -env.room.reward.terminal
    assert info["outcome"] == "collision"
    assert obs["lidar"][0] == pytest.approx(0.164, abs=0.01)


@pytest.mark.parametrize("action", [[float("nan"), 0.0], [0.1, float("inf")], [0.1]])
def test_a_non_finite_or_malformed_action_is_refused(make_env, action):
    env = make_env()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="two finite numbers"):
        env.step(action)


def test_a_collision_inside_the_target_circle_is_still_a_crash(make_env):
    env = make_env("small_square", room_overrides=["targets=[[1.1,0.0]]"])
    env.reset(seed=0)
    env.world.reset_robot(Pose(0.9, 0.0, 0.0))
    _, reward, terminated, _, info = env.step(forward(0.15))  # at 0.05 m from the target, mount 0.214 m from the wall
    assert distance_to_target(info) < env.room.target_radius_m
    assert terminated and reward == -env.room.reward.terminal and info["outcome"] == "collision"


@pytest.mark.parametrize("heading", [math.pi / 4, 2.0, -0.5])
def test_reaching_the_target_gives_the_terminal_reward(make_env, heading):
    env = make_env("small_square")
    _, info = env.reset(seed=0)
    target = info["target"]
    assert target == pytest.approx(env.room.targets[env.room.target])
    r = env.room.target_radius_m
    # Facing the target, one step (0.15 m) plus 0.05 m outside its radius.
    start = 0.15 + r + 0.05
    env.world.reset_robot(Pose(target[0] - start * math.cos(heading), target[1] - start * math.sin(heading), heading))
    _, reward, terminated, _, info = env.step(forward(0.15))
    d = distance_to_target(info)
    assert d == pytest.approx(r + 0.05, abs=1e-6)
    assert not terminated and info["outcome"] == "running"
    assert reward == pytest.approx(1.0 - math.exp(env.room.reward.a * d), abs=1e-9)
    _, reward, terminated, truncated, info = env.step(forward(0.15))
    assert distance_to_target(info) == pytest.approx(r - 0.1, abs=1e-6)
    assert terminated and not truncated
    assert reward == env.room.reward.terminal
    assert info["outcome"] == "target"


@pytest.mark.parametrize("name", ["small_square", "large_square", "l_shape"])
def test_a_normal_step_reward_is_one_minus_exp_a_distance(make_env, name):
    env = make_env(name)
    _, info = env.reset(seed=0)
    a = env.room.reward.a
    rewards, distances = [], []
    for action in ([0.1, 0.0], [0.15, 0.1], [0.0, -0.2], [0.12, 0.05], [0.0, 0.0]):
        _, reward, terminated, truncated, info = env.step(np.array(action, dtype=np.float32))
        assert not terminated and not truncated and info["outcome"] == "running"
        d = distance_to_target(info)
        assert reward == pytest.approx(1.0 - math.exp(a * d), abs=1e-9)
        assert -env.room.reward.terminal < reward < 0.0
        rewards.append(reward)
        distances.append(d)
    # Closer to the target is always better.
    order = np.argsort(distances)
    assert np.all(np.diff(np.asarray(rewards)[order]) <= 0)


def test_timeout_truncates_after_max_steps(make_env):
    env = make_env("small_square", room_overrides=["max_steps=3"])
    env.reset(seed=0)
    for step in (1, 2):
        _, _, terminated, truncated, info = env.step(STOP)
        assert not terminated and not truncated and info["outcome"] == "running" and info["steps"] == step
    _, reward, terminated, truncated, info = env.step(STOP)
    assert truncated and not terminated
    assert info["outcome"] == "timeout" and info["steps"] == 3
    assert reward == pytest.approx(1.0 - math.exp(env.room.reward.a * distance_to_target(info)), abs=1e-9)
    # reset starts a new episode with a fresh step count
    _, info = env.reset()
    assert info["steps"] == 0 and info["outcome"] == "running"


def test_target_index_selects_the_target(make_env):
    env = make_env("large_square", room_overrides=["target=1"])
    _, info = env.reset(seed=0)
    assert info["target"] == pytest.approx([0.0, 2.4])


def test_render_returns_the_last_camera_frame(make_env):
    env = make_env("small_square", render_mode="rgb_array")
    obs, _ = env.reset(seed=0)
    np.testing.assert_array_equal(env.render(), obs["camera"])
    obs, *_ = env.step(np.array([0.0, 0.2], dtype=np.float32))
    np.testing.assert_array_equal(env.render(), obs["camera"])


# -- seeding ----------------------------------------------------------------------------------------------
ACTIONS = [np.array(a, dtype=np.float32) for a in ([0.1, 0.0], [0.15, 0.2], [0.05, -0.1], [0.0, 0.2])]


def _rollout(env: NavigationEnv, seed: int):
    obs, _ = env.reset(seed=seed)
    out = [obs]
    for action in ACTIONS:
        obs, reward, *_ = env.step(action)
        out.append(obs)
    return out


def test_seeds_reproduce_observations(make_env):
    noisy = ["lidar.noise_std_m=0.02"]
    a, b = make_env("small_square", robot_overrides=noisy), make_env("small_square", robot_overrides=noisy)
    run_a, run_b = _rollout(a, 7), _rollout(b, 7)
    for oa, ob in zip(run_a, run_b, strict=True):
        np.testing.assert_array_equal(oa["lidar"], ob["lidar"])
        np.testing.assert_array_equal(oa["camera"], ob["camera"])
    # The same env reseeded replays the episode too.
    for oa, ob in zip(run_a, _rollout(a, 7), strict=True):
        np.testing.assert_array_equal(oa["lidar"], ob["lidar"])


def test_a_different_seed_gives_different_lidar_noise(make_env):
    noisy = ["lidar.noise_std_m=0.02"]
    a, b = make_env("small_square", robot_overrides=noisy), make_env("small_square", robot_overrides=noisy)
    run_a, run_b = _rollout(a, 7), _rollout(b, 8)
    for oa, ob in zip(run_a, run_b, strict=True):
        assert not np.array_equal(oa["lidar"], ob["lidar"])
        assert np.abs(oa["lidar"] - ob["lidar"]).max() < 0.2  # same poses, only the noise differs
        np.testing.assert_array_equal(oa["camera"], ob["camera"])


# -- Gymnasium --------------------------------------------------------------------------------------------
def test_gymnasium_check_env_passes_on_small_square():
    register_envs()
    env = gymnasium.make("srl/SmallSquare-v0")
    try:
        assert isinstance(env.unwrapped, NavigationEnv)
        check_env(env.unwrapped)
    finally:
        env.close()


def test_every_room_file_is_registered():
    rooms, tasks = shipped_rooms(), shipped_tasks()
    assert sorted([*rooms, *tasks]) == ENV_FILES and set(tasks) == {"pendulum", "pendulum_pole", "lunar_lander"}
    assert env_id("small_square") == "srl/SmallSquare-v0"
    register_envs()
    assert all(env_id(name) in gymnasium.registry for name in ENV_FILES)


def test_importing_the_simulator_registers_no_id():
    # registration is an explicit call: importing srlcli.sim (or any module of it) leaves Gymnasium's registry alone
    code = ("import gymnasium, srlcli.sim.registration, srlcli.sim.wrappers; "
            "print(sorted(k for k in gymnasium.registry if k.startswith('srl/')))")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "[]"


@pytest.mark.parametrize("room_name", shipped_rooms())
def test_registered_id_makes_an_env_with_a_valid_observation(room_name):
    register_envs()
    env = gymnasium.make(env_id(room_name))
    try:
        assert env.unwrapped.room.name == room_name
        obs, info = env.reset(seed=0)
        assert env.observation_space.contains(obs)
        assert env.action_space.contains(np.asarray(env.action_space.high))
    finally:
        env.close()


# -- every room in conf/env -------------------------------------------------------------------------------
def _polygon(world: World) -> list[tuple[float, float]]:
    """The walls' centre lines as a closed polygon (each wall starts where the previous one ends)."""
    walls = world.room.walls
    for prev, nxt in zip(walls, [*walls[1:], walls[0]], strict=True):
        assert prev.end == pytest.approx(nxt.start), "walls must form a closed loop"
    return [tuple(w.start) for w in walls]


def _inside(point, polygon) -> bool:
    x, y = point
    inside = False
    for (x0, y0), (x1, y1) in zip(polygon, [*polygon[1:], polygon[0]], strict=True):
        if (y0 > y) != (y1 > y) and x < x0 + (y - y0) * (x1 - x0) / (y1 - y0):
            inside = not inside
    return inside


def _clearance(point, world: World) -> float:
    """Distance from point to the nearest wall face (centre line less half the thickness)."""
    p = np.asarray(point, dtype=np.float64)
    best = math.inf
    for w in world.room.walls:
        a, b = np.asarray(w.start, dtype=np.float64), np.asarray(w.end, dtype=np.float64)
        t = np.clip(np.dot(p - a, b - a) / np.dot(b - a, b - a), 0.0, 1.0)
        best = min(best, float(np.linalg.norm(p - (a + t * (b - a)))) - 0.5 * w.thickness_m)
    return best


def _in_block(point, world: World, margin: float) -> bool:
    for blk in world.room.blocks:
        if not blk.collision:
            continue
        c, s = math.cos(-blk.yaw_rad), math.sin(-blk.yaw_rad)
        dx, dy = point[0] - blk.center[0], point[1] - blk.center[1]
        lx, ly = c * dx - s * dy, s * dx + c * dy
        if abs(lx) < blk.size_m[0] / 2 + margin and abs(ly) < blk.size_m[1] / 2 + margin:
            return True
    return False


@pytest.mark.parametrize("room_name", shipped_rooms())
def test_every_room_builds_with_a_free_start_and_targets_inside(make_env, room_name):
    env = make_env(room_name)
    world = env.world
    collision = env.robot_cfg.collision_distance_m
    obs, info = env.reset(seed=0)
    assert env.observation_space.contains(obs)
    assert obs["lidar"].min() >= collision, "the start pose is in collision"
    polygon = _polygon(world)
    (x_lo, x_hi), (y_lo, y_hi) = world.extent()
    start = env.room.start
    assert _inside((start.x, start.y), polygon) and not _in_block((start.x, start.y), world, collision)
    for i, target in enumerate(env.room.targets):
        assert x_lo < target[0] < x_hi and y_lo < target[1] < y_hi, f"target {i} outside the walls' extent"
        assert _inside(target, polygon), f"target {i} outside the room"
        assert _clearance(target, world) > env.room.target_radius_m
        assert not _in_block(target, world, env.room.target_radius_m)
        # The robot can stand on the target, facing any way, without a collision.
        for heading in np.linspace(-math.pi, math.pi, 8, endpoint=False):
            world.reset_robot(Pose(target[0], target[1], float(heading)))
            assert world.read_lidar().min() >= collision, f"target {i} heading {heading:.2f} collides"
