"""`srl sweep -m ... hydra/launcher=slurm` through a real one-node Slurm started on this machine
(tests/slurm_cluster.py): the jobs run on the cluster, their records are complete and their episode tables
equal those of the same jobs run here; a failing job is reported with its log and the sweep exits 2; the
cluster's records, archived, and a local sweep of other seeds are one report row.

It needs Debian's slurm-wlm and munge and root (`bash .ci/run` installs them); `make test` leaves this file out
where they are missing and says so in one line.
"""

from __future__ import annotations

import hashlib
import json
import re
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest
from conftest import ok
from slurm_cluster import SlurmCluster, slurm_installed

# One ground-truth DDPG job small enough for a test: 5 episodes of at most 20 steps, no figures.
GT_TINY = ("state=gt", "rl.episodes=5", "env.max_steps=20", "rl.batch_size=16", "stages=[train_rl,evaluate]")
# The episodes table's columns that are the run's numbers (not its wall time).
WALL_TIME = ["seconds"]

pytestmark = [pytest.mark.slow, pytest.mark.xdist_group("slurm")]


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """A one-node Slurm with two CPUs, stopped after the module; its teardown fails if any process it started
    is still running."""
    if not slurm_installed():
        pytest.fail("Slurm is not installed (munged, slurmctld, slurmd, sinfo, sbatch): apt-get install slurm-wlm "
                    "munge, as .ci/run does")
    folder = tmp_path_factory.mktemp("slurm")
    started = SlurmCluster.start(folder)
    yield started
    left = started.stop()
    assert not left, f"the test Slurm left processes running: {left}"


def slurm_launcher(cluster: SlurmCluster) -> tuple[str, ...]:
    """The shipped conf/hydra/launcher/slurm.yaml on the test's cluster: its partition, and one CPU a job so
    that the node's two CPUs run both jobs at once."""
    return ("hydra/launcher=slurm", f"hydra.launcher.partition={cluster.partition}", "hydra.launcher.cpus_per_task=1")


@pytest.fixture(scope="module")
def sweeps(tmp_path_factory, srl, cluster) -> SimpleNamespace:
    """One folder holding a sweep of seeds 0 and 1 through Slurm (out_root=slurm), the same two jobs run here
    (out_root=local) and a local sweep of seed 2 (out_root=local, folder other_seeds); a second folder holds a
    Slurm sweep whose second job has a bad override (env.target=3)."""
    cwd = tmp_path_factory.mktemp("slurm_sweeps")
    failing_cwd = tmp_path_factory.mktemp("slurm_failing")
    on_slurm = ok(srl("sweep", "-m", "seed=0,1", *GT_TINY, *slurm_launcher(cluster), "out_root=slurm", cwd=cwd,
                      env=cluster.env))
    failing = srl("sweep", "-m", "seed=0", "env.target=0,3", *GT_TINY, *slurm_launcher(cluster), cwd=failing_cwd,
                  env=cluster.env)
    ok(srl("sweep", "-m", "seed=0,1", *GT_TINY, "out_root=local", cwd=cwd))
    ok(srl("sweep", "-m", "seed=2", *GT_TINY, "out_root=local", "hydra.sweep.dir=local/multirun/other_seeds", cwd=cwd))
    return SimpleNamespace(cwd=cwd, on_slurm=on_slurm, failing_cwd=failing_cwd, failing=failing,
                           slurm_dir=cwd / "slurm/multirun/sweep", local_dir=cwd / "local/multirun/sweep",
                           other_seeds=cwd / "local/multirun/other_seeds")


def _records(sweep_dir: Path) -> dict[int, dict]:
    """job number -> its job.json."""
    return {int(p.parent.name): json.loads(p.read_text()) for p in sweep_dir.glob("*/job.json")}


def _episodes(cwd: Path, record: dict) -> pd.DataFrame:
    return pd.read_csv(cwd / record["rl_run_dir"] / "episodes.csv")


def test_a_slurm_sweep_runs_each_job_on_the_cluster_and_records_it_complete(sweeps, cluster):
    records = _records(sweeps.slurm_dir)
    assert sorted(records) == [0, 1] and sorted(r["seed"] for r in records.values()) == [0, 1]
    for record in records.values():
        assert record["status"] == "ok" and record["stages"].keys() == {"train_rl", "evaluate"}
        assert record["metrics"]["hits_last100"] is not None and "mean_reward_last10" in record["metrics"]
        assert record["provenance"]["numerics_version"] is not None and record["identity"]
        assert {"rl_episodes", "rl_metrics", "rl_evaluation"} <= record["artefacts"].keys()
        for artefact in record["artefacts"].values():  # the files are the ones the record was made from
            assert hashlib.sha256((sweeps.cwd / artefact["path"]).read_bytes()).hexdigest() == artefact["sha256"]
        assert len(_episodes(sweeps.cwd, record)) == 5
    # each job ran as a task of one Slurm job array: its log is the cluster's, and the controller allocated it
    logs = sorted((sweeps.slurm_dir / ".submitit").glob("*_*/*_log.out"))
    assert len(logs) == 2, logs
    array = {re.match(r"(\d+)_\d+$", log.parent.name).group(1) for log in logs}
    assert len(array) == 1
    for log in logs:
        assert "Job completed successfully" in log.read_text(), log.read_text()
    controller = (cluster.folder / "slurmctld.log").read_text()
    assert f"JobId={array.pop()}_" in controller
    assert "sweep summary" in sweeps.on_slurm.stderr and "(2 ok, 0 failed)" in sweeps.on_slurm.stderr
    assert cluster.client("squeue", "-h").stdout.strip() == ""  # nothing left queued or running


def test_the_slurm_jobs_episode_tables_equal_the_same_jobs_run_locally(sweeps):
    on_slurm = {r["seed"]: r for r in _records(sweeps.slurm_dir).values()}
    local = {r["seed"]: r for r in _records(sweeps.local_dir).values()}
    assert sorted(on_slurm) == sorted(local) == [0, 1]
    for seed in (0, 1):
        assert on_slurm[seed]["identity"] == local[seed]["identity"]  # one run, whatever launched it
        slurm_table, local_table = _episodes(sweeps.cwd, on_slurm[seed]), _episodes(sweeps.cwd, local[seed])
        pd.testing.assert_frame_equal(slurm_table.drop(columns=WALL_TIME), local_table.drop(columns=WALL_TIME),
                                      check_exact=True)
        assert on_slurm[seed]["metrics"] == local[seed]["metrics"]
        slurm_run, local_run = (sweeps.cwd / r["rl_run_dir"] for r in (on_slurm[seed], local[seed]))
        assert (slurm_run / "evaluation.csv").read_bytes() == (local_run / "evaluation.csv").read_bytes()
        with np.load(slurm_run / "trajectories.npz") as a, np.load(local_run / "trajectories.npz") as b:
            assert sorted(a.files) == sorted(b.files)
            for name in a.files:  # every step's pose, action and reward, bit for bit
                np.testing.assert_array_equal(a[name], b[name])
    # two seeds, two runs: the comparison above is not of one table with itself
    assert not _episodes(sweeps.cwd, on_slurm[0])["reward"].equals(_episodes(sweeps.cwd, on_slurm[1])["reward"])


def test_a_failing_slurm_job_is_reported_with_its_log_and_the_sweep_exits_2(sweeps):
    assert sweeps.failing.returncode == 2, sweeps.failing.stderr
    errors = [line for line in sweeps.failing.stderr.splitlines() if line.startswith("srl sweep: error:")]
    assert len(errors) == 1, sweeps.failing.stderr
    assert "small_square/gt/target3/seed0 failed" in errors[0] and "env.target=3 is out of range" in errors[0]
    log = Path(errors[0].split("its log: ", 1)[1])
    assert log.is_file() and ".submitit" in log.parts, log  # the Slurm job's own output file
    assert "Starting with JobEnvironment" in log.read_text()
    records = _records(sweeps.failing_cwd / "outputs/multirun/sweep")
    assert [records[n]["status"] for n in (0, 1)] == ["ok", "failed"]  # the other job finished


def test_the_archived_slurm_records_and_a_local_sweep_of_other_seeds_are_one_report_row(srl, sweeps):
    ok(srl("archive", f"sweeps=[{sweeps.slurm_dir}]", "name=slurm", "root=results", cwd=sweeps.cwd))
    assert len(list((sweeps.cwd / "results/slurm").glob("*.json.gz"))) == 2
    ok(srl("report", "archive=[results/slurm]", f"sweeps=[{sweeps.other_seeds}]", "out=merged", cwd=sweeps.cwd))
    report = pd.read_csv(sweeps.cwd / "merged/report.csv")
    assert len(report) == 1, report
    row = report.iloc[0]
    assert (row["env"], row["state"], row["seeds"]) == ("small_square", "gt", 3)
