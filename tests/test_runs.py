"""A run's life in one package: run names built nowhere else, records that are never lost or mixed, a report that
groups runs by identity and reads exactly the artefacts its records name, bad records refused in one line, and
the archive that outlives the machine."""

from __future__ import annotations

import ast
import gzip
import json
import re
import subprocess
import time
from pathlib import Path

import pandas as pd
import pytest
from conftest import refused

from srlcli import NUMERICS_VERSION
from srlcli.config import compose_config
from srlcli.runs import identity_digest, rl_run_name, rl_run_on, srl_run_name
from srlcli.runs.records import ARCHIVE_RUN_LIMIT_BYTES, job_identity

PACKAGE = Path(__file__).resolve().parents[1] / "srlcli"
CONF = Path(__file__).resolve().parents[1] / "conf"
# A tiny ground-truth sweep job: a few short episodes, seconds a job.
TINY = ("state=gt", "rl.episodes=4", "env.max_steps=30", "rl.batch_size=16", "stages=[train_rl,evaluate]")


def _run_name_fragments(path: Path) -> list[str]:
    """The f-strings and string calls of ``path`` that build or read a run name: "-seed{...}", "-target{...}",
    or a split on "-seed"."""
    found = []
    for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
        if isinstance(node, ast.JoinedStr):
            text = "".join(v.value if isinstance(v, ast.Constant) else "{}" for v in node.values)
            if re.search(r"-(seed|target)\{\}", text):
                found.append(f"{path.relative_to(PACKAGE.parent)}:{node.lineno}: f'{text}'")
        elif isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) and node.func.attr in (
                "rpartition", "partition", "split", "rsplit", "removesuffix"):
            if any(isinstance(a, ast.Constant) and a.value in ("-seed", "-target") for a in node.args):
                found.append(f"{path.relative_to(PACKAGE.parent)}:{node.lineno}: .{node.func.attr}(...)")
    return found


def test_no_run_name_is_built_or_read_outside_the_runs_package():
    outside = [p for p in sorted(PACKAGE.rglob("*.py")) if "runs" not in p.relative_to(PACKAGE).parts[:1]]
    assert len(outside) > 50  # the scan sees the package, not an empty folder
    found = [f for p in outside for f in _run_name_fragments(p)]
    assert not found, f"run names built outside srlcli/runs: {found}"
    yaml_names = [f"{p.relative_to(CONF.parent)}: {line.strip()}" for p in sorted(CONF.rglob("*.yaml"))
                  for line in p.read_text().splitlines() if re.search(r"-(seed|target)\$\{", line)]
    assert not yaml_names, f"run names built in the configs instead of ${{srl_run:...}}/${{rl_run:...}}: {yaml_names}"
    # and the scan would see one: the runs package's own builders are what it looks for
    assert _run_name_fragments(PACKAGE / "runs" / "layout.py")


def test_the_configs_name_their_runs_through_the_runs_package():
    assert compose_config("train_srl", ["priors=set2", "seed=3"]).run == srl_run_name("set2", "early_fusion", 3)
    assert compose_config("train_rl", ["state=gt", "env.target=1", "seed=2"]).run == rl_run_name("gt", 1, 2)
    evaluate = compose_config("evaluate", ["seed=4"])
    assert (evaluate.srl_run, evaluate.rl_run) == ("set3-early_fusion-seed4", "set3-early_fusion-target0-seed4")
    assert rl_run_on("set3-early_fusion-seed4", 1) == "set3-early_fusion-target1-seed4"
    assert rl_run_on("my_variant", 1) == "my_variant-target1"


def test_a_jobs_identity_is_its_whole_config_less_what_changes_no_number():
    def identity(*overrides: str) -> tuple[dict, str]:
        cfg = compose_config("sweep", ["state=gt", *overrides])
        return job_identity(cfg, ["train_rl", "evaluate", "plot"], True)

    config, digest = identity()
    assert config["rl"]["lr_critic"] == 0.001 and config["env"]["name"] == "small_square"
    assert "seed" not in config and "priors" not in config and "encoder" not in config  # gt reads neither
    assert config["stages"] == ["train_rl", "evaluate"]  # figures make no number
    for same in ("seed=3", "out_root=elsewhere", "logger=tensorboard", "plot.tsne_samples=100",
                 "train_rl.checkpoint_every=5", "priors=set1", "archive_to=results/rq1", "resume=true"):
        assert identity(same)[1] == digest, same
    for other in ("rl.lr_critic=0.002", "rl.gamma=0.9", "env=l_shape", "threads=2", "rl.reward.shaping=1"):
        assert identity(other)[1] != digest, other
    assert digest == identity_digest(config) and len(digest) == 16
    # a learned state's identity holds its encoder and prior set, but not the run names its seed gives
    learned, learned_digest = job_identity(compose_config("sweep", ["priors=set3", "seed=4"]),
                                           ["collect", "train_srl", "train_rl", "evaluate"], False)
    assert learned["priors"]["name"] == "set3" and learned["encoder"]["arch"] == "early_fusion"
    assert learned_digest == job_identity(compose_config("sweep", ["priors=set3", "seed=0"]),
                                          ["collect", "train_srl", "train_rl", "evaluate"], False)[1]


def test_a_sweeps_resume_reaches_both_training_stages_and_only_them():
    # what a killed job's unfinished run asks for ("pass resume=true to continue it") is a key of the sweep too
    from srlcli.sweep import stage_config

    for stage in ("train_srl", "train_rl"):
        assert stage_config(stage, compose_config("sweep", ["resume=true"])).resume is True, stage
        assert stage_config(stage, compose_config("sweep", [])).resume is False, stage
    assert "resume" not in stage_config("collect", compose_config("sweep", ["resume=true"]))


def _records(folder: Path) -> dict[str, str]:
    return {p.parent.name: p.read_text() for p in sorted(folder.glob("*/job.json"))}


@pytest.mark.slow
def test_a_sweep_into_a_folder_with_records_adds_to_them_and_never_rewrites_one(srl, tmp_path):
    sweep = tmp_path / "outputs/multirun/gt"
    first = srl("sweep", "-m", *TINY, "seed=0,1", f"hydra.sweep.dir={sweep}", cwd=tmp_path)
    assert first.returncode == 0, first.stderr
    before = _records(sweep)
    assert sorted(before) == ["0", "1"]
    # seed 1 again: its job finds the run done and records it a second time
    second = srl("sweep", "-m", *TINY, "seed=1,2,3", f"hydra.sweep.dir={sweep}", cwd=tmp_path)
    assert second.returncode == 0, second.stderr
    after = _records(sweep)
    assert sorted(after) == ["0", "1", "2", "3", "4"]
    assert {k: after[k] for k in before} == before  # byte for byte
    assert [json.loads(after[k])["seed"] for k in sorted(after)] == [0, 1, 1, 2, 3]
    invocations = json.loads((sweep / "sweep.json").read_text())["invocations"]
    assert [(i["first_job"], i["last_job"]) for i in invocations] == [(0, 1), (2, 4)]
    assert invocations[1]["command"].endswith(f"seed=1,2,3 hydra.sweep.dir={sweep}")  # as the user typed it
    summary = pd.read_csv(sweep / "summary.csv")
    assert sorted(summary["seed"]) == [0, 1, 2, 3]  # every run of the folder's records, each once
    assert "| 4 | " in (sweep / "summary.md").read_text()
    report = pd.read_csv(sweep / "report" / "report.csv")
    assert report["seeds"].tolist() == [4]
    assert not list(tmp_path.rglob("*.lock")), list(tmp_path.rglob("*.lock"))  # the multirun's and its stages'


@pytest.mark.slow
def test_a_sweep_whose_summary_cannot_be_written_fails_and_keeps_its_job_records(srl, tmp_path):
    sweep = tmp_path / "outputs/multirun/s"
    (sweep / "summary.csv").mkdir(parents=True)  # a folder where the summary goes: writing it fails
    proc = srl("sweep", "-m", *TINY, "seed=0", f"hydra.sweep.dir={sweep}", cwd=tmp_path)
    error = proc.stderr.strip().splitlines()[-1]  # after Hydra's warning, which names the callback's exception
    assert proc.returncode == 2 and error == (f"srl sweep: error: the summary of {sweep} was not finished (see the "
                                              f"warning above); its job records are whole: `srl report "
                                              f"sweeps=[{sweep}]` reports them")
    assert "IsADirectoryError" in proc.stderr
    assert json.loads((sweep / "0/job.json").read_text())["status"] == "ok"


@pytest.mark.slow
def test_two_sweeps_at_once_into_one_folder_never_mix(srl, tmp_path):
    sweep = tmp_path / "outputs/multirun/busy"
    log = (tmp_path / "first.log").open("w")
    first = srl.start("sweep", "-m", "state=gt", "rl.episodes=40", "env.max_steps=60", "seed=0,1",
                      "stages=[train_rl,evaluate]", f"hydra.sweep.dir={sweep}", cwd=tmp_path, stdout=log,
                      stderr=subprocess.STDOUT)
    deadline = time.time() + 120
    while not (sweep / "sweep.json").exists() and time.time() < deadline:  # the first holds the folder
        time.sleep(0.2)
    second = srl("sweep", "-m", *TINY, "seed=5,6", f"hydra.sweep.dir={sweep}", cwd=tmp_path)
    assert first.wait(timeout=600) == 0, (tmp_path / "first.log").read_text()
    assert second.returncode == 2 and "another srl sweep is writing into" in second.stderr
    assert "\n" not in second.stderr.strip()
    records = [json.loads(v) for v in _records(sweep).values()]
    assert sorted(r["seed"] for r in records) == [0, 1]  # nothing of the second
    assert len(json.loads((sweep / "sweep.json").read_text())["invocations"]) == 1
    assert sorted(pd.read_csv(sweep / "summary.csv")["seed"]) == [0, 1]
    assert not (sweep / ".sweep.lock").exists()  # the holder's, gone when it ended; the refused one made none


@pytest.mark.slow
def test_a_report_keeps_runs_of_other_configs_apart_labelled_by_the_keys_that_differ(srl, tmp_path):
    for lr, folder in (("0.001", "a"), ("0.002", "b")):
        proc = srl("sweep", "-m", *TINY, "seed=0,1", f"rl.lr_critic={lr}", f"out_root=outputs/{folder}",
                   f"hydra.sweep.dir=outputs/multirun/{folder}", cwd=tmp_path)
        assert proc.returncode == 0, proc.stderr
    proc = srl("report", "sweeps=[outputs/multirun/a,outputs/multirun/b]", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    rows = pd.read_csv(tmp_path / "outputs/report/report/report.csv")
    assert rows["source"].tolist() == ["gt (episodes=4 rl.lr_critic=0.001)", "gt (episodes=4 rl.lr_critic=0.002)"]
    assert rows["seeds"].tolist() == [2, 2]
    # rl.batch_size and rl.gamma together: both keys name the row
    proc = srl("sweep", "-m", *TINY, "seed=0", "rl.batch_size=32", "rl.gamma=0.9", "out_root=outputs/c",
               "hydra.sweep.dir=outputs/multirun/c", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    proc = srl("report", "sweeps=[outputs/multirun/a,outputs/multirun/c]", "name=two_keys", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    sources = pd.read_csv(tmp_path / "outputs/report/two_keys/report.csv")["source"].tolist()
    assert sources == ["gt (episodes=4 rl.batch_size=16 rl.gamma=0.99)",
                       "gt (episodes=4 rl.batch_size=32 rl.gamma=0.9)"]


@pytest.mark.slow
def test_a_run_replaced_since_its_record_is_refused_naming_it(srl, tmp_path):
    proc = srl("sweep", "-m", *TINY, "seed=0", "hydra.sweep.dir=outputs/multirun/s", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    replaced = srl("train-rl", "state=gt", "rl.episodes=4", "env.max_steps=30", "rl.batch_size=16", "rl.gamma=0.5",
                   "overwrite=true", cwd=tmp_path)
    assert replaced.returncode == 0, replaced.stderr
    proc = srl("report", "sweeps=[outputs/multirun/s]", cwd=tmp_path)
    assert proc.returncode == 2 and "outputs/small_square/rl/gt-target0-seed0/episodes.csv changed since job 0" in \
        proc.stderr and "\n" not in proc.stderr.strip()


SHARES_TINY_SWEEP = pytest.mark.xdist_group("tiny_sweep")  # its tests on one worker, which builds it once


@pytest.fixture(scope="module")
def tiny_sweep(tmp_path_factory, srl) -> Path:
    """A finished tiny ground-truth sweep (seeds 0, 1) with its runs, in a workspace of its own."""
    root = tmp_path_factory.mktemp("tiny_sweep")
    proc = srl("sweep", "-m", *TINY, "seed=0,1", "hydra.sweep.dir=outputs/multirun/s", cwd=root)
    assert proc.returncode == 0, proc.stderr
    return root


@SHARES_TINY_SWEEP
@pytest.mark.slow
@pytest.mark.parametrize("content, says", [("", "is not a readable sweep job record"),
                                           ('{"env": "small_square", "seed"', "is not a readable sweep job record"),
                                           ("[1, 2]", "a JSON list, not an object"),
                                           ('{"env": "small_square"}', "lacks target, state, seed")],
                         ids=["empty", "truncated", "not_an_object", "missing_fields"])
def test_a_bad_job_record_is_refused_in_one_line_naming_it(srl, tiny_sweep, tmp_path, content, says):
    import shutil

    work = tmp_path / "w"
    shutil.copytree(tiny_sweep, work)
    (work / "outputs/multirun/s/1/job.json").write_text(content)
    proc = srl("report", "sweeps=[outputs/multirun/s]", cwd=work)
    assert proc.returncode == 2 and says in proc.stderr and "outputs/multirun/s/1/job.json" in proc.stderr
    assert "\n" not in proc.stderr.strip() and "Traceback" not in proc.stderr
    proc = srl("archive", "sweeps=[outputs/multirun/s]", "name=x", cwd=work)
    assert proc.returncode == 2 and says in proc.stderr and not (work / "results").exists()


@SHARES_TINY_SWEEP
@pytest.mark.slow
def test_a_plan_marks_the_jobs_whose_runs_the_archive_holds_and_costs_only_the_rest(srl, tiny_sweep, tmp_path):
    import shutil

    work = tmp_path / "w"
    shutil.copytree(tiny_sweep, work)
    assert srl("archive", "sweeps=[outputs/multirun/s]", "name=tiny", cwd=work).returncode == 0
    shutil.rmtree(work / "outputs")  # a fresh machine: the archive is all there is
    proc = srl("sweep", "-m", *TINY, "seed=0,1,2", "plan=true", "archive=[results/tiny]", cwd=work)
    assert proc.returncode == 0, proc.stderr
    assert "archived: 2 of 3 jobs (numerics version" in proc.stderr and "1 left to run" in proc.stderr
    rows = [line for line in proc.stderr.splitlines() if line.startswith("│")]
    assert sum("archived (tiny)" in line for line in rows) == 2
    assert any("train_rl" in line.split("│")[4] for line in rows)  # seed 2's run is the one to make
    # the command it prints for what is left runs just that job; archived, the matrix is whole
    left = [line.strip() for line in proc.stderr.splitlines() if line.strip().startswith("srl sweep -m")]
    assert len(left) == 1 and left[0].split()[3:] == [*TINY, "seed=2"], left
    assert srl(*left[0].split()[1:], "hydra.sweep.dir=outputs/multirun/left", cwd=work).returncode == 0
    assert srl("archive", "sweeps=[outputs/multirun/left]", "name=tiny", cwd=work).returncode == 0
    shutil.rmtree(work / "outputs")
    whole = srl("sweep", "-m", *TINY, "seed=0,1,2", "plan=true", "archive=[results/tiny]", cwd=work)
    assert "archived: 3 of 3 jobs" in whole.stderr and "srl sweep -m" not in whole.stderr
    # another config of the same seeds is not the archive's: every job is left to run
    other = srl("sweep", "-m", *TINY, "seed=0,1", "rl.gamma=0.9", "plan=true", "archive=[results/tiny]", cwd=work)
    assert other.returncode == 0 and "archived: 0 of 2 jobs" in other.stderr
    # an entry of another numerics version does not count
    entry = next((work / "results/tiny").glob("*seed0.json.gz"))
    data = json.loads(gzip.decompress(entry.read_bytes()))
    data["record"]["provenance"]["numerics_version"] = NUMERICS_VERSION - 1
    entry.write_bytes(gzip.compress(json.dumps(data).encode()))
    older = srl("sweep", "-m", *TINY, "seed=0,1,2", "plan=true", "archive=[results/tiny]", cwd=work)
    assert older.returncode == 0 and "archived: 2 of 3 jobs" in older.stderr  # seeds 1 and 2
    refused(srl("sweep", "-m", *TINY, "plan=true", "archive=[results/none]", cwd=work), "archive=results/none")
    assert not (work / "outputs").exists()  # a plan runs nothing


@pytest.mark.slow
def test_a_sweep_with_archive_to_runs_only_what_the_archive_lacks_and_archives_each_job_as_it_ends(srl, tmp_path):
    import shutil

    first = srl("sweep", "-m", *TINY, "seed=0,1", "archive_to=results/tiny", "hydra.sweep.dir=outputs/multirun/a",
                cwd=tmp_path)
    assert first.returncode == 0, first.stderr
    files = sorted((tmp_path / "results/tiny").iterdir())
    assert [f.name.split("-")[-1] for f in files] == ["seed0.json.gz", "seed1.json.gz"]
    # each entry is the one `srl archive` makes of the folder once the multirun has ended, but for the multirun's
    # wall time, which a job cannot know
    assert srl("archive", "sweeps=[outputs/multirun/a]", "name=tiny", "root=later", cwd=tmp_path).returncode == 0
    for f in files:
        mine, later = (json.loads(gzip.decompress(p.read_bytes())) for p in (f, tmp_path / "later/tiny" / f.name))
        assert mine["sweep"].pop("wall_seconds") is None and later["sweep"].pop("wall_seconds") > 0
        assert mine == later and mine["sweep"]["folder"] == "outputs/multirun/a"
    again = srl("archive", "sweeps=[outputs/multirun/a]", "name=tiny", cwd=tmp_path)
    assert again.returncode == 0 and "0 runs written, 2 already there" in again.stderr
    # another machine, the archive all there is: the same command with one more seed runs just that seed
    shutil.rmtree(tmp_path / "outputs")
    plan = srl("sweep", "-m", *TINY, "seed=0,1,2", "archive_to=results/tiny", "plan=true", cwd=tmp_path)
    assert "archived: 2 of 3 jobs" in plan.stderr and "or all of them at once" in plan.stderr
    second = srl("sweep", "-m", *TINY, "seed=0,1,2", "archive_to=results/tiny", "hydra.sweep.dir=outputs/multirun/b",
                 cwd=tmp_path)
    assert second.returncode == 0, second.stderr
    assert "(1 ok, 0 failed, 2 found in the archive and not run)" in second.stderr
    assert [p.name for p in (tmp_path / "outputs/small_square/rl").iterdir()] == ["gt-target0-seed2"]
    statuses = [json.loads((tmp_path / f"outputs/multirun/b/{n}/job.json").read_text())["status"] for n in range(3)]
    assert statuses == ["archived", "archived", "ok"]
    assert len(list((tmp_path / "results/tiny").iterdir())) == 3
    # the folder's report counts its one run, the archive's all three; neither counts a job that ran nothing
    mine = srl("report", "sweeps=[outputs/multirun/b]", "name=b", cwd=tmp_path)
    assert mine.returncode == 0 and "1 seeds, hits" in mine.stderr and "failed" not in mine.stderr, mine.stderr
    whole = srl("report", "archive=[results/tiny]", cwd=tmp_path)
    assert whole.returncode == 0 and "3 seeds, hits" in whole.stderr
    folder = srl("archive", "sweeps=[outputs/multirun/b]", "name=tiny", cwd=tmp_path)
    assert "0 runs written, 1 already there" in folder.stderr and "2 jobs found their runs archived" in folder.stderr
    done = srl("sweep", "-m", *TINY, "seed=0,1,2", "archive_to=results/tiny", "plan=true", cwd=tmp_path)
    assert "archived: 3 of 3 jobs" in done.stderr and "srl sweep -m" not in done.stderr
    # a multirun whose every run is archived runs nothing, and its folder's report says where the runs are
    none = srl("sweep", "-m", *TINY, "seed=0,1", "archive_to=results/tiny", "hydra.sweep.dir=outputs/multirun/c",
               cwd=tmp_path)
    assert none.returncode == 0 and "no runs under outputs/multirun/c (2 found in the archive" in none.stderr
    refused(srl("report", "sweeps=[outputs/multirun/c]", cwd=tmp_path), "report the archive: archive=[results/tiny]")
    # one archived, one failed (no such target), the archive named by an absolute path: the summary and the reason
    # there is no report are printed whole (a path's [/...] is text, not console markup)
    mixed = srl("sweep", "-m", *TINY, "seed=0", "env.target=0,3", f"archive_to={tmp_path}/results/tiny",
                "hydra.sweep.dir=outputs/multirun/d", cwd=tmp_path)
    assert mixed.returncode == 2 and "(0 ok, 1 failed, 1 found in the archive and not run)" in mixed.stderr
    assert "MarkupError" not in mixed.stderr and "1 job did not finish; report the archive: archive=[" \
        f"{tmp_path}/results/tiny]" in mixed.stderr, mixed.stderr


@SHARES_TINY_SWEEP
@pytest.mark.slow
@pytest.mark.parametrize("damage, says", [
    (lambda f: f.write_text(""), "is not a readable episodes table"),
    (lambda f: f.write_text(f.read_text()[:40]), "missing"),
    (lambda f: f.write_text("\n".join(f.read_text().splitlines()[:3]) + "\n"),
     "holds 2 episodes but its run trains for 4"),
], ids=["empty", "truncated", "short"])
def test_a_bad_episodes_table_is_refused_by_report_evaluate_and_plot(srl, tiny_sweep, tmp_path, damage, says):
    import shutil

    work = tmp_path / "w"
    shutil.copytree(tiny_sweep, work)
    episodes = work / "outputs/small_square/rl/gt-target0-seed1/episodes.csv"
    damage(episodes)
    job = work / "outputs/multirun/s/1/job.json"  # the record names the damaged version, as if made from it
    record = json.loads(job.read_text())
    from srlcli.runs import file_sha256

    record["artefacts"]["rl_episodes"]["sha256"] = file_sha256(episodes)
    job.write_text(json.dumps(record))
    for args in (("report", "sweeps=[outputs/multirun/s]"), ("evaluate", "state=gt", "what=rl", "seed=1"),
                 ("plot", "state=gt", "what=rl", "seed=1")):
        proc = srl(*args, cwd=work)
        assert proc.returncode == 2 and says in proc.stderr and "gt-target0-seed1/episodes.csv" in proc.stderr, args
        assert "\n" not in proc.stderr.strip(), args


@SHARES_TINY_SWEEP
@pytest.mark.slow
@pytest.mark.parametrize("content", [b"", b"PK\x03\x04broken"], ids=["empty", "truncated"])
def test_bad_trajectories_are_refused_by_evaluate_and_plot(srl, tiny_sweep, tmp_path, content):
    import shutil

    work = tmp_path / "w"
    shutil.copytree(tiny_sweep, work)
    (work / "outputs/small_square/rl/gt-target0-seed0/trajectories.npz").write_bytes(content)
    for command in ("evaluate", "plot"):
        proc = srl(command, "state=gt", "what=rl", cwd=work)
        assert proc.returncode == 2 and "trajectories.npz is not a readable .npz file" in proc.stderr, command
        assert "\n" not in proc.stderr.strip()


@SHARES_TINY_SWEEP
@pytest.mark.slow
def test_the_archive_holds_each_run_once_in_a_small_file_and_reports_as_the_sweep_does(srl, tiny_sweep, tmp_path):
    import shutil

    work = tmp_path / "w"
    shutil.copytree(tiny_sweep, work)
    proc = srl("archive", "sweeps=[outputs/multirun/s]", "name=tiny", cwd=work)
    assert proc.returncode == 0, proc.stderr
    files = sorted((work / "results/tiny").iterdir())
    assert [f.name.split("-")[-1] for f in files] == ["seed0.json.gz", "seed1.json.gz"]
    assert all(f.stat().st_size < ARCHIVE_RUN_LIMIT_BYTES for f in files)
    entry = json.loads(gzip.decompress(files[0].read_bytes()))
    assert entry["record"]["provenance"]["numerics_version"] == NUMERICS_VERSION
    assert entry["record"]["identity"] == identity_digest(entry["record"]["config"])
    episodes = pd.DataFrame(entry["episodes"])
    original = pd.read_csv(work / "outputs/small_square/rl/gt-target0-seed0/episodes.csv")
    pd.testing.assert_frame_equal(episodes, original, check_dtype=False)
    assert "rl_metrics" in entry and "hits_last" in entry["rl_metrics"]
    # append-only: archiving again keeps the files as they are
    again = srl("archive", "sweeps=[outputs/multirun/s]", "name=tiny", cwd=work)
    assert again.returncode == 0 and "0 runs written, 2 already there" in again.stderr
    assert sorted((work / "results/tiny").iterdir()) == files
    # with no outputs/ at all, the report from the archive gives the sweep's own tables
    shutil.move(work / "outputs/multirun/s/report", work / "sweep_report")
    shutil.rmtree(work / "outputs")
    proc = srl("report", "archive=[results/tiny]", cwd=work)
    assert proc.returncode == 0, proc.stderr
    for table in ("report.csv", "improvement.csv"):
        assert (work / "outputs/report/report" / table).read_text() == (work / "sweep_report" / table).read_text()
    md = (work / "outputs/report/report/report.md").read_text()
    assert "srl report archive=[results/tiny]" in md and "seed=0,1 hydra.sweep.dir=outputs/multirun/s" in md


def test_the_committed_pages_are_what_the_archive_gives(srl):
    root = PACKAGE.parent
    proc = srl("pages", "check=true", f"manifest={root / 'results/pages.yaml'}", cwd=root)
    assert proc.returncode == 0, proc.stderr
    assert "every results page matches the archive" in proc.stderr


def test_a_page_that_drifts_from_the_archive_is_named(srl, tmp_path):
    import shutil

    root = PACKAGE.parent
    for part in ("results", "docs"):
        shutil.copytree(root / part, tmp_path / part)
    manifest = json.loads(json.dumps(__import__("yaml").safe_load((root / "results/pages.yaml").read_text())))
    page = manifest["pages"][0]["page"]
    edited = tmp_path / page
    edited.write_text(edited.read_text().replace("| 5 |", "| 6 |", 1))
    lost = tmp_path / manifest["lost"][0]
    lost.write_text("\n".join(lost.read_text().splitlines()[3:]))  # its note that the records are lost, gone
    proc = srl("pages", "check=true", f"manifest={tmp_path / 'results/pages.yaml'}", cwd=tmp_path)
    error = proc.stderr.strip().splitlines()[-1]  # the reports' own lines come before it
    assert proc.returncode == 2 and error.startswith("srl pages: error:")
    assert f"{page} differs from what the archive gives" in error
    assert f"{manifest['lost'][0]} is listed as lost but does not say so" in error


def test_the_guides_archive_examples_run_on_the_committed_archive(tmp_path):
    """The guide's pandas loader, its long CSV export and its rliable example, run as a user would: in a Python
    with rliable installed (.venv-rliable, made by `make test`: rliable needs pandas < 3) and without srl."""
    root = PACKAGE.parent
    guide = (root / "docs/guide.md").read_text()
    blocks = re.findall(r"```python\n(# archive example.*?)```", guide, flags=re.S)
    assert len(blocks) == 2, "the guide's two archive examples (# archive example: ...)"
    python = root / ".venv-rliable/bin/python"
    assert python.exists(), "no .venv-rliable: `make test` makes it (rliable with pandas < 3)"
    runs = [json.loads(gzip.decompress(p.read_bytes()))["record"] for p in sorted((root / "results").rglob("*.gz"))]
    out = []
    for n, block in enumerate(blocks):
        script = tmp_path / f"example{n}.py"
        script.write_text(block.replace("/tmp/srl_long.csv", str(tmp_path / "long.csv")))
        proc = subprocess.run([str(python), str(script)], cwd=root, capture_output=True, text=True, timeout=300)
        assert proc.returncode == 0, proc.stderr
        out.append(proc.stdout)
    long = pd.read_csv(tmp_path / "long.csv")
    assert list(long.columns) == ["method", "env", "seed", "episode", "metric", "value"]
    assert len(long) == 2 * sum(r["config"]["rl"]["episodes"] for r in runs)  # reward and steps, every episode
    # rliable's IQM of each collection lies within its interval, inside the hits' range, over its 5 seeds x 4 tasks
    for method in ("thesis DDPG", "SAC"):
        found = re.search(rf"^{method}: IQM (\S+) \[(\S+), (\S+)\] over 5 seeds x 4 tasks$", out[1], flags=re.M)
        assert found, out[1]
        iqm, low, high = map(float, found.groups())
        assert 0 <= low <= iqm <= high <= 100


def test_resuming_a_sweep_job_keeps_its_identity_and_an_older_record_of_one_counts_with_its_room(tmp_path):
    from srlcli.config import compose_config
    from srlcli.runs.identity import identity_digest
    from srlcli.runs.records import job_identity, read_job_record

    base = ["state=gt", "stages=[train_rl,evaluate]"]
    plain = job_identity(compose_config("sweep", base), ["train_rl", "evaluate"], True)
    resumed = job_identity(compose_config("sweep", [*base, "+train_rl.resume=true"]), ["train_rl", "evaluate"], True)
    assert resumed[1] == plain[1]
    # a record written before resume was known to change no number: its config holds the key, its digest with it
    config = {**plain[0], "train_rl": {**plain[0]["train_rl"], "resume": True}}
    old = {"env": "small_square", "target": 0, "state": "gt", "seed": 0, "status": "ok",
           "identity": identity_digest(config), "config": config, "provenance": {"numerics_version": 2}}
    (tmp_path / "job.json").write_text(json.dumps(old))
    read = read_job_record(tmp_path / "job.json")
    assert old["identity"] != plain[1] and read["identity"] == plain[1] and read["config"] == plain[0]
