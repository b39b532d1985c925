"""`srl calibrate`: a verdict per seed from the episodes of real ground-truth DDPG runs."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from srlcli.analysis.calibration import overall_verdict, seed_score, seed_verdict
from srlcli.calibrate import recommended_command

TINY = ("rl.episodes=6", "env.max_steps=20", "rl.batch_size=16")


def episodes(outcomes: list[str], steps: list[int]) -> pd.DataFrame:
    return pd.DataFrame({"episode": np.arange(1, len(steps) + 1), "outcome": outcomes, "steps": steps})


def test_each_way_of_failing_gets_its_verdict():
    assert seed_verdict(episodes(["timeout"] * 100 + ["target"] * 150, [150] * 100 + [30] * 150))["verdict"] == \
        "solved"
    # the shipped L-shape's first version: searches of ~40 steps became collisions after ~7
    crash = seed_verdict(episodes(["timeout", "collision"] * 50 + ["collision"] * 150, [40] * 100 + [7] * 150))
    assert crash["verdict"] == "learning to crash" and crash["hits_last100"] == 0
    assert crash["mean_steps_first50"] == 40 and crash["mean_steps_last50"] == 7
    wandering = seed_verdict(episodes(["collision"] * 150 + ["timeout"] * 100, [60] * 150 + [150] * 100))
    assert wandering["verdict"] == "timing out" and wandering["timeout_share_last50"] == 1.0
    # 5 hits in episodes 151-200, 40 in 201-250: learning, too late for 90 in the last 100
    late = ["collision"] * 150 + ["target"] * 5 + ["collision"] * 45 + ["target"] * 40 + ["collision"] * 10
    improving = seed_verdict(episodes(late, [60] * 250))
    assert improving["verdict"] == "still improving" and improving["hit_trend_last50"] == 35
    assert seed_verdict(episodes(["collision"] * 250, [60] * 250))["verdict"] == "not learned"
    # 88 of the last 100, no better than the 50 before: the way is known but not held
    held = ["collision"] * 150 + (["target"] * 22 + ["collision"] * 3) * 4
    assert seed_verdict(episodes(held, [60] * 250))["verdict"] == "unreliable"
    assert overall_verdict(["solved", "solved"], [100, 95])[0] == "solved"
    failing = ["solved", "learning to crash", "learning to crash", "timing out"]
    assert overall_verdict(failing, [100, 0, 3, 0])[0] == "learning to crash"
    assert overall_verdict(["timing out", "learning to crash"], [0, 0])[0] == "learning to crash"  # a tie: the worse


def test_a_room_is_judged_by_the_iqm_over_seeds_not_by_every_seed():
    # five seeds, one of them lost: the IQM (the mean of the middle three) is 100, so the room is solved
    verdict, estimate = overall_verdict(["solved"] * 4 + ["learning to crash"], [100, 100, 95, 100, 0])
    assert verdict == "solved" and estimate.point == pytest.approx((100 + 100 + 95) / 3) and estimate.low < 95
    # two of five lost: the middle three are 0, 95, 100, an IQM of 65: not solved, and the failure is named
    verdict, estimate = overall_verdict(["solved"] * 3 + ["timing out"] * 2, [100, 100, 95, 0, 0])
    assert verdict == "timing out" and estimate.point == pytest.approx(65.0)
    # a seed's score: its hits, or its evaluation success in percent where that is higher
    assert seed_score({"hits_last100": 88, "eval_success": 1.0}) == 100.0
    assert seed_score({"hits_last100": 88, "eval_success": None}) == 88.0
    assert seed_score({"hits_last100": 97, "eval_success": 0.0}) == 97.0
    with pytest.raises(ValueError, match="a verdict and a score per seed"):
        overall_verdict(["solved"], [])


def test_the_suggested_command_keeps_the_room_and_swaps_in_the_recommended_learner():
    overrides = ["env=my_room", "hydra.searchpath=[file:///rooms]", "rl.episodes=100", "name=first",
                 "seeds=[0,1,2,3,4]", "rl=td3"]
    assert recommended_command(overrides, "my_room") == ("srl calibrate env=my_room hydra.searchpath=[file:///rooms] "
                                                         "seeds=[0,1,2,3,4] rl=recommended name=recommended")
    assert recommended_command(None, "u_shape") == "srl calibrate env=u_shape rl=recommended name=recommended"


def test_the_evaluation_episodes_decide_a_verdict_the_training_episodes_misread():
    # 88 of the last 100 training episodes hit (noise, or a curriculum's last starts), yet the deterministic policy
    # reaches the target from the room's start in 10 of 10: solved
    held = ["collision"] * 150 + (["target"] * 22 + ["collision"] * 3) * 4
    evaluation = pd.DataFrame({"after": [125, 250], "success": [0.4, 1.0]})
    solved = seed_verdict(episodes(held, [60] * 250), evaluation=evaluation)
    assert solved["verdict"] == "solved" and solved["eval_success"] == 1.0
    assert seed_verdict(episodes(held, [60] * 250))["verdict"] == "unreliable"  # without them, as before
    # an evaluation that rose by 0.3 since the one before: still improving, whatever the training episodes say
    rising = seed_verdict(episodes(["collision"] * 250, [60] * 250),
                          evaluation=pd.DataFrame({"after": [200, 250], "success": [0.2, 0.5]}))
    assert rising["verdict"] == "still improving" and rising["eval_success"] == 0.5


def test_under_a_start_curriculum_the_crash_verdict_compares_with_the_shortest_drive():
    # the curriculum's first episodes end at the target after 5 steps; from the room's start every episode then
    # crashes after 7, where the shortest drive to the target takes 27.5 steps
    run = episodes(["target"] * 150 + ["collision"] * 100, [5] * 150 + [7] * 100)
    assert seed_verdict(run)["verdict"] == "not learned"  # the first episodes were as short: no collapse seen
    crash = seed_verdict(run, crash_baseline_steps=27.5)
    assert crash["verdict"] == "learning to crash"
    assert crash["crash_baseline"] == "shortest path" and crash["crash_baseline_steps"] == 27.5


@pytest.mark.slow
def test_calibrate_runs_ground_truth_ddpg_per_seed_and_writes_its_verdicts(srl, tmp_path):
    proc = srl("calibrate", "seeds=[0,1]", *TINY, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    out = tmp_path / "outputs/small_square/calibrate/default"
    rows = pd.read_csv(out / "calibration.csv")
    assert rows["seed"].tolist() == [0, 1] and rows["episodes"].tolist() == [6, 6]
    for _, r in rows.iterrows():  # each verdict agrees with the run's own episodes
        run = pd.read_csv(tmp_path / r["run"] / "episodes.csv")
        assert r["verdict"] == seed_verdict(run)["verdict"]
        assert r["collisions"] + r["timeouts"] + r["targets"] == 6
    md = (out / "calibration.md").read_text()
    assert md.startswith("# Calibration of small_square on ground truth") and "| 0 | " in md and "| 1 | " in md
    assert "n = 2 seeds" in md and "with 3 seeds or fewer the percentile interval is their min-max" in md
    # 6 episodes solve nothing: the suggestion is the recommended setting, as a command for this room and seeds
    assert "`srl calibrate seeds=[0,1] env.max_steps=20 rl=recommended name=recommended`" in md
    for figure in ("episode_lengths.png", "visited_seed0.png", "visited_seed1.png"):
        assert (out / figure).read_bytes()[:4] == b"\x89PNG"
    assert "calibrate small_square: seed 1:" in proc.stderr
    # the runs live with the calibration: a changed room is another calibration, never a clash with the first
    other = srl("calibrate", "seeds=[0]", *TINY, "env.target_radius_m=0.4", "name=radius", cwd=tmp_path)
    assert other.returncode == 0, other.stderr
    assert (tmp_path / "outputs/small_square/calibrate/radius/calibration.csv").exists()
    bad = srl("calibrate", "seeds=[]", cwd=tmp_path)
    assert bad.returncode == 2 and "name at least one seed" in bad.stderr and "\n" not in bad.stderr.strip()
    # a room of the user's own, on a search path: the page's command and its suggestion keep the search path
    rooms = tmp_path / "rooms/env"
    rooms.mkdir(parents=True)
    room = (Path(__file__).parents[1] / "conf/env/small_square.yaml").read_text()
    (rooms / "my_square.yaml").write_text(room.replace("name: small_square", "name: my_square"))
    search = f"hydra.searchpath=[file://{tmp_path / 'rooms'}]"
    mine = srl("calibrate", search, "env=my_square", "seeds=[0]", *TINY, cwd=tmp_path)
    assert mine.returncode == 0, mine.stderr
    md = (tmp_path / "outputs/my_square/calibrate/default/calibration.md").read_text()
    assert f"Made by `srl calibrate {search} env=my_square seeds=[0] {' '.join(TINY)}`" in md
    assert f"`srl calibrate {search} env=my_square seeds=[0] env.max_steps=20 rl=recommended name=recommended`" in md
    # and so does the terminal's line (the search path's [..] printed as text, not taken for markup)
    assert f"`srl calibrate {search} env=my_square seeds=[0] env.max_steps=20 rl=recommended name=recommended`" in (
        " ".join(mine.stderr.split()))


def test_the_readme_and_the_help_name_the_verdicts_the_code_gives():
    from pathlib import Path

    from srlcli.analysis.calibration import VERDICTS
    from srlcli.cli import COMMANDS

    readme = (Path(__file__).parents[1] / "README.md").read_text()
    row = next(line for line in readme.splitlines() if line.startswith("| `srl calibrate`"))
    for verdict in VERDICTS:
        assert verdict in row, f"README's calibrate row lacks the verdict {verdict!r}"
        assert verdict in COMMANDS["calibrate"].summary, f"`srl --help` lacks the verdict {verdict!r}"


@pytest.mark.slow
def test_a_gated_curriculum_that_stopped_short_of_the_start_is_named_with_a_longer_budget(srl, tmp_path):
    # 6 episodes, the first 3 under a curriculum gated at 0.8: fewer than a level's window of 10 episodes, so it
    # never leaves its first level (the level read back from the outcomes is the curriculum's own: test_curriculum)
    gated = ("rl.start_curriculum=3", "rl.curriculum_gate=0.8")
    proc = srl("calibrate", "seeds=[0]", *TINY, *gated, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    md = (tmp_path / "outputs/small_square/calibrate/default/calibration.md").read_text()
    assert "(curriculum level 1 of 10) |" in md
    assert ("the gated start curriculum stopped short of the room's start in 1 of the 1 seeds not solved (level 1 "
            "of 10 after its 3 episodes)") in md
    longer = ("`srl calibrate seeds=[0] env.max_steps=20 rl.batch_size=16 rl.curriculum_gate=0.8 rl.episodes=12 "
              "rl.start_curriculum=6 name=default_longer`")
    assert longer in md and longer in " ".join(proc.stderr.split())


def test_a_wall_on_the_straight_line_is_blamed_on_eq_4_3_only_under_a_learner_that_uses_it():
    # eq. 4.3's step reward falls with the straight-line distance: a learner on the path distance
    # (rl.reward.distance=path, as rl=recommended) is not pulled toward the wall's near side
    from srlcli.calibrate import _suggestion
    from srlcli.config import compose_config
    from srlcli.schema import CalibrateConfig, to_object

    not_learned = {0: {"verdict": "not learned", "curriculum_level": 11}}  # a curriculum that finished, if any
    for rl, blamed in (("ddpg", True), ("recommended", False)):
        c = to_object(compose_config("calibrate", [f"rl={rl}"]), CalibrateConfig)
        text = _suggestion(c, "not learned", not_learned, straight=4.8, path=7.5)
        assert ("here a wall stands on the straight line (7.5 m round it against 4.8 m straight)" in text) is blamed, rl
