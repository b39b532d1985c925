"""Unicycle integration, wheel speeds and both drive modes of the pybullet world."""

from __future__ import annotations

import math

import numpy as np
import pytest

from srlcli.sim.kinematics import unicycle_step, wheel_speeds, wrap_angle
from srlcli.sim.world import Pose

HEADINGS = [0.0, 0.7, math.pi / 2, 2.5, math.pi, -2.0, -math.pi / 2]


# -- unicycle_step ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("theta", HEADINGS)
def test_straight_driving_moves_v_dt_along_heading(theta):
    v, dt = 0.15, 1.3
    x, y, th = unicycle_step(0.4, -0.2, theta, v, 0.0, dt)
    assert x == pytest.approx(0.4 + v * dt * math.cos(theta), abs=1e-12)
    assert y == pytest.approx(-0.2 + v * dt * math.sin(theta), abs=1e-12)
    assert math.hypot(x - 0.4, y + 0.2) == pytest.approx(v * dt, abs=1e-12)
    assert wrap_angle(th - theta) == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("w", [0.2, -0.2, 1.82, -1.0])
def test_turning_in_place_changes_heading_by_w_dt(w):
    dt = 0.8
    x, y, th = unicycle_step(1.0, 2.0, 0.3, 0.0, w, dt)
    assert (x, y) == pytest.approx((1.0, 2.0), abs=1e-12)
    assert wrap_angle(th - 0.3) == pytest.approx(w * dt, abs=1e-12)


@pytest.mark.parametrize("v, w, dt, theta", [
    (0.15, 0.2, 1.0, 0.0),
    (0.15, -0.2, 1.0, 1.0),
    (0.26, 1.82, 2.5, -2.0),   # more than a half circle
    (0.1, 0.5, 20.0, 0.4),     # more than a full circle
])
def test_arc_ends_on_circle_of_radius_v_over_w(v, w, dt, theta):
    x0, y0 = -0.3, 0.5
    radius = v / w
    # The centre of the turning circle is |v/w| to the left (w > 0) or right (w < 0) of the heading.
    cx, cy = x0 - radius * math.sin(theta), y0 + radius * math.cos(theta)
    x, y, th = unicycle_step(x0, y0, theta, v, w, dt)
    assert math.hypot(x - cx, y - cy) == pytest.approx(abs(radius), abs=1e-12)
    assert wrap_angle(th - theta - w * dt) == pytest.approx(0.0, abs=1e-9)
    # The heading stays tangent to the circle: the radius vector is perpendicular to (cos th, sin th).
    assert (x - cx) * math.cos(th) + (y - cy) * math.sin(th) == pytest.approx(0.0, abs=1e-12)
    # The chord is 2 R sin(w dt / 2).
    assert math.hypot(x - x0, y - y0) == pytest.approx(abs(2 * radius * math.sin(w * dt / 2)), abs=1e-12)


@pytest.mark.parametrize("v, w", [(0.15, 0.2), (0.2, -1.3), (0.1, 0.0), (0.0, 0.7)])
def test_integration_is_exact_so_two_half_steps_equal_one_step(v, w):
    full = unicycle_step(0.1, 0.2, 2.9, v, w, 1.0)
    half = unicycle_step(0.1, 0.2, 2.9, v, w, 0.5)
    twice = unicycle_step(*half, v, w, 0.5)
    assert twice[:2] == pytest.approx(full[:2], abs=1e-12)
    assert wrap_angle(twice[2] - full[2]) == pytest.approx(0.0, abs=1e-12)


def test_nearly_straight_arc_is_continuous_with_the_straight_line():
    straight = unicycle_step(0.0, 0.0, 0.5, 0.2, 0.0, 1.0)
    for w in (5e-10, 2e-9, 1e-8):  # either side of the small-angle branch
        bent = unicycle_step(0.0, 0.0, 0.5, 0.2, w, 1.0)
        assert bent[:2] == pytest.approx(straight[:2], abs=1e-8)


def test_wrap_angle_stays_in_half_open_interval():
    rng = np.random.default_rng(0)
    angles = [*rng.uniform(-50.0, 50.0, 2000), 0.0, math.pi, -math.pi, 2 * math.pi, -2 * math.pi, 3 * math.pi,
              -3 * math.pi, 1e-300, -1e-300, math.nextafter(-math.pi, 0.0), math.nextafter(math.pi, 4.0)]
    for a in angles:
        r = wrap_angle(a)
        assert -math.pi < r <= math.pi, a
        turns = (a - r) / (2 * math.pi)
        assert turns == pytest.approx(round(turns), abs=1e-9), a
    assert wrap_angle(math.pi) == math.pi
    assert wrap_angle(-math.pi) == math.pi
    assert wrap_angle(0.3) == pytest.approx(0.3, abs=1e-15)
    assert wrap_angle(0.3 + 4 * math.pi) == pytest.approx(0.3, abs=1e-14)


def test_unicycle_heading_is_wrapped():
    _, _, th = unicycle_step(0.0, 0.0, 3.0, 0.0, 0.5, 1.0)
    assert th == pytest.approx(3.5 - 2 * math.pi, abs=1e-12)
    _, _, th = unicycle_step(0.0, 0.0, -3.0, 0.0, -0.5, 1.0)
    assert th == pytest.approx(2 * math.pi - 3.5, abs=1e-12)


@pytest.mark.parametrize("v, w", [(0.15, 0.0), (0.0, 0.2), (0.26, -1.82), (0.1, 0.7)])
def test_wheel_speeds_invert_to_v_and_w(v, w):
    r, sep = 0.033, 0.287
    left, right = wheel_speeds(v, w, r, sep)
    assert r * (left + right) / 2 == pytest.approx(v, abs=1e-12)
    assert r * (right - left) / sep == pytest.approx(w, abs=1e-12)


def test_wheel_speeds_straight_are_equal_and_spin_is_opposite():
    left, right = wheel_speeds(0.15, 0.0, 0.033, 0.287)
    assert left == right == pytest.approx(0.15 / 0.033)
    left, right = wheel_speeds(0.0, 0.2, 0.033, 0.287)
    assert left == pytest.approx(-right) and right > 0  # turning left (ccw): the right wheel drives forward


# -- NavigationEnv, kinematic drive (the default) -------------------------------------------------------
def test_env_straight_step_moves_v_control_dt(make_env):
    env = make_env("small_square")
    assert env.robot_cfg.drive.value == "kinematic"
    _, info = env.reset(seed=0)
    v, dt = 0.15, env.room.control_dt_s
    pose = info["pose"]
    for _ in range(3):
        _, _, terminated, _, info = env.step(np.array([v, 0.0], dtype=np.float32))
        assert not terminated
        new = info["pose"]
        step = new[:2] - pose[:2]
        assert np.hypot(*step) == pytest.approx(v * dt, abs=1e-6)
        assert step == pytest.approx([v * dt * math.cos(pose[2]), v * dt * math.sin(pose[2])], abs=1e-6)
        assert new[2] == pytest.approx(pose[2], abs=1e-9)
        pose = new


def test_env_turn_in_place_changes_theta_w_control_dt(make_env):
    env = make_env("small_square")
    _, info = env.reset(seed=0)
    dt = env.room.control_dt_s
    for w in (0.2, 0.2, -0.1, -0.2):
        pose = info["pose"]
        _, _, _, _, info = env.step(np.array([0.0, w], dtype=np.float32))
        assert info["pose"][:2] == pytest.approx(pose[:2], abs=1e-9)
        assert wrap_angle(info["pose"][2] - pose[2]) == pytest.approx(w * dt, abs=1e-6)


def test_env_clips_actions_to_limits(make_env):
    env = make_env("small_square")
    _, info = env.reset(seed=0)
    pose = info["pose"]
    _, _, _, _, info = env.step(np.array([5.0, -5.0]))
    act = env.room.action
    dt = env.room.control_dt_s
    expected = unicycle_step(*pose, act.v_max_mps, -act.w_max_radps, dt)
    assert info["pose"] == pytest.approx(expected, abs=1e-6)
    _, _, _, _, info2 = env.step(np.array([-1.0, 0.0]))  # no driving backwards
    assert info2["pose"][:2] == pytest.approx(info["pose"][:2], abs=1e-9)


# -- the robot's body in pybullet -------------------------------------------------------------------------
def _link_index(world, name: str) -> int:
    b = world.bullet
    for j in range(b.getNumJoints(world.robot)):
        if b.getJointInfo(world.robot, j)[12].decode() == name:
            return j
    raise KeyError(name)


def _footprint(world) -> tuple[np.ndarray, np.ndarray]:
    """Returns the world position of the robot's root link frame (base_footprint) and its rotation matrix.

    pybullet reports the base's centre of mass; the footprint is that minus the rotated inertial offset.
    """
    b = world.bullet
    com, quat = b.getBasePositionAndOrientation(world.robot)
    rot = np.array(b.getMatrixFromQuaternion(quat)).reshape(3, 3)
    offset = np.array(b.getDynamicsInfo(world.robot, -1)[3])
    return np.array(com) - rot @ offset, rot


@pytest.mark.parametrize("drive", ["kinematic", "wheels"])
def test_robot_body_in_pybullet_sits_at_the_pose(make_world, drive):
    """The simulated body (its lidar and camera links) is where World.pose and the sensor mounts say."""
    world = make_world("small_square", robot_overrides=[f"drive={drive}"])
    b = world.bullet
    scan, camera = _link_index(world, "base_scan"), _link_index(world, "camera_link")
    for pose in (Pose(0.3, -0.2, 0.9), Pose(-0.5, 0.4, -2.4)):
        world.reset_robot(pose)
        for moved in (False, True):
            if moved:
                world.drive(0.15, 0.2, 1.0)
            foot, _ = _footprint(world)
            assert foot == pytest.approx([world.pose.x, world.pose.y, 0.0], abs=5e-3)
            for link, mount in ((scan, world.lidar_mount), (camera, world.camera_mount)):
                link_pos = b.getLinkState(world.robot, link, computeForwardKinematics=True)[4]
                assert link_pos == pytest.approx(world._mount_pose(mount), abs=5e-3)


# -- wheels drive mode ------------------------------------------------------------------------------------
def test_wheels_straight_step_moves_about_v_dt(make_world):
    world = make_world("small_square", robot_overrides=["drive=wheels"])
    world.reset_robot(Pose(-0.6, -0.6, 0.0))
    v = 0.15
    before = world.pose
    after = world.drive(v, 0.0, 1.0)
    forward = (after.x - before.x) * math.cos(before.theta) + (after.y - before.y) * math.sin(before.theta)
    lateral = -(after.x - before.x) * math.sin(before.theta) + (after.y - before.y) * math.cos(before.theta)
    assert forward == pytest.approx(v * 1.0, rel=0.15)
    assert abs(lateral) < 0.02
    assert abs(wrap_angle(after.theta - before.theta)) < 0.05


def test_wheels_turn_in_place_changes_heading_about_w_dt(make_world):
    world = make_world("small_square", robot_overrides=["drive=wheels"])
    world.reset_robot(Pose(0.0, 0.0, 0.5))
    w = 0.2
    before = world.pose
    after = world.drive(0.0, w, 1.0)
    assert wrap_angle(after.theta - before.theta) == pytest.approx(w * 1.0, rel=0.25)
    assert math.hypot(after.x - before.x, after.y - before.y) < 0.02


def test_wheels_robot_stays_on_the_ground(make_world):
    world = make_world("small_square", robot_overrides=["drive=wheels"])
    world.reset_robot(Pose(-0.6, -0.6, 0.0))
    for v, w in ((0.15, 0.0), (0.15, 0.2), (0.0, -0.2), (0.1, 0.0)):
        world.drive(v, w, 1.0)
        foot, rot = _footprint(world)
        assert abs(foot[2]) < 0.01  # the footprint (midway between the wheels) stays on the floor
        assert rot[2, 2] > math.cos(math.radians(3.0))  # no more than 3 degrees of roll or pitch
        assert (foot[0], foot[1]) == pytest.approx((world.pose.x, world.pose.y), abs=5e-3)
