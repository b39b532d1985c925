"""The long-path rooms and the path distance that shaping can follow around their walls."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from omegaconf import OmegaConf

from srlcli.config import load_learner, load_robot, load_room
from srlcli.errors import ConfigError
from srlcli.rl.reward import PATH_MARGIN_M, RewardForLearning, path_margin, robot_paths
from srlcli.schema import BlockConfig
from srlcli.sim.geodesic import PathDistance

CLEARANCE = load_robot().collision_distance_m


def _info(x: float, y: float, target) -> dict:
    return {"pose": np.array([x, y, 0.0]), "target": np.asarray(target, dtype=float), "outcome": "running",
            "steps": 1}


def test_in_an_open_room_the_path_distance_is_the_straight_line_within_three_percent():
    room = load_room("large_square")
    path = PathDistance(room, CLEARANCE)
    rng = np.random.default_rng(0)
    for _ in range(200):
        a, b = rng.uniform(-2.6, 2.6, 2), rng.uniform(-2.6, 2.6, 2)
        straight = math.hypot(*(a - b))
        if straight > 0.3:
            assert straight * (1 - 1e-6) <= path(a[0], a[1], b) <= straight * 1.03
    assert path(2.0, 2.0, (2.0, 2.0)) == pytest.approx(0.0, abs=1e-9)


def _polyline(*points) -> float:
    return sum(math.dist(p, q) for p, q in zip(points, points[1:], strict=False))


def test_the_u_shape_path_goes_below_the_inner_block():
    room = load_room("u_shape")
    start, target = (room.start.x, room.start.y), room.targets[0]
    d = PathDistance(room, CLEARANCE)(*start, target)
    # Lower bound: every way from the west arm to the east arm crosses x = 2.55 below the inner block, whose
    # south face is at y = 2.0, with the robot's clearance.
    below = (2.55, 2.0 - CLEARANCE)
    # Upper bound: a collision-free polyline round the block's two lower corners (2.0, 2.0), (3.1, 2.0),
    # 0.35 m off each, plus the grid's 3%.
    assert _polyline(start, below, target) <= d <= 1.03 * _polyline(start, (1.75, 1.75), (3.35, 1.75), target)
    assert d > 1.5 * math.dist(start, target) == pytest.approx(5.25)


def test_the_detour_path_goes_round_the_end_of_the_divider():
    room = load_room("detour")
    start, target = (room.start.x, room.start.y), room.targets[0]
    (block,) = room.blocks
    end = block.center[0] + block.size_m[0] / 2  # the divider's east end, x = 0.85
    d = PathDistance(room, CLEARANCE)(*start, target)
    # Lower bound: the way crosses y = 0 east of the divider's end with the clearance; upper bound: a
    # collision-free polyline round the end, plus the grid's 3%.
    lower = _polyline(start, (end + CLEARANCE, 0.0), target)
    assert lower <= d <= 1.03 * _polyline(start, (0.8, -0.2), (0.8, 0.2), target)
    assert d > 2 * math.dist(start, target) == pytest.approx(4.4)


def _reward(*overrides: str):
    """conf/rl/ddpg.yaml's learner reward (rl.reward) with ``overrides`` ("shaping=1.0")."""
    return load_learner(overrides=[f"reward.{o}" for o in overrides]).reward


def test_path_shaping_rewards_driving_down_the_u_shapes_first_arm_where_the_straight_line_punishes_it():
    room = load_room("u_shape")
    target = room.targets[0]
    before, after = _info(0.8, 3.5, target), _info(0.8, 3.3, target)  # 0.2 m down the west arm, away from it
    straight = RewardForLearning(_reward("shaping=1.0"), room, gamma=1.0, clearance_m=CLEARANCE)
    path_shaped = RewardForLearning(_reward("shaping=1.0", "distance=path"), room, 1.0, CLEARANCE)
    path = RewardForLearning(_reward("distance=path"), room, gamma=1.0, clearance_m=CLEARANCE)
    shaping_term = path_shaped(0.0, before, after, False) - path(0.0, before, after, False)
    assert straight(0.0, before, after, False) < 0 < shaping_term
    # the path's shaping term is the drop in path distance: the 0.2 m driven, projected on the way to the inner
    # block's corner, where the shortest path turns
    toward_corner = (3.5 - 1.75) / math.dist((0.8, 3.5), (1.75, 1.75))
    assert shaping_term == pytest.approx(0.2 * toward_corner, abs=0.02)


def test_a_shaping_distance_that_does_not_exist_is_refused():
    with pytest.raises(ValueError, match="distance must be one of euclidean, path"):
        RewardForLearning(_reward("shaping=1.0", "distance=manhattan"), load_room("u_shape"), 0.99, CLEARANCE)


def test_the_shaping_distance_is_part_of_a_runs_identity():
    from srlcli.config import compose_config
    from srlcli.runs import config_identity

    plain = config_identity(compose_config("train_rl", ["state=gt"]), ())
    assert plain["rl"]["reward"] == {"collision": "thesis", "shaping": 0.0, "distance": "euclidean"}
    shaped = config_identity(compose_config("train_rl", ["state=gt", "rl.reward.shaping=1"]), ())
    assert shaped["rl"]["reward"] == {"collision": "thesis", "shaping": 1.0, "distance": "euclidean"}
    path = config_identity(compose_config("train_rl", ["state=gt", "rl.reward.shaping=1",
                                                       "rl.reward.distance=path"]), ())
    assert path["rl"]["reward"]["distance"] == "path"


def test_the_path_distance_replaces_the_straight_line_in_eq_4_3s_step_reward_and_leaves_the_ends_alone():
    room = load_room("detour")
    target, a = room.targets[0], room.reward.a
    learn = RewardForLearning(_reward("distance=path"), room, gamma=0.99, clearance_m=CLEARANCE)
    path = PathDistance(room, CLEARANCE + PATH_MARGIN_M)  # the path keeps a margin beyond the collision distance
    start, near_wall = _info(-1.3, -1.1, target), _info(-1.8, -0.35, target)  # the divider's near side, west
    for info in (start, near_wall, {**near_wall, "outcome": "timeout"}):
        x, y = info["pose"][:2]
        assert learn(-9.0, start, info, False) == pytest.approx(1 - math.exp(a * path(x, y, target)))
    # eq. 4.3's straight line makes the divider's near side better than the start; along the path it is worse
    assert 1 - math.exp(a * math.dist((-1.8, -0.35), target)) > 1 - math.exp(a * math.dist((-1.3, -1.1), target))
    assert learn(0.0, start, near_wall, False) < learn(0.0, start, start, False)
    assert learn(-20.0, start, {**near_wall, "outcome": "collision"}, True) == -20.0  # -r_t as in eq. 4.3
    assert learn(20.0, start, {**near_wall, "outcome": "target"}, True) == 20.0


def test_calibrate_names_how_far_round_the_walls_the_target_is():
    from srlcli.calibrate import start_to_target
    from srlcli.config import compose_config
    from srlcli.schema import CalibrateConfig, to_object

    def distances(room: str) -> tuple[float, float]:
        return start_to_target(to_object(compose_config("calibrate", [f"env={room}"]), CalibrateConfig))

    straight, path = distances("small_square")  # nothing between start and target
    assert path == pytest.approx(straight, rel=0.03)
    straight, path = distances("detour")
    assert straight == pytest.approx(2.2) and path > 2 * straight


def test_a_target_the_robot_cannot_reach_is_refused_before_anything_runs():
    from srlcli.errors import ConfigError
    from srlcli.schema import validate_env

    # the small square's east wall has its face at x = 1.2: the robot's centre stays 0.26 m from it, and a target
    # is hit within 0.25 m, so a target less than 0.01 m from the face (or in the wall) is never hit
    with pytest.raises(ConfigError, match=r"targets\[0\]=\(1.22, 0\) is inside env.walls\[1\].*move the target"):
        validate_env(load_room("small_square", ["targets=[[1.22,0.0]]"]), load_robot())
    with pytest.raises(ConfigError, match=r"targets\[0\]=\(1.197, 0\) is 0.00 m from env.walls\[1\]"):
        validate_env(load_room("small_square", ["targets=[[1.197,0.0]]"]), load_robot())
    validate_env(load_room("small_square", ["targets=[[1.15,0.0]]"]), load_robot())  # 0.05 m from it: reachable


# The small square (inner faces at +-1.2 m) cut in two by a partition at x = 0 with one gap, from y = low to
# y = high; start (-0.6, -0.6) and target (0.6, -0.6) lie on either side, 1.2 m apart, far below the gap.
GAP_ROOM_START, GAP_ROOM_TARGET = (-0.6, -0.6), (0.6, -0.6)


def _gap_room(low: float, high: float):
    room = load_room("small_square")
    room.start.x, room.start.y = GAP_ROOM_START
    room.targets = [list(GAP_ROOM_TARGET)]
    room.blocks = [BlockConfig(center=[0.0, (low - 1.25) / 2], size_m=[0.1, low + 1.25, 1.0], color=[0.5, 0.5, 0.5]),
                   BlockConfig(center=[0.0, (high + 1.25) / 2], size_m=[0.1, 1.25 - high, 1.0],
                               color=[0.5, 0.5, 0.5])]
    return room


def _gap_room_yaml(low: float, high: float) -> str:
    """``_gap_room`` as a room file of the user's own (``gap_room``)."""
    room = _gap_room(low, high)
    room.name = "gap_room"
    return OmegaConf.to_yaml(OmegaConf.structured(room))


def test_where_the_paths_margin_closes_the_only_passage_the_path_keeps_a_narrower_one_and_goes_through_it():
    room = _gap_room(0.2, 1.0)  # a 0.8 m gap: the robot fits (2 x 0.26 m), the full margin's path not (2 x 0.46)
    assert not PathDistance(room, CLEARANCE + PATH_MARGIN_M).joined(*GAP_ROOM_START, GAP_ROOM_TARGET)
    paths = robot_paths(room, CLEARANCE)
    assert path_margin(paths, CLEARANCE) == pytest.approx(0.1)  # the largest that leaves 0.8 m open (2 x 0.36)
    assert paths.joined(*GAP_ROOM_START, GAP_ROOM_TARGET)
    d = paths(*GAP_ROOM_START, GAP_ROOM_TARGET)
    # through the gap: every way crosses x = 0 at y >= 0.2 plus the clearance; a polyline through the gap's middle
    # that keeps 0.4 m from the partition bounds it above (plus the grid's 3%); the straight line is 1.2 m
    lower = _polyline(GAP_ROOM_START, (0.0, 0.2 + paths.clearance_m), GAP_ROOM_TARGET)
    upper = _polyline(GAP_ROOM_START, (-0.45, 0.2), (-0.4, 0.6), (0.4, 0.6), (0.45, 0.2), GAP_ROOM_TARGET)
    assert lower <= d <= 1.03 * upper
    assert d > 2 * math.dist(GAP_ROOM_START, GAP_ROOM_TARGET)


def test_a_room_whose_only_passage_is_narrower_than_the_robot_is_refused_by_the_path_options():
    room = _gap_room(0.4, 0.8)  # 0.4 m: less than twice the collision distance
    with pytest.raises(ConfigError, match=r"no way from the room's start \(-0.6, -0.6\) to its target \(0.6, -0.6\)"):
        robot_paths(room, CLEARANCE)


@pytest.mark.parametrize("name", ["small_square", "l_shape", "l_shape_original", "large_square", "u_shape",
                                  "detour", "t_maze", "square_obstacle", "large_square_cones"])
def test_every_shipped_rooms_path_keeps_the_full_margin(name):
    # so the runs of the shipped rooms follow the path they always did
    room = load_room(name)
    for target in range(len(room.targets)):
        assert path_margin(robot_paths(load_room(name, [f"target={target}"]), CLEARANCE), CLEARANCE) == PATH_MARGIN_M


@pytest.mark.slow
def test_train_rl_and_calibrate_refuse_a_room_with_no_way_through_before_writing_anything(srl, tmp_path):
    rooms = tmp_path / "rooms/env"
    rooms.mkdir(parents=True)
    (rooms / "gap_room.yaml").write_text(_gap_room_yaml(0.4, 0.8))
    search = f"hydra.searchpath=[file://{tmp_path / 'rooms'}]"
    for command in (("train-rl", "state=gt", "rl.reward.distance=path"), ("calibrate", "seeds=[0]")):
        proc = srl(*command, search, "env=gap_room", cwd=tmp_path)
        assert proc.returncode == 2, proc.stderr
        line = proc.stderr.strip()
        assert "\n" not in line and "no way from the room's start (-0.6, -0.6) to its target (0.6, -0.6)" in line
        assert "widen the passage" in line
        assert not (tmp_path / "outputs").exists() or not any(p.is_file() for p in (tmp_path / "outputs").rglob("*"))
    # the same room with a 0.8 m gap runs, on the narrower path, and says so
    (rooms / "gap_room.yaml").write_text(_gap_room_yaml(0.2, 1.0))
    proc = srl("train-rl", "state=gt", "rl.reward.distance=path", search, "env=gap_room", "rl.episodes=2",
               "env.max_steps=5", "rl.batch_size=4", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert "the path distance keeps 0.1 m beyond robot.collision_distance_m from walls and blocks, not 0.2 m" \
        in proc.stderr
    proc = srl("calibrate", "seeds=[0]", search, "env=gap_room", "rl.episodes=2", "env.max_steps=5",
               "rl.batch_size=4", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    page = (tmp_path / "outputs/gap_room/calibrate/default/calibration.md").read_text()
    assert "The learner's path options keep 0.1 m beyond the collision distance from walls and blocks here" in page


DOCS_ROOMS = Path(__file__).parents[1] / "docs/rooms"


@pytest.mark.parametrize("name", sorted(p.stem for p in (DOCS_ROOMS / "env").glob("*.yaml")))
def test_the_rooms_of_other_shapes_in_docs_build_and_put_a_wall_in_the_way(name):
    from srlcli.config import compose_config
    from srlcli.schema import CalibrateConfig, to_object, validate_calibrate
    from srlcli.sim.env import NavigationEnv

    c = to_object(compose_config("calibrate", [f"hydra.searchpath=[file://{DOCS_ROOMS}]", f"env={name}"]),
                  CalibrateConfig)
    validate_calibrate(c)  # a start clear of walls and blocks, targets the robot can reach
    assert c.env.name == name
    env = NavigationEnv(c.env, c.robot)
    try:
        obs, _ = env.reset(seed=0)
        assert obs["lidar"].min() >= c.robot.collision_distance_m
    finally:
        env.close()
    paths = robot_paths(c.env, c.robot.collision_distance_m)
    assert path_margin(paths, c.robot.collision_distance_m) == PATH_MARGIN_M
    start, target = (c.env.start.x, c.env.start.y), tuple(c.env.targets[0])
    assert paths(*start, target) > 1.15 * math.dist(start, target)  # the way goes round a wall
