"""The reverse start curriculum (rl.start_curriculum): where its episodes start, and that it ends at the room's
own start before the episodes hits are counted over."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from srlcli.config import compose_config, load_robot, load_room
from srlcli.rl.curriculum import BAND_M, HEADING_NOISE_RAD, LEVELS, WINDOW, StartCurriculum, shortest_drive_steps
from srlcli.rl.reward import PATH_MARGIN_M, robot_paths
from srlcli.sim.geodesic import PathDistance

CLEARANCE = load_robot().collision_distance_m


@pytest.mark.parametrize("name", ["u_shape", "detour", "l_shape_original"])
def test_curriculum_starts_move_back_along_the_path_heading_down_it(name):
    room = load_room(name)
    target = room.targets[room.target]
    path = PathDistance(room, CLEARANCE + PATH_MARGIN_M)
    full = path(room.start.x, room.start.y, target)
    curriculum = StartCurriculum(room, 10, robot_paths(room, CLEARANCE))
    rng = np.random.default_rng(0)
    for episode in range(1, 11):
        x, y, theta = curriculum.start(episode, rng)
        goal = max(full * episode / 10, room.target_radius_m + 0.1 + BAND_M)
        d = path(x, y, target)
        assert goal - BAND_M - 0.03 <= d <= goal + 0.03  # within the band (bilinear lookup off the cell centres)
        assert math.dist((x, y), target) > room.target_radius_m  # never inside the target circle
        assert -math.pi <= theta <= math.pi
        # down the path give or take 45 degrees: the heading is within that (and the grid's 20 degrees) of the
        # direction whose 0.1 m drive shortens the way to the target most, found by trying 72 directions
        angles = np.linspace(-math.pi, math.pi, 72, endpoint=False)
        best = max(angles, key=lambda a: d - path(x + 0.1 * math.cos(a), y + 0.1 * math.sin(a), target))
        off = abs(math.atan2(math.sin(theta - best), math.cos(theta - best)))
        assert off <= HEADING_NOISE_RAD + math.radians(20)
    assert curriculum.start(11, rng) is None  # then the room's own start


def test_a_gated_curriculum_moves_back_a_level_only_after_enough_hits_at_this_one():
    room = load_room("detour")
    target = room.targets[room.target]
    path = PathDistance(room, CLEARANCE + PATH_MARGIN_M)
    full = path(room.start.x, room.start.y, target)
    curriculum = StartCurriculum(room, 200, robot_paths(room, CLEARANCE), gate=0.8)
    hit, miss = "target", "collision"
    assert curriculum.level([]) == 1
    assert curriculum.level([hit] * (WINDOW - 1)) == 1  # a level lasts at least WINDOW episodes
    assert curriculum.level([hit] * WINDOW) == 2
    assert curriculum.level([miss] * 50) == 1  # without hits the start stays near the target
    assert curriculum.level([hit, miss] * 30) == 1  # 50 % < 80 %
    assert curriculum.level([hit] * WINDOW + [miss] * 3 + [hit] * 7) == 2  # 7 of the last 10
    assert curriculum.level([hit] * WINDOW + [miss] * 3 + [hit] * 8) == 3  # now 8 of the last 10
    rng = np.random.default_rng(0)
    for level in (1, 4, 7, LEVELS):
        outcomes = [hit] * (WINDOW * (level - 1))
        x, y, _ = curriculum.start(len(outcomes) + 1, rng, outcomes)
        goal = max(full * level / LEVELS, room.target_radius_m + 0.1 + BAND_M)
        assert goal - BAND_M - 0.03 <= path(x, y, target) <= goal + 0.03
    done = [hit] * (WINDOW * LEVELS)
    assert curriculum.start(len(done) + 1, rng, done) is None  # every level passed: the room's own start
    assert curriculum.start(201, rng, [miss] * 200) is None  # and after its K episodes in any case
    with pytest.raises(ValueError, match="outcomes"):
        curriculum.start(5, rng)


def test_train_rl_refuses_a_gate_without_a_curriculum_in_one_line(srl, tmp_path):
    proc = srl("train-rl", "state=gt", "rl.curriculum_gate=0.8", cwd=tmp_path)
    assert proc.returncode == 2
    line = proc.stderr.strip()
    assert "\n" not in line and "rl.curriculum_gate" in line and "rl.start_curriculum" in line
    assert not (tmp_path / "outputs").exists()


def test_curriculum_starts_lie_inside_the_room_clear_of_its_walls():
    room = load_room("u_shape")
    curriculum = StartCurriculum(room, 50, robot_paths(room, CLEARANCE))
    rng = np.random.default_rng(1)
    starts = np.array([curriculum.start(e, rng)[:2] for e in range(1, 51)])
    # the U's outer walls are at x in [-0.05, 5.15], y in [-0.05, 4.15]; its inner block spans x in [2.05, 3.05]
    # from y = 2.05 up: a start keeps the collision distance plus the path's margin from each
    keep = CLEARANCE + PATH_MARGIN_M - 0.05  # a cell's width of slack
    assert (starts[:, 0] > -0.05 + keep).all() and (starts[:, 0] < 5.15 - keep).all()
    assert (starts[:, 1] > -0.05 + keep).all() and (starts[:, 1] < 4.15 - keep).all()
    inside_block = (starts[:, 0] > 2.05 - keep) & (starts[:, 0] < 3.05 + keep) & (starts[:, 1] > 2.05 - keep)
    assert not inside_block.any()
    # the starts spread from the east arm (near the target) round the bottom into the west arm
    assert starts[:5, 0].min() > 3.05 and starts[-5:, 0].max() < 2.05


def test_the_env_starts_where_a_reset_option_says(make_env):
    env = make_env("u_shape")
    _, info = env.reset(seed=0, options={"start": (4.2, 1.0, 0.5)})
    assert np.allclose(info["pose"], [4.2, 1.0, 0.5], atol=1e-6)
    _, info = env.reset()
    room = env.room
    assert np.allclose(info["pose"], [room.start.x, room.start.y, room.start.theta_rad], atol=1e-6)


TINY = ("state=gt", "env=u_shape", "rl.episodes=6", "env.max_steps=3", "rl.batch_size=4", "device=cpu")


def _first_poses(run) -> np.ndarray:
    traj = np.load(run / "trajectories.npz")
    first = np.r_[True, np.diff(traj["episode"]) != 0]
    return traj["pose"][first]


@pytest.mark.slow
def test_train_rl_plays_the_curriculum_then_the_rooms_start(srl, tmp_path):
    room = load_room("u_shape")
    start = np.array([room.start.x, room.start.y, room.start.theta_rad])
    proc = srl("train-rl", *TINY, "rl.start_curriculum=3", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    poses = _first_poses(tmp_path / "outputs/u_shape/rl/gt-target0-seed0")
    assert len(poses) == 6
    assert not np.isclose(poses[:3], start, atol=1e-3).all(axis=1).any()  # the curriculum's starts
    assert np.allclose(poses[3:], start, atol=1e-6)  # then the room's own
    # nearer the target first
    target = np.asarray(room.targets[0])
    near = np.linalg.norm(poses[:3, :2] - target, axis=1)
    assert near[0] < np.linalg.norm(start[:2] - target)
    proc = srl("train-rl", *TINY, "rl.start_curriculum=0", "seed=1", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert np.allclose(_first_poses(tmp_path / "outputs/u_shape/rl/gt-target0-seed1"), start, atol=1e-6)
    # the crash check of the curriculum's run compares with the shortest drive, the other with its first episodes
    for seed, baseline in ((0, "shortest path"), (1, "first episodes")):
        proc = srl("evaluate", "what=rl", "state=gt", "env=u_shape", f"seed={seed}", cwd=tmp_path)
        assert proc.returncode == 0, proc.stderr
        metrics = json.loads((tmp_path / f"outputs/u_shape/rl/gt-target0-seed{seed}/metrics.json").read_text())
        assert metrics["crash_optimum"]["baseline"] == baseline


def test_the_shortest_drive_is_the_path_round_the_walls_at_full_speed():
    # u_shape: 3.5 m from start to target in a straight line through the inner block, about 5.5 m along the
    # corridor; at 0.2 m/s for 1 s a step that is about 27.5 steps, more than the straight line's 17.5
    room = load_room("u_shape")
    steps = shortest_drive_steps(room, robot_paths(room, CLEARANCE))
    assert 26 < steps < 30
    room = load_room("u_shape", ["action.v_max_mps=0.1"])
    assert shortest_drive_steps(room, robot_paths(room, CLEARANCE)) == pytest.approx(2 * steps)


def test_a_curriculum_reaching_into_the_counted_episodes_is_refused(srl, tmp_path):
    proc = srl("train-rl", "state=gt", "rl.start_curriculum=200", cwd=tmp_path)
    assert proc.returncode == 2
    line = proc.stderr.strip().splitlines()[-1]
    assert "rl.start_curriculum" in line and "[0, 150]" in line
    assert not (tmp_path / "outputs").exists() or not any((tmp_path / "outputs").rglob("*.pt"))


def test_the_curriculum_is_part_of_a_runs_identity_and_named_by_its_job_variant():
    from srlcli.runs import config_identity
    from srlcli.schema import SweepConfig, to_object
    from srlcli.sweep import job_variant

    plain = config_identity(compose_config("train_rl", ["state=gt"]), ())
    assert plain["rl"]["start_curriculum"] == 0 and job_variant(
        to_object(compose_config("sweep", ["state=gt"]), SweepConfig)) == ""
    assert config_identity(compose_config("train_rl", ["state=gt", "rl.start_curriculum=150"]),
                           ())["rl"]["start_curriculum"] == 150
    variant = job_variant(to_object(compose_config("sweep", ["state=gt", "rl.start_curriculum=150"]), SweepConfig))
    assert variant == "start_curriculum=150"
    assert plain["rl"]["curriculum_gate"] == 0.0
    gated = ["state=gt", "rl.start_curriculum=150", "rl.curriculum_gate=0.8"]
    assert config_identity(compose_config("train_rl", gated), ())["rl"]["curriculum_gate"] == 0.8
    variant = job_variant(to_object(compose_config("sweep", gated), SweepConfig))
    assert variant == "start_curriculum=150 curriculum_gate=0.8"


def test_in_a_room_that_draws_its_target_each_curriculum_episode_walks_back_from_its_own_target():
    """t_maze: the curriculum draws the episode's target from the loop's generator, both arms in turn, and
    starts along the path to that one; a room with one target draws nothing for it."""
    room = load_room("t_maze")
    path = PathDistance(room, CLEARANCE + PATH_MARGIN_M)
    curriculum = StartCurriculum(room, 10, robot_paths(room, CLEARANCE))
    rng = np.random.default_rng(0)
    drawn = []
    for episode in range(1, 11):
        target = curriculum.target(episode, rng)
        drawn.append(target)
        x, y, _ = curriculum.start(episode, rng, target=target)
        own, other = (tuple(room.targets[i]) for i in (target, 1 - target))
        full = path(room.start.x, room.start.y, own)
        goal = max(full * episode / 10, room.target_radius_m + 0.1 + BAND_M)
        assert goal - BAND_M - 0.03 <= path(x, y, own) <= goal + 0.03  # along its own target's path
        if episode <= 3:  # early on, in that target's arm: far from the other one
            assert path(x, y, other) > full
    assert set(drawn) == {0, 1}
    assert curriculum.target(11, rng) is None and curriculum.start(11, rng) is None
    with pytest.raises(ValueError, match="episode's target"):
        curriculum.start(1, rng)  # a drawing room's start needs the episode's target
    single = StartCurriculum(load_room("u_shape"), 10, robot_paths(load_room("u_shape"), CLEARANCE))
    before = rng.bit_generator.state
    assert single.target(1, rng) is None and rng.bit_generator.state == before  # the draws stay as they were
    with pytest.raises(ValueError, match="one target takes none"):
        single.start(1, rng, target=0)

