"""`srl report`: IQM, bootstrap intervals and P(X > Y) over seeds from sweep folders, checked by hand."""

from __future__ import annotations

import itertools
import json
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from srlcli import NUMERICS_VERSION
from srlcli.analysis.statistics import improvement_interval, iqm, iqm_interval, mean_band, nested_iqm_interval
from srlcli.analysis.thesis import thesis_result

COMMIT = "0123456789abcdef0123456789abcdef01234567"
# (room, state, hits of seeds 0..n-1): set 3 in the large square is the thesis's 98 with one seed failing
LARGE_SET3 = [98, 100, 0, 84, 95]
LARGE_SET1 = [67, 60, 80]
SMALL_SET1 = [100, 100, 100]


def job_record(env: str, state: str, seed: int, commit: str = COMMIT, overrides: tuple[str, ...] = (),
               numerics: int = NUMERICS_VERSION) -> dict:
    """A finished job's record as `srl sweep -m` writes it, for the real sweep config of ``env`` and ``state``
    (its identity and config composed as a job's are), with no metrics yet."""
    from srlcli.config import compose_config
    from srlcli.runs.records import job_identity

    choice = "state=gt" if state == "gt" else f"priors={state}"
    cfg = compose_config("sweep", [f"env={env}", choice, f"seed={seed}", *overrides])
    gt = state == "gt"
    config, digest = job_identity(cfg, ["train_rl", "evaluate"] if gt else list(cfg.stages), gt)
    return {"env": env, "target": 0, "state": state, "encoder": "" if gt else "early_fusion", "online": False,
            "variant": "standardized" if "state=srl_standardized" in overrides else "", "seed": seed,
            "status": "ok", "seconds": 60.0, "identity": digest, "config": config,
            "provenance": {"commit": commit, "machine": "test", "numerics_version": numerics}}


def make_sweep(folder: Path, runs: list[tuple[str, str, list[int]]], commit: str = COMMIT,
               episodes: bool = False, crashing: tuple[tuple[str, str, int], ...] = (), first_seed: int = 0,
               overrides: tuple[str, ...] = (), numerics: int = NUMERICS_VERSION) -> Path:
    """A sweep folder as `srl sweep -m` leaves it: <n>/job.json per job and sweep.json, with known hits."""
    from srlcli.runs import file_sha256

    records = []
    for env, state, hits in runs:
        for seed, h in enumerate(hits, start=first_seed):
            record = {**job_record(env, state, seed, commit, overrides, numerics),
                      "metrics": {"hits_last100": h, "solved_after": 150 + seed if h >= 90 else None,
                                  "gtc_mean": 0.6 + 0.01 * seed, "gtc_x": 0.7, "gtc_y": 0.7, "gtc_theta": 0.4,
                                  "knn_mse": 0.01, "knn_mse_reference": 0.002 + 0.001 * seed}}
            if episodes:
                rl = folder / "rl" / f"{env}-{state}-{seed}"
                rl.mkdir(parents=True)
                crash = (env, state, seed) in crashing  # 250 episodes: searches of 40 steps, then crashes after 5
                pd.DataFrame({"episode": np.arange(1, 251), "reward": np.linspace(-50, 10, 250) + seed,
                              "steps": [40] * 125 + [5 if crash else 20] * 125,
                              "outcome": ["timeout"] * 125 + ["collision" if crash else "target"] * 125}
                             ).to_csv(rl / "episodes.csv", index=False)
                record["rl_run_dir"] = str(rl)
                record["artefacts"] = {"rl_episodes": {"path": str(rl / "episodes.csv"),
                                                       "sha256": file_sha256(rl / "episodes.csv")}}
            records.append(record)
    return write_sweep(folder, records, "srl sweep -m seed=0,1,2", commit)


def write_sweep(folder: Path, records: list[dict], command: str, commit: str = COMMIT) -> Path:
    """``records`` as the job records <n>/job.json of one finished invocation of ``command``, with its sweep.json."""
    for n, record in enumerate(records):
        (folder / str(n)).mkdir(parents=True)
        (folder / str(n) / "job.json").write_text(json.dumps(record))
    (folder / "sweep.json").write_text(json.dumps({"invocations": [
        {"command": command, "commit": commit, "machine": "test", "started": "2026-12-15T10:00:00+00:00",
         "ended": None, "wall_seconds": 600.0, "first_job": 0, "last_job": len(records) - 1}]}))
    return folder


def exact_bootstrap_iqm(values: list[int], confidence: float = 0.95) -> tuple[float, float]:
    """The percentile interval of the IQM over every one of the n^n equally likely resamples (by enumeration)."""
    x = np.asarray(values, dtype=float)
    stats = []
    for idx in itertools.product(range(len(x)), repeat=len(x)):
        s = np.sort(x[list(idx)])
        cut = int(0.25 * len(s))
        stats.append(s[cut:len(s) - cut].mean())
    tail = (1 - confidence) / 2
    return float(np.quantile(stats, tail)), float(np.quantile(stats, 1 - tail))


def test_iqm_is_the_mean_of_the_middle_half():
    assert iqm([98, 100, 0, 84, 95]) == pytest.approx((84 + 95 + 98) / 3)  # 5 runs: drop the lowest and highest
    assert iqm([10, 20, 30, 40]) == pytest.approx(25.0)  # 4 runs: the middle two
    assert iqm([60, 67, 80]) == pytest.approx((60 + 67 + 80) / 3)  # 3 runs: nothing to trim


def test_the_bootstrap_interval_matches_the_exact_bootstrap():
    est = iqm_interval(LARGE_SET3, resamples=20000)
    low, high = exact_bootstrap_iqm(LARGE_SET3)
    assert est.low == pytest.approx(low, abs=3) and est.high == pytest.approx(high, abs=3)
    assert est.low <= est.point <= est.high
    equal = iqm_interval([90, 90, 90])
    assert (equal.point, equal.low, equal.high) == (90, 90, 90)


def test_the_probability_of_improvement_counts_pairs_and_half_ties():
    # against 67, 60, 80: 98, 100, 84 and 95 beat all three, 0 none: 12 of 15 pairs
    assert improvement_interval(LARGE_SET3, LARGE_SET1).point == pytest.approx(12 / 15)
    assert improvement_interval(LARGE_SET3, [67, 60, 90]).point == pytest.approx(11 / 15)  # 84 < 90
    assert improvement_interval([5, 5], [5, 5]).point == pytest.approx(0.5)
    est = improvement_interval([1, 2, 3], [2, 2, 2])  # 3 > 2 once, 2 = 2 once (a half), 1 < 2: (1 + 0.5) / 3
    assert est.point == pytest.approx(0.5) and 0 <= est.low <= est.high <= 1


def test_the_mean_band_holds_the_mean():
    curves = np.array([[0.0, 1.0, 2.0], [2.0, 3.0, 4.0], [4.0, 5.0, 6.0]])
    mean, low, high = mean_band(curves)
    assert np.allclose(mean, [2, 3, 4]) and (low <= mean).all() and (high >= mean).all()
    assert (low >= curves.min(axis=0)).all() and (high <= curves.max(axis=0)).all()


def test_the_two_level_bootstrap_moves_an_encoders_learner_runs_together():
    # five encoders, three learner runs each, nearly equal within an encoder: the encoders decide the spread
    groups = [np.array([e - 1, e, e + 1.0]) for e in (10, 20, 80, 90, 95)]
    nested = nested_iqm_interval(groups)
    flat = iqm_interval(np.concatenate(groups))
    assert nested.point == pytest.approx(iqm(np.concatenate(groups)))  # the IQM of all 15 runs
    assert nested.low < flat.low - 10 and nested.high > flat.high  # 15 runs are not 15 encoders
    # a resample draws whole encoders: with two encoders of 0 and 100 every run, both of one happen a quarter
    # of the time, so the 95% interval reaches both ends
    both = nested_iqm_interval([np.zeros(3), np.full(3, 100.0)])
    assert (both.point, both.low, both.high) == (50.0, 0.0, 100.0)
    uneven = nested_iqm_interval([np.array([100.0, 98.0]), np.array([43.0, 0.0, 100.0]), np.array([100.0])])
    assert uneven.point == pytest.approx(iqm([100, 98, 43, 0, 100, 100])) and uneven.low <= uneven.point
    with pytest.raises(ValueError, match="non-empty"):
        nested_iqm_interval([np.array([1.0]), np.array([])])


def test_learner_runs_on_each_encoder_are_counted_as_encoders_times_runs(srl, tmp_path):
    hits = {0: [100, 96, 98], 1: [40, 100, 0], 2: [100, 100, 100], 3: [92, 95, 90], 4: [0, 10, 5]}
    records = [{**job_record("large_square", "set3", seed), "rl_seed": k, "metrics": {"hits_last100": h}}
               for seed, runs in hits.items() for k, h in enumerate(runs)]
    folder = write_sweep(tmp_path / "sweep", records, "srl sweep -m priors=set3 seed=0,1,2,3,4 rl.seed=0,1,2")
    proc = srl("report", f"sweeps=[{folder}]", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    row = pd.read_csv(tmp_path / "outputs/report/report/report.csv").iloc[0]
    expected = nested_iqm_interval([np.array(v, dtype=float) for v in hits.values()], resamples=10000, seed=0)
    assert (row["seeds"], row["encoders"], str(row["learner_runs"])) == (15, 5, "3")
    assert row["hits_iqm"] == pytest.approx(expected.point) and row["ci_low"] == pytest.approx(expected.low)
    assert row["ci_high"] == pytest.approx(expected.high)
    md = (tmp_path / "outputs/report/report/report.md").read_text()
    grouped = "| 5 × 3 | 100 96 98 / 40 100 0 / 100 100 100 / 92 95 90 / 0 10 5 |"
    assert f"| large_square | 0 | set3 (early_fusion) {grouped}" in md and "two-level bootstrap" in md
    # the thesis: set 3 solves the large square (98); here the interval is undecided and holds 98
    assert row["verdict"] == "undecided" and row["agrees"] == "yes"


def test_a_sweep_still_running_when_its_runs_were_recorded_says_so(srl, tmp_path):
    sweep = make_sweep(tmp_path / "sweep", [("small_square", "set1", SMALL_SET1)])
    invocations = json.loads((sweep / "sweep.json").read_text())
    invocations["invocations"][0].update(ended=None, wall_seconds=None, last_job=None)  # as a running sweep has it
    (sweep / "sweep.json").write_text(json.dumps(invocations))
    proc = srl("report", f"sweeps=[{sweep}]", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    md = (tmp_path / "outputs/report/report/report.md").read_text()
    assert "| 3 min of jobs (running when its runs were recorded) | 3 / 0 /" in md


def test_an_undecided_row_whose_iqm_is_across_the_bar_from_the_thesis_says_so(srl, tmp_path):
    # large square, set 1: the thesis says not solved; an IQM of 98.3 with one seed at 0 is undecided, on the
    # other side of the bar
    sweep = make_sweep(tmp_path / "sweep", [("large_square", "set1", [100, 100, 95, 100, 0])])
    proc = srl("report", f"sweeps=[{sweep}]", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    row = pd.read_csv(tmp_path / "outputs/report/report/report.csv").iloc[0]
    assert row["verdict"] == "undecided" and row["agrees"] == "undecided, the IQM differs"


def _thesis_text() -> str:
    """The thesis itself (the project's seed document): $SRL_THESIS, else shared/seed/ beside the checkout."""
    import os

    root = Path(__file__).resolve().parents[1]
    candidates = [Path(os.environ["SRL_THESIS"])] if os.environ.get("SRL_THESIS") else []
    for folder in (root.parent / "shared" / "seed", Path("/work/shared/seed")):
        candidates += sorted(folder.glob("*.txt"))
    found = next((c for c in candidates if c.is_file()), None)
    assert found is not None, "the thesis text is not found: set SRL_THESIS to its .txt (shared/seed/ of the project)"
    return found.read_text()


def _section_of(text: str, phrase: str) -> str:
    """The number of the last numbered heading before ``phrase`` in the thesis ("5.3.1")."""
    at = text.index(phrase)
    headings = re.findall(r"^#+ \**(\d+(?:\.\d+)+)", text[:at], flags=re.M)
    return headings[-1]


def test_the_thesis_numbers_and_their_sections_are_read_from_the_thesis_itself():
    text = _thesis_text()
    cases = [  # (phrase and the number in it, what thesis_result gives for it)
        (r"non-recurrent state representation reaches the target (\d+) times", ("large_square", 0, "set3", "")),
        (r"recurrent state representation allows the policy to reach the target (\d+) times",
         ("large_square", 0, "set3_recurrent", "recurrent")),
        (r"reached only (\d+) and \d+ times for the non-recurrent", ("large_square", 1, "set3", "")),
        (r"reached only \d+ and (\d+) times for the non-recurrent", ("large_square", 1, "set3_recurrent", "recurrent")),
        (r"environment with visual feature reaches the target (\d+) times", ("large_square_feature", 1, "set3", "")),
        (r"The recurrent based policy reaches the target location (\d+) out of 100",
         ("l_shape_one_color", 0, "set3_recurrent", "recurrent_window")),
        (r"the robot reaches the target (\d+) times, of which", ("l_shape_one_color", 0, "set3", "early_fusion")),
    ]
    for pattern, (env, target, state, encoder) in cases:
        match = re.search(pattern, text)
        assert match, pattern
        result = thesis_result(env, target, state, encoder)
        assert result.hits == int(match.group(1)), (pattern, result)
        # the sections the page cites include the one the sentence stands in
        cited = re.findall(r"\d+(?:\.\d+)+", result.source)
        assert _section_of(text, match.group(0)) in cited, (pattern, result.source)
    # "only two times" is in words; the ground-truth baseline is section 5.1, its heading in the text
    assert "reaches the target only two times in these 100 episodes" in text
    assert thesis_result("l_shape_one_color", 0, "set3", "late_fusion").hits == 2
    assert re.search(r"^# 5\.1 Ground truth baseline", text, flags=re.M)
    assert all(thesis_result(room, 0, "gt").source == "5.1" for room in ("small_square", "l_shape", "large_square"))


def test_the_thesis_values_are_the_thesis_text():
    # 5.3 (fig. 5.22a): "In the last 100 episodes, the policy based on the non-recurrent state representation
    # reaches the target 98 times"; 5.4 (fig. 5.28): "reaches the target 80 times, versus 56 times for the
    # standard environment" (the large square's target 2)
    assert thesis_result("large_square", 0, "set3").hits == 98
    assert thesis_result("large_square", 1, "set3").hits == 56
    # RQ1 (5.2): set 1 solves the small square only, set 2 not the large square, sets 3 and 4 every room
    assert thesis_result("small_square", 0, "set1").solved and not thesis_result("l_shape", 0, "set1").solved
    assert not thesis_result("large_square", 0, "set2").solved and thesis_result("l_shape", 0, "set2").solved
    assert all(thesis_result(room, 0, s).solved for room in ("small_square", "l_shape", "large_square")
               for s in ("set3", "set4", "gt"))
    assert thesis_result("large_square", 0, "set3", "recurrent").solved is None  # no RQ1 verdict for it


def test_the_thesis_rq2_values_are_the_thesis_text():
    # 5.3: "the recurrent state representation allows the policy to reach the target 72 times"; target 2
    # "reached only 56 and 50 times for the non-recurrent and recurrent based policies respectively"
    assert thesis_result("large_square", 0, "set3_recurrent", "recurrent_late_fusion_thesis").hits == 72
    assert thesis_result("large_square", 1, "set3_recurrent", "recurrent").hits == 50
    assert thesis_result("large_square", 0, "set3", "late_fusion_thesis").hits == 98
    # 5.3.2: "The non-recurrent state representation policy reaches the target only two times in these 100
    # episodes. The recurrent based policy reaches the target location 50 out of 100 times."; 5.5.3 (the new,
    # early-fusion architecture): "the robot reaches the target 51 times"
    assert thesis_result("l_shape_one_color", 0, "set3", "late_fusion").hits == 2
    assert thesis_result("l_shape_one_color", 0, "set3", "early_fusion").hits == 51
    assert thesis_result("l_shape_one_color", 0, "set3_recurrent", "recurrent_window").hits == 50
    # 5.3.3 and 6: "In the environment with colored cones, no good policy could be learned"
    cones = thesis_result("large_square_cones", 0, "set3_recurrent", "recurrent")
    assert cones.solved is False and cones.hits is None
    # 5.4.1: "in the environment with visual feature reaches the target 80 times" (target 2, env.target=1);
    # 5.4.2: "the agent learns to reach the target reliably" around the obstacle (set 3, non-recurrent)
    assert thesis_result("large_square_feature", 1, "set3", "early_fusion").hits == 80
    assert thesis_result("square_obstacle", 0, "set3", "early_fusion").solved is True
    # no number where the thesis ran nothing: another prior set, another target, ground truth
    assert thesis_result("l_shape_one_color", 0, "set4", "early_fusion") == thesis_result("nowhere", 0, "set3")
    assert thesis_result("large_square_feature", 0, "set3", "early_fusion").hits is None
    assert thesis_result("square_obstacle", 0, "gt").solved is None


def test_a_report_of_a_sweep_with_known_hits(srl, tmp_path):
    sweep = make_sweep(tmp_path / "sweep", [("large_square", "set3", LARGE_SET3), ("large_square", "set1", LARGE_SET1),
                                            ("small_square", "set1", SMALL_SET1)], episodes=True,
                       crashing=(("large_square", "set3", 2),))
    proc = srl("report", f"sweeps=[{sweep}]", "resamples=20000", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    out = tmp_path / "outputs/report/report"
    rows = pd.read_csv(out / "report.csv").set_index(["env", "state"])
    set3 = rows.loc[("large_square", "set3")]
    assert set3["seeds"] == 5 and set3["hits"] == "98 100 0 84 95"
    assert set3["hits_mean"] == pytest.approx(np.mean(LARGE_SET3))
    assert set3["hits_iqm"] == pytest.approx((84 + 95 + 98) / 3)
    low, high = exact_bootstrap_iqm(LARGE_SET3)
    assert set3["ci_low"] == pytest.approx(low, abs=3) and set3["ci_high"] == pytest.approx(high, abs=3)
    assert set3["thesis_hits"] == 98 and set3["agrees"] == "yes"  # 98 lies in the interval
    assert set3["verdict"] == "undecided"  # a seed with 0 hits stretches the interval below 90
    assert set3["solved_seeds"] == 3 and set3["solved_after_median"] == 151  # seeds 0, 1, 4: episodes 150, 151, 154
    set1 = rows.loc[("large_square", "set1")]
    assert set1["verdict"] == "not solved" and set1["agrees"] == "yes"  # every resample is below 90
    small = rows.loc[("small_square", "set1")]
    assert (small["ci_low"], small["ci_high"], small["verdict"], small["agrees"]) == (100, 100, "solved", "yes")
    assert small["gtc_mean"] == pytest.approx(0.61) and small["gtc_mean_sd"] == pytest.approx(0.01)
    improvement = pd.read_csv(out / "improvement.csv")
    pair = improvement[(improvement["x"] == "set3 (early_fusion)") & (improvement["env"] == "large_square")]
    assert pair["y"].tolist() == ["set1 (early_fusion)"] and pair["p_x_beats_y"].iloc[0] == pytest.approx(12 / 15)
    for figure in ("hits.png", "rewards_large_square_target0.png", "rewards_small_square_target0.png"):
        assert (out / figure).read_bytes()[:4] == b"\x89PNG"
    md = (out / "report.md").read_text()
    assert md.startswith("# Results over seeds") and f"srl report sweeps=[{sweep}] resamples=20000" in md
    assert COMMIT in md and "srl sweep -m seed=0,1,2" in md and "10 min" in md
    assert set3["crash_seeds"] == 2  # seed 2's episodes collapse into collisions (from its episodes.csv)
    assert re.search(r"\| large_square \| 0 \| set3 \(early_fusion\) \| 5 \| 98 100 0† 84 95 \| 75\.4 \| 92\.3 \[", md)
    assert "98 (5.2; 5.3.1, fig. 5.22a)" in md and "| set3 (early_fusion) | set1 (early_fusion) | 5 / 3 | 0.80 [" in md
    assert "large_square/target0/set3 (early_fusion): 5 seeds" in proc.stderr
    # the ground truth's own KNN-MSE per room: the mean over its rows of their seeds' means
    assert small["knn_mse_reference"] == pytest.approx(0.003)
    assert "per room: small_square 0.00300 m^2, large_square 0.00350 m^2." in md


def test_the_markdown_page_links_the_figures_of_its_folder(srl, tmp_path):
    sweep = make_sweep(tmp_path / "sweep", [("small_square", "set1", SMALL_SET1)])
    proc = srl("report", f"sweeps=[{sweep}]", "out=docs/results", "markdown=docs/results.md", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    page = (tmp_path / "docs/results.md").read_text()
    assert "![hits](results/hits.png)" in page and (tmp_path / "docs/results/hits.png").exists()
    assert "markdown=docs/results.md" in page


@pytest.mark.slow
def test_runs_of_one_identity_pool_across_commits_and_one_run_recorded_twice_counts_once(srl, tmp_path):
    a = make_sweep(tmp_path / "a", [("small_square", "set1", SMALL_SET1)])
    b = make_sweep(tmp_path / "b", [("small_square", "set1", [97, 99])], commit="f" * 40, first_seed=3)
    proc = srl("report", f"sweeps=[{a},{b}]", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    rows = pd.read_csv(tmp_path / "outputs/report/report/report.csv")
    assert rows["seeds"].tolist() == [5] and rows["hits"].tolist() == ["100 100 100 97 99"]
    md = (tmp_path / "outputs/report/report/report.md").read_text()
    assert COMMIT in md and "f" * 40 in md and "across the 2 commits" in md
    # the same runs in another folder (a sweep that found them done) count once
    again = make_sweep(tmp_path / "again", [("small_square", "set1", SMALL_SET1)])
    proc = srl("report", f"sweeps=[{a},{again}]", "name=again", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert pd.read_csv(tmp_path / "outputs/report/again/report.csv")["seeds"].tolist() == [3]
    # but one run recorded with other results is refused, naming it
    other = make_sweep(tmp_path / "other", [("small_square", "set1", [100, 100, 40])])
    proc = srl("report", f"sweeps=[{a},{other}]", "name=twice", cwd=tmp_path)
    assert proc.returncode == 2 and "recorded twice with different results" in proc.stderr
    assert "small_square/target0/set1/seed2" in proc.stderr and "\n" not in proc.stderr.strip()
    assert not (tmp_path / "outputs/report/twice").exists()
    # another numerics version is another row, labelled by it
    newer = make_sweep(tmp_path / "newer", [("small_square", "set1", [90, 91, 92])], numerics=NUMERICS_VERSION + 1)
    proc = srl("report", f"sweeps=[{a},{newer}]", "name=versions", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    sources = pd.read_csv(tmp_path / "outputs/report/versions/report.csv")["source"].tolist()
    assert sources == [f"set1 (early_fusion, numerics v{NUMERICS_VERSION})",
                       f"set1 (early_fusion, numerics v{NUMERICS_VERSION + 1})"]
    # a third config beside them: the key that differs names it, and the two of one config keep their versions
    tuned = make_sweep(tmp_path / "tuned", [("small_square", "set1", [80, 81, 82])], overrides=("rl.gamma=0.9",))
    proc = srl("report", f"sweeps=[{a},{newer},{tuned}]", "name=three", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    sources = pd.read_csv(tmp_path / "outputs/report/three/report.csv")["source"].tolist()
    assert sorted(sources) == sorted([f"set1 (early_fusion, rl.gamma=0.99 numerics v{NUMERICS_VERSION})",
                                      f"set1 (early_fusion, rl.gamma=0.99 numerics v{NUMERICS_VERSION + 1})",
                                      f"set1 (early_fusion, rl.gamma=0.9 numerics v{NUMERICS_VERSION})"])


@pytest.mark.slow
def test_a_folder_that_is_no_sweep_is_refused_and_failed_or_unfinished_jobs_are_shown(srl, tmp_path):
    proc = srl("report", cwd=tmp_path)
    assert proc.returncode == 2 and "name at least one sweep folder" in proc.stderr and "\n" not in proc.stderr.strip()
    (tmp_path / "empty").mkdir()
    proc = srl("report", f"sweeps=[{tmp_path / 'empty'}]", cwd=tmp_path)
    assert proc.returncode == 2 and "no sweep at" in proc.stderr and "\n" not in proc.stderr.strip()
    sweep = make_sweep(tmp_path / "sweep", [("small_square", "set1", SMALL_SET1)])
    (sweep / "3").mkdir()
    (sweep / "3" / "job.json").write_text(json.dumps({**job_record("small_square", "set1", 3), "status": "failed",
                                                      "reason": "train-rl diverged"}))
    (sweep / "4").mkdir()  # still running: a folder without its record
    proc = srl("report", f"sweeps=[{sweep}]", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    md = (tmp_path / "outputs/report/report/report.md").read_text()
    assert "| 3 / 1 / 1 |" in md and "train-rl diverged" in md and "| 3; failed: seed 3 |" in md
    rows = pd.read_csv(tmp_path / "outputs/report/report/report.csv")
    assert rows["seeds"].tolist() == [3] and rows["failed_seeds"].astype(str).tolist() == ["3"]


@pytest.mark.slow
def test_a_standardized_variant_is_its_own_row_not_a_seed_counted_twice(srl, tmp_path):
    plain = make_sweep(tmp_path / "plain", [("large_square", "set3", LARGE_SET3)])
    variant = make_sweep(tmp_path / "variant", [("large_square", "set3", [100, 100, 99, 98, 97])],
                         overrides=("state=srl_standardized",))
    proc = srl("report", f"sweeps=[{plain},{variant}]", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    rows = pd.read_csv(tmp_path / "outputs/report/report/report.csv")
    assert rows["source"].tolist() == ["set3 (early_fusion)", "set3 (early_fusion, standardized)"]
    improvement = pd.read_csv(tmp_path / "outputs/report/report/improvement.csv")
    assert improvement["x"].tolist() == ["set3 (early_fusion, standardized)"]


def test_a_sweep_job_names_how_it_departs_from_the_thesis_so_the_report_keeps_it_apart():
    from srlcli.config import compose_config
    from srlcli.schema import SweepConfig, to_object
    from srlcli.sweep import job_variant

    def variant(*overrides: str) -> str:
        return job_variant(to_object(compose_config("sweep", list(overrides)), SweepConfig))

    assert variant() == "" and variant("state=gt") == ""
    assert variant("state=srl_standardized") == "standardized"
    assert variant("state=srl_target_action", "rl.reward.shaping=1") == "+target+previous_action shaping=1"
    assert variant("state=gt", "rl.reward.collision=timeout") == "collision=timeout"
    assert variant("state=gt", "rl.reward.collision=timeout", "rl.reward.distance=path") == \
        "collision=timeout distance=path"
    # the reading of Delta r changes the encoder, so it names the job; ground truth never sees it
    assert variant("priors=set4", "priors.reward_variation=eq3_5") == "reward_variation=eq3_5"
    assert variant("priors=set4", "priors.reward_variation=next") == ""
    assert variant("state=gt", "priors.reward_variation=eq3_5") == ""
    from srlcli.analysis.seeds import source_label

    assert source_label({"state": "gt", "variant": "shaping=1"}) == "gt (shaping=1)"
    assert source_label({"state": "gt"}) == "gt"
    assert source_label({"state": "set3", "encoder": "early_fusion", "variant": "standardized"}) == \
        "set3 (early_fusion, standardized)"


def test_the_target_probe_of_a_memory_room_gets_a_table_of_its_own(srl, tmp_path):
    sweep = make_sweep(tmp_path / "sweep", [("t_maze", "set3", [40, 20, 5])])
    probes = [0.52, 0.48, 0.55]
    for n, accuracy in enumerate(probes):  # the jobs' evaluate found these probes
        job = tmp_path / "sweep" / str(n) / "job.json"
        record = json.loads(job.read_text())
        record["metrics"].update(target_probe=accuracy, target_probe_pose=0.5, target_probe_chance=0.53,
                                 target_probe_from_step=2)
        job.write_text(json.dumps(record))
    proc = srl("report", f"sweeps=[{sweep}]", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    out = tmp_path / "outputs/report/report"
    row = pd.read_csv(out / "probes.csv").iloc[0]
    assert (row["env"], row["source"], row["seeds"], row["probe"]) == ("t_maze", "set3 (early_fusion)", 3,
                                                                       "0.52 0.48 0.55")
    assert row["probe_mean"] == pytest.approx(np.mean(probes), abs=1e-6)  # the CSV holds 6 digits
    assert row["probe_sd"] == pytest.approx(np.std(probes, ddof=1), abs=1e-6)
    md = (out / "report.md").read_text()
    assert "## What the state remembers of the active target" in md and "![probes](probes.png)" in md
    assert (out / "probes.png").read_bytes()[:4] == b"\x89PNG"
    assert "| t_maze | set3 (early_fusion) | 3 | 2 | 0.52 0.48 0.55 | 0.52 ± 0.04 | 0.50 | 0.53 |" in md
    no_probe = make_sweep(tmp_path / "plain", [("small_square", "set1", SMALL_SET1)])
    proc = srl("report", f"sweeps=[{no_probe}]", "name=plain", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert "remembers" not in (tmp_path / "outputs/report/plain/report.md").read_text()
    assert not (tmp_path / "outputs/report/plain/probes.csv").exists()
    assert not (tmp_path / "outputs/report/plain/probes.png").exists()
