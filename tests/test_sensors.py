"""Lidar and camera in real pybullet rooms, checked against the rooms' geometry and colours."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from srlcli.paths import asset_path
from srlcli.sim.sensors import ROOM_GROUP, vertical_fov_deg
from srlcli.sim.world import Pose

SMALL_INNER = 1.2   # small_square: wall centre lines at +-1.25, 0.1 m thick -> inner faces at +-1.2
LARGE_INNER = 3.0   # large_square: centre lines at +-3.05 -> inner faces at +-3.0
LIDAR_MOUNT = (-0.064, 0.0, 0.122 + 0.010)   # ROBOTIS scan_joint + base_link's 0.010 m above the footprint
CAMERA_MOUNT = (0.073, -0.011, 0.084 + 0.010)
CARDINAL = {"east": 0.0, "north": math.pi / 2, "west": math.pi, "south": -math.pi / 2}
# Walls in small_square / large_square order: south red, east green, north blue, west yellow.
WALL_INDEX = {"south": 0, "east": 1, "north": 2, "west": 3}


# -- helpers ----------------------------------------------------------------------------------------------
def sensor_xy(pose: Pose, mount) -> tuple[float, float]:
    c, s = math.cos(pose.theta), math.sin(pose.theta)
    return pose.x + c * mount[0] - s * mount[1], pose.y + s * mount[0] + c * mount[1]


def square_ranges(x: float, y: float, angles: np.ndarray, inner: float) -> np.ndarray:
    """Distance from (x, y) along each angle to the inside of the square [-inner, inner]^2."""
    out = np.empty(len(angles))
    for i, a in enumerate(angles):
        d = (math.cos(a), math.sin(a))
        ts = []
        for p, di in zip((x, y), d, strict=True):
            if abs(di) > 1e-12:
                ts.append(((inner if di > 0 else -inner) - p) / di)
        out[i] = min(ts)
    return out


def chromaticity(rgb: np.ndarray) -> np.ndarray:
    """rgb / (r + g + b): invariant to the scalar darkening of ambient + diffuse shading."""
    rgb = np.asarray(rgb, dtype=np.float64)
    return rgb / np.maximum(rgb.sum(axis=-1, keepdims=True), 1e-9)


CHROMA_TOL = 0.08


def classify_walls(image: np.ndarray, colors) -> np.ndarray:
    """Returns [H, W] labels: k where a pixel's chromaticity is within CHROMA_TOL of wall k's, else -1.

    Floor (grey) and background (white) have neutral chromaticity and get -1, as do anti-aliased
    pixels that blend a wall with the floor far from the wall's own chromaticity.
    """
    chroma = chromaticity(image)
    refs = chromaticity(np.asarray(colors))
    dist = np.linalg.norm(chroma[:, :, None, :] - refs[None, None, :, :], axis=-1)
    nearest = dist.argmin(axis=-1)
    ok = (dist.min(axis=-1) < CHROMA_TOL) & (image.astype(np.int32).sum(axis=-1) > 20)
    return np.where(ok, nearest, -1)


def _segment_distance(p, a, b) -> float:
    t = np.clip(np.dot(p - a, b - a) / np.dot(b - a, b - a), 0.0, 1.0)
    return float(np.linalg.norm(p - (a + t * (b - a))))


def lidar_world(make_world, name="small_square", *robot_overrides):
    world = make_world(name, robot_overrides=list(robot_overrides))
    return world, world.robot_cfg.lidar


# -- sensor mounts ----------------------------------------------------------------------------------------
def test_sensor_mounts_from_urdf_equal_the_spec(make_world):
    world = make_world("small_square")
    assert world.lidar_mount == pytest.approx(LIDAR_MOUNT, abs=1e-9)
    assert world.camera_mount == pytest.approx(CAMERA_MOUNT, abs=1e-9)
    # And the URDF itself carries them relative to the root link (the footprint).
    robot = ET.parse(asset_path(world.robot_cfg.urdf)).getroot()
    assert robot.find("link").get("name") == "base_footprint"
    joints = {j.get("name"): j for j in robot.iter("joint")}
    for name, spec in (("scan_joint", LIDAR_MOUNT), ("camera_joint", CAMERA_MOUNT)):
        assert joints[name].find("parent").get("link") == "base_footprint"
        xyz = [float(v) for v in joints[name].find("origin").get("xyz").split()]
        assert xyz == pytest.approx(spec, abs=1e-9)


# -- lidar ------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("facing", list(CARDINAL))
def test_lidar_beam0_and_beam10_read_distance_from_mount_to_wall_face(make_world, facing):
    world, _ = lidar_world(make_world)
    theta = CARDINAL[facing]
    pose = Pose(0.3, -0.4, theta)
    world.reset_robot(pose)
    ranges = world.read_lidar()
    mx, my = sensor_xy(pose, world.lidar_mount)
    # The mount is 0.064 m behind the origin along the heading.
    assert (mx, my) == pytest.approx((pose.x - 0.064 * math.cos(theta), pose.y - 0.064 * math.sin(theta)),
                                     abs=1e-12)
    ahead = {"east": SMALL_INNER - mx, "west": SMALL_INNER + mx, "north": SMALL_INNER - my,
             "south": SMALL_INNER + my}
    left = {"east": "north", "north": "west", "west": "south", "south": "east"}
    assert ranges[0] == pytest.approx(ahead[facing], abs=0.01)
    assert ranges[10] == pytest.approx(ahead[left[facing]], abs=0.01)  # beam 10 of 40: 90 degrees left


@pytest.mark.parametrize("pose", [Pose(0.0, 0.0, 0.0), Pose(0.5, -0.3, 0.4), Pose(-0.8, 0.7, -2.2),
                                  Pose(0.9, 0.9, math.pi / 4)])
def test_lidar_all_beams_match_room_geometry(make_world, pose):
    world, cfg = lidar_world(make_world)
    world.reset_robot(pose)
    ranges = world.read_lidar()
    assert ranges.shape == (cfg.num_beams,) and ranges.dtype == np.float32
    mx, my = sensor_xy(pose, world.lidar_mount)
    angles = pose.theta + np.arange(cfg.num_beams) * 2 * math.pi / cfg.num_beams  # counter-clockwise
    expected = np.clip(square_ranges(mx, my, angles, SMALL_INNER), cfg.min_range_m, cfg.max_range_m)
    np.testing.assert_allclose(ranges, expected, atol=0.01)


def test_lidar_misses_read_max_range(make_world):
    world, cfg = lidar_world(make_world, "large_square")
    pose = Pose(0.0, 0.0, 0.3)
    world.reset_robot(pose)
    ranges = world.read_lidar()
    mx, my = sensor_xy(pose, world.lidar_mount)
    angles = pose.theta + np.arange(cfg.num_beams) * 2 * math.pi / cfg.num_beams
    true = square_ranges(mx, my, angles, LARGE_INNER)
    miss = true > cfg.max_range_m + 0.02
    hit = true < cfg.max_range_m - 0.02
    assert miss.sum() >= 8 and hit.sum() >= 8  # the diagonals miss, the axes hit
    assert np.all(ranges[miss] == np.float32(cfg.max_range_m))
    np.testing.assert_allclose(ranges[hit], true[hit], atol=0.01)


def test_lidar_readings_are_clipped_to_min_range(make_world):
    world, cfg = lidar_world(make_world)
    # Facing east with the mount 0.05 m from the west wall's face: beam 20 (backwards) is below min range.
    pose = Pose(-SMALL_INNER + 0.05 + 0.064, 0.0, 0.0)
    world.reset_robot(pose)
    ranges = world.read_lidar()
    assert ranges[20] == np.float32(cfg.min_range_m)
    assert ranges.min() >= np.float32(cfg.min_range_m)
    assert ranges[0] == pytest.approx(2 * SMALL_INNER - 0.05, abs=0.01)


def test_lidar_noisy_readings_stay_clipped_and_misses_stay_max(make_world):
    world, cfg = lidar_world(make_world, "large_square", "lidar.noise_std_m=0.5")
    rng = np.random.default_rng(1)
    pose = Pose(-LARGE_INNER + 0.2 + 0.064, 0.0, 0.0)  # the west wall 0.2 m behind the mount
    world.reset_robot(pose)
    clean = world.read_lidar()  # no generator: no noise
    missed = clean == np.float32(cfg.max_range_m)
    assert missed.any()
    for _ in range(50):
        ranges = world.read_lidar(rng)
        assert ranges.min() >= np.float32(cfg.min_range_m)
        assert ranges.max() <= np.float32(cfg.max_range_m)
        assert np.all(ranges[missed] == np.float32(cfg.max_range_m))  # noise is added to hits only


def test_lidar_noise_has_the_configured_std(make_world):
    world, cfg = lidar_world(make_world, "small_square", "lidar.noise_std_m=0.01")
    assert cfg.noise_std_m == 0.01
    world.reset_robot(Pose(0.1, 0.2, 0.5))
    clean = world.read_lidar().astype(np.float64)
    rng = np.random.default_rng(123)
    noisy = np.stack([world.read_lidar(rng) for _ in range(100)]).astype(np.float64)
    diffs = noisy - clean
    assert np.abs(diffs).max() > 0.0  # noise does change the readings
    assert diffs.std() == pytest.approx(0.01, rel=0.08)
    assert abs(diffs.mean()) < 0.002
    # Independent per beam and per scan: no two scans alike.
    assert len({row.tobytes() for row in noisy}) == len(noisy)


def test_lidar_rays_never_hit_the_robot_body(make_world):
    world, _ = lidar_world(make_world)
    pose = Pose(0.2, -0.1, 0.7)
    world.reset_robot(pose)
    b = world.bullet
    mx, my = sensor_xy(pose, world.lidar_mount)
    mz = world.lidar_mount[2]
    floor = world._room_bodies[0]
    down = ([mx, my, mz], [mx, my, -0.05])
    # Straight down from the mount the ray crosses the robot's own body before the floor ...
    assert b.rayTest(*down)[0][0] == world.robot
    # ... but with the lidar's collision filter it passes through the robot and hits the floor.
    hit = b.rayTestBatch([down[0]], [down[1]], collisionFilterMask=ROOM_GROUP)[0]
    assert hit[0] == floor and hit[0] != world.robot
    assert hit[3][2] == pytest.approx(0.0, abs=1e-3)
    # A ray from outside through the body low down: unfiltered it stops at the robot, filtered it goes on.
    ox, oy = sensor_xy(pose, (1.0, 0.0))
    bx, by = sensor_xy(pose, (-1.0, 0.0))
    through = ([ox, oy, 0.03], [bx, by, 0.03])
    assert b.rayTest(*through)[0][0] == world.robot
    assert b.rayTestBatch([through[0]], [through[1]], collisionFilterMask=ROOM_GROUP)[0][0] in (-1, floor)
    # And the scan is unchanged when the body is moved far away.
    before = world.read_lidar()
    b.resetBasePositionAndOrientation(world.robot, [50.0, 50.0, 0.0], [0, 0, 0, 1])
    np.testing.assert_array_equal(world.read_lidar(), before)


# -- camera -----------------------------------------------------------------------------------------------
def test_camera_image_shape_and_dtype(make_world):
    world = make_world("small_square")
    world.reset_robot(Pose(0.0, 0.0, 0.3))
    img = world.read_camera()
    assert img.shape == (24, 32, 3) and img.dtype == np.uint8


def test_wall_colour_classifier_separates_the_room_colours(room):
    """Blends of any wall with the floor never come within CHROMA_TOL of another wall's chromaticity."""
    for name in ("small_square", "large_square"):
        cfg = room(name)
        refs = chromaticity(np.asarray([w.color for w in cfg.walls]))
        neutral = chromaticity(np.asarray(cfg.floor_color))
        for k, a in enumerate(refs):
            for j, p in enumerate(refs):
                if j != k:
                    assert _segment_distance(p, a, neutral) > 2 * CHROMA_TOL


@pytest.mark.parametrize("facing", list(CARDINAL))
def test_camera_centre_pixel_shows_the_facing_wall_colour(make_world, facing):
    world = make_world("small_square")
    theta = CARDINAL[facing]
    d = SMALL_INNER - 0.5  # origin 0.5 m from the wall's face
    world.reset_robot(Pose(d * math.cos(theta), d * math.sin(theta), theta))
    img = world.read_camera()
    colors = [w.color for w in world.room.walls]
    wall = WALL_INDEX[facing]
    centre = img[12, 16]
    assert int(np.argmax(centre)) == int(np.argmax(colors[wall]))
    labels = classify_walls(img, colors)
    assert labels[12, 16] == wall
    assert labels[:10].size == np.count_nonzero(labels[:10] == wall)  # the upper image is all this wall


@pytest.mark.parametrize("pose", [Pose(0.0, 0.0, 0.3), Pose(0.7, 0.0, 0.0), Pose(-0.2, 0.4, math.pi * 0.75)])
def test_camera_render_scale_1_and_2_agree_in_mean_colour(make_world, pose):
    fine = make_world("small_square")
    coarse = make_world("small_square", robot_overrides=["camera.render_scale=1"])
    assert coarse.robot_cfg.camera.render_scale == 1 and fine.robot_cfg.camera.render_scale == 2
    fine.reset_robot(pose)
    coarse.reset_robot(pose)
    a, b = fine.read_camera(), coarse.read_camera()
    assert a.shape == b.shape == (24, 32, 3)
    mean_a, mean_b = a.reshape(-1, 3).mean(axis=0), b.reshape(-1, 3).mean(axis=0)
    np.testing.assert_allclose(mean_a, mean_b, atol=5.0)


@pytest.mark.parametrize("yaw_deg", [-25.0, 0.0, 25.0])
@pytest.mark.parametrize("facing", list(CARDINAL))
def test_large_square_near_a_wall_sees_only_that_wall(make_world, facing, yaw_deg):
    world = make_world("large_square")
    normal = CARDINAL[facing]
    d = LARGE_INNER - 0.6  # 0.6 m from the middle of the wall
    world.reset_robot(Pose(d * math.cos(normal), d * math.sin(normal), normal + math.radians(yaw_deg)))
    img = world.read_camera()
    labels = classify_walls(img, [w.color for w in world.room.walls])
    wall = WALL_INDEX[facing]
    others = np.count_nonzero((labels >= 0) & (labels != wall))
    assert others == 0, f"{others} pixels of another wall in view"
    assert np.count_nonzero(labels == wall) > 0.3 * labels.size
    # Every other pixel is floor (or white sky: neutral too) or a blend of this wall with the floor.
    own = chromaticity(np.asarray(world.room.walls[wall].color))
    neutral = chromaticity(np.asarray(world.room.floor_color))
    rest = chromaticity(img[labels != wall])
    assert max(_segment_distance(p, own, neutral) for p in rest) < CHROMA_TOL


def test_small_square_corner_view_shows_two_walls(make_world):
    world = make_world("small_square")
    world.reset_robot(Pose(-0.2, -0.2, math.pi / 4))  # facing the north-east corner
    labels = classify_walls(world.read_camera(), [w.color for w in world.room.walls])
    counts = {k: np.count_nonzero(labels == k) for k in range(4)}
    assert counts[WALL_INDEX["north"]] > 50 and counts[WALL_INDEX["east"]] > 50
    assert counts[WALL_INDEX["south"]] == 0 and counts[WALL_INDEX["west"]] == 0


@pytest.mark.parametrize("bearing_deg", [-20.0, -8.0, 0.0, 12.0, 24.0])
def test_camera_horizontal_fov_puts_the_corner_at_the_expected_column(make_world, bearing_deg):
    world = make_world("small_square")
    cfg = world.robot_cfg.camera
    base = Pose(-0.3, -0.2, 0.0)
    # Choose the heading so that the camera sees the north-east corner at the given bearing.
    cx, cy = sensor_xy(Pose(base.x, base.y, math.pi / 4), world.camera_mount)
    for _ in range(5):  # the camera moves a little with the heading: iterate to a fixed point
        heading = math.atan2(SMALL_INNER - cy, SMALL_INNER - cx) - math.radians(bearing_deg)
        cx, cy = sensor_xy(Pose(base.x, base.y, heading), world.camera_mount)
    world.reset_robot(Pose(base.x, base.y, heading))
    bearing = math.atan2(SMALL_INNER - cy, SMALL_INNER - cx) - heading
    expected = cfg.width_px / 2 * (1 - math.tan(bearing) / math.tan(math.radians(cfg.hfov_deg) / 2))
    rows = world.read_camera()[2:9].astype(np.float64)  # rows well above the floor
    # The north (blue) wall lies left of the corner, the east (green) right of it. Area-averaged pixels
    # blend the two linearly, so each pixel's blue fraction sums to the corner's sub-pixel column.
    blue, green = rows[:, :1], rows[:, -1:]
    labels = classify_walls(np.stack([rows[:, 0], rows[:, -1]], axis=1).astype(np.uint8),
                            [w.color for w in world.room.walls])
    assert np.all(labels[:, 0] == WALL_INDEX["north"]) and np.all(labels[:, 1] == WALL_INDEX["east"])
    span = blue - green
    frac = np.clip(((rows - green) * span).sum(axis=-1) / (span * span).sum(axis=-1), 0.0, 1.0)
    assert frac.sum(axis=1).mean() == pytest.approx(expected, abs=1.0)


@pytest.mark.parametrize("distance", [0.3, 0.5, 1.0])
def test_camera_sees_the_wall_bottom_where_its_mount_height_says(make_world, distance):
    world = make_world("small_square")
    cfg = world.robot_cfg.camera
    # Facing east, the camera `distance` from the east wall's face.
    x = SMALL_INNER - distance - world.camera_mount[0]
    world.reset_robot(Pose(x, 0.0, 0.0))
    img = world.read_camera()
    vfov = math.radians(vertical_fov_deg(cfg.hfov_deg, cfg.width_px, cfg.height_px))
    height = world.camera_mount[2]
    expected = cfg.height_px / 2 * (1 + (height / distance) / math.tan(vfov / 2))  # rows of wall from the top
    # Centre columns: wall at the top, floor at the bottom, one area-averaged blend pixel between them.
    cols = img[:, 12:20].astype(np.float64)
    wall, floor = cols[:1], cols[-1:]
    labels = classify_walls(np.stack([cols[0], cols[-1]]).astype(np.uint8), [w.color for w in world.room.walls])
    assert np.all(labels[0] == WALL_INDEX["east"]) and np.all(labels[1] == -1)
    span = wall - floor
    frac = np.clip(((cols - floor) * span).sum(axis=-1) / (span * span).sum(axis=-1), 0.0, 1.0)
    assert frac.sum(axis=0).mean() == pytest.approx(expected, abs=1.0)
