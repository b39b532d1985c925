"""`srl evaluate`, `srl plot`, `srl collect policy=actor` and `srl sweep` on tiny real runs, as a user runs them."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import pandas as pd
import pytest
from conftest import ok, refused

from srlcli.data.dataset import read_meta
from srlcli.torchio import load_payload

SRL_TINY = ("priors.epochs=1", "priors.batch_size=64")
RL_TINY = ("rl.episodes=4", "env.max_steps=20", "rl.batch_size=16")
SRL_RUN = "outputs/small_square/srl/set3-early_fusion-seed0"
RL_RUN = "outputs/small_square/rl/set3-early_fusion-target0-seed0"
# A sweep job small enough for a test: every stage runs for real on a few hundred samples.
SWEEP_TINY = ("collect.samples=400", "collect.preview_frames=2", *SRL_TINY, *RL_TINY, "plot.tsne_samples=100")
# The same, for tests of what a sweep runs and records rather than of its figures: no plot stage.
NO_PLOT = "stages=[collect,train_srl,train_rl,evaluate]"
# the tests of each shared fixture run on one worker, which builds it once
WORKSPACE = pytest.mark.xdist_group("pipeline_workspace")
SWEEPS = pytest.mark.xdist_group("two_job_sweeps")


@pytest.fixture(scope="module")
def workspace(tmp_path_factory, srl) -> Path:
    """A dataset, a set-3 encoder and an RL run on it, and a ground-truth RL run, all tiny and real."""
    cwd = tmp_path_factory.mktemp("pipeline")
    ok(srl("collect", "samples=600", "preview_frames=2", cwd=cwd))
    ok(srl("train-srl", *SRL_TINY, cwd=cwd))
    ok(srl("train-rl", "state=srl", *RL_TINY, cwd=cwd))
    ok(srl("train-rl", "state=gt", *RL_TINY, cwd=cwd))
    return cwd


@WORKSPACE
@pytest.mark.slow
def test_evaluate_writes_the_representation_and_rl_metrics(srl, workspace):
    proc = ok(srl("evaluate", cwd=workspace))
    srl_metrics = json.loads((workspace / SRL_RUN / "metrics.json").read_text())
    assert {"train", "train_near_wall"} <= set(srl_metrics)
    train = srl_metrics["train"]
    assert train["samples"] == 600 and len(train["explained_variance"]) == 5
    assert 0 <= train["gtc"]["mean"] <= 1 and train["knn_mse_xy"] > 0
    table = pd.read_csv(workspace / SRL_RUN / "pc_correlation.csv")
    assert list(table.columns) == ["set", "ground_truth", "PC1", "PC2", "PC3", "PC4"]
    assert table[table["set"] == "train"]["ground_truth"].tolist() == ["x", "y", "theta"]
    rl_metrics = json.loads((workspace / RL_RUN / "metrics.json").read_text())
    episodes = pd.read_csv(workspace / RL_RUN / "episodes.csv")
    assert rl_metrics["hits_last"] == int((episodes["outcome"] == "target").sum())
    assert sum(rl_metrics["outcomes"].values()) == 4
    assert "GTC" in proc.stderr and "target hits in the last 4" in proc.stderr
    gt = ok(srl("evaluate", "state=gt", "what=rl", cwd=workspace))
    assert "gt-target0-seed0" in gt.stderr


@WORKSPACE
@pytest.mark.slow
def test_evaluate_and_plot_refuse_missing_or_unfinished_runs(srl, workspace, tmp_path):
    refused(srl("evaluate", "priors=set1", "what=srl", cwd=workspace),
            "no SRL run at outputs/small_square/srl/set1-early_fusion-seed0; run `srl train-srl env=small_square "
            "priors=set1 encoder=early_fusion seed=0` first")
    refused(srl("evaluate", "state=gt", "seed=7", "what=rl", cwd=workspace), "no RL run at outputs/small_square/rl/gt-")
    refused(srl("plot", cwd=tmp_path), "no SRL run at outputs/small_square/srl/set3-early_fusion-seed0")
    # an RL run killed after its first checkpoint is unfinished
    unfinished = workspace / "outputs/small_square/rl/unfinished"
    unfinished.mkdir(parents=True)
    (unfinished / "checkpoint.pt").write_bytes(b"")
    (unfinished / "episodes.csv").write_text("episode\n1\n2\n")
    refused(srl("evaluate", "what=rl", "rl_run=unfinished", cwd=workspace),
            "is incomplete (checkpointed after 2 episodes); continue it with its `srl train-rl ... resume=true`")
    assert not (unfinished / "metrics.json").exists()


@WORKSPACE
@pytest.mark.slow
def test_evaluate_refuses_a_run_with_non_finite_values(srl, workspace):
    import shutil

    import numpy as np

    diverged = workspace / "outputs/small_square/rl/diverged"
    shutil.copytree(workspace / RL_RUN, diverged)
    (diverged / "metrics.json").unlink(missing_ok=True)
    episodes = pd.read_csv(diverged / "episodes.csv")
    episodes.loc[2, "critic_loss"] = float("nan")  # finite before it: a loss that blew up, not an empty replay
    episodes.to_csv(diverged / "episodes.csv", index=False)
    with np.load(diverged / "trajectories.npz") as npz:
        traj = {k: npz[k] for k in npz.files}
    traj["pose"][-1] = np.nan
    np.savez(diverged / "trajectories.npz", **traj)
    proc = srl("evaluate", "what=rl", "rl_run=diverged", cwd=workspace)
    refused(proc, "has non-finite values (critic_loss in episode 3, trajectory pose): it diverged")
    assert not (diverged / "metrics.json").exists()


@WORKSPACE
@pytest.mark.slow
@pytest.mark.parametrize("content", [b"", b"PK\x03\x04cut"], ids=["empty", "truncated"])
def test_evaluate_and_plot_refuse_bad_states_of_an_srl_run_naming_the_file(srl, workspace, content):
    import shutil

    damaged = workspace / "outputs/small_square/srl/damaged"
    shutil.rmtree(damaged, ignore_errors=True)
    shutil.copytree(workspace / SRL_RUN, damaged)
    (damaged / "metrics.json").unlink(missing_ok=True)
    (damaged / "states.npz").write_bytes(content)
    for command in ("evaluate", "plot"):
        line = refused(srl(command, "what=srl", "srl_run=damaged", cwd=workspace),
                       "outputs/small_square/srl/damaged/states.npz is not a readable .npz file")
        assert "overwrite=true" in line, command
    assert not (damaged / "metrics.json").exists() and not (damaged / "figures").exists()


@WORKSPACE
@pytest.mark.slow
def test_plot_writes_the_thesis_figures_and_then_has_nothing_to_do(srl, workspace):
    ok(srl("plot", "tsne_samples=100", cwd=workspace))
    srl_figs = {p.name for p in (workspace / SRL_RUN / "figures").glob("*.png")}
    assert srl_figs == {"positions_reward.png", "pca.png", "tsne.png", "explained_variance.png", "near_wall_pca.png",
                        "neighbour_reward_difference.png"}
    rl_figs = {p.name for p in (workspace / RL_RUN / "figures").glob("*.png")}
    assert rl_figs == {"rewards.png", "visited_positions.png", "q_values.png"}
    for png in (workspace / SRL_RUN / "figures").glob("*.png"):
        assert png.read_bytes()[:4] == b"\x89PNG" and png.stat().st_size > 5000, png
    again = ok(srl("plot", "tsne_samples=100", cwd=workspace))
    assert again.stderr.count("up to date; nothing to do") == 2


@WORKSPACE
@pytest.mark.slow
def test_a_test_set_gathered_by_the_actor_generalisation(srl, workspace):
    proc = ok(srl("collect", "name=test", "samples=300", "preview_frames=2", "policy=actor",
                  "actor_run=set3-early_fusion-target0-seed0", cwd=workspace))
    assert "300 samples" in proc.stderr
    meta_cfg = (workspace / "outputs/small_square/data/test.yaml").read_text()
    assert "policy: actor" in meta_cfg
    ok(srl("evaluate", "what=srl", "test_dataset=test", cwd=workspace))
    metrics = json.loads((workspace / SRL_RUN / "metrics.json").read_text())
    assert metrics["test"]["samples"] == 300
    refused(srl("collect", "name=test2", "policy=actor", "actor_run=nope", cwd=workspace),
            "no actor at outputs/small_square/rl/nope/actor.pt")
    refused(srl("collect", "name=test2", "policy=actor", cwd=workspace), "policy=actor needs actor_run=")


def _summary(sweep_dir: Path) -> pd.DataFrame:
    assert (sweep_dir / "summary.md").exists() and (sweep_dir / "summary.png").read_bytes()[:4] == b"\x89PNG"
    return pd.read_csv(sweep_dir / "summary.csv")


@pytest.fixture(scope="module")
def two_job_sweeps(tmp_path_factory, srl) -> dict[str, tuple[Path, subprocess.CompletedProcess]]:
    """The same two-job sweep (sets 3 and 4) run with the basic and with the joblib launcher."""
    out = {}
    for launcher in ("basic", "joblib"):
        cwd = tmp_path_factory.mktemp(launcher)
        out[launcher] = cwd, ok(srl("sweep", "-m", "priors=set3,set4", *SWEEP_TINY, f"hydra/launcher={launcher}",
                                    cwd=cwd))
    return out


@SWEEPS
@pytest.mark.parametrize("launcher", ["basic", "joblib"])
@pytest.mark.slow
def test_a_two_job_sweep_runs_the_pipeline_and_writes_the_summary(srl, two_job_sweeps, launcher):
    tmp_path, proc = two_job_sweeps[launcher]
    summary = _summary(tmp_path / "outputs/multirun/sweep")
    assert summary["state"].tolist() == ["set3", "set4"] and (summary["status"] == "ok").all()
    assert summary["gtc_mean"].between(0, 1).all() and summary["hits_last100"].between(0, 4).all()
    assert summary["thesis_solved"].tolist() == [True, True]
    for run in ("srl/set3-early_fusion-seed0", "srl/set4-early_fusion-seed0", "rl/set3-early_fusion-target0-seed0"):
        assert (tmp_path / "outputs/small_square" / run / "metrics.json").exists()
        assert any((tmp_path / "outputs/small_square" / run / "figures").glob("*.png"))
    assert "summary" in proc.stderr
    assert (tmp_path / "outputs/multirun/sweep/rewards_small_square.png").read_bytes()[:4] == b"\x89PNG"
    # the multirun records its command, commit and wall time, and reports on itself over seeds
    record = json.loads((tmp_path / "outputs/multirun/sweep/sweep.json").read_text())["invocations"][-1]
    assert record["command"].startswith("srl sweep -m priors=set3,set4") and record["wall_seconds"] > 0
    assert len(record["commit"]) >= 40 and record["ended"]
    job = json.loads((tmp_path / "outputs/multirun/sweep/0/job.json").read_text())
    assert job["provenance"]["commit"] == record["commit"] and job["provenance"]["numerics_version"] >= 1
    report = pd.read_csv(tmp_path / "outputs/multirun/sweep/report/report.csv")
    assert report["state"].tolist() == ["set3", "set4"] and report["seeds"].tolist() == [1, 1]
    assert report["verdict"].tolist() == ["too few seeds"] * 2  # one seed is no claim
    assert (tmp_path / "outputs/multirun/sweep/report/hits.png").read_bytes()[:4] == b"\x89PNG"
    # the two representations side by side, with tables E.1-E.4 for each
    compare = tmp_path / "outputs/small_square/compare/sweep-target0-seed0"
    assert {"pca.png", "tsne.png", "rewards.png", "pc_correlation.md"} <= {p.name for p in compare.iterdir()}
    tables = (compare / "pc_correlation.md").read_text()
    assert "### set3-early_fusion-seed0: training data" in tables and "### set4-early_fusion-seed0" in tables
    compared = pd.read_csv(compare / "summary.csv")
    assert compared["run"].tolist() == ["set3-early_fusion-seed0", "set4-early_fusion-seed0"]
    # each representation beside the RL run this multirun made on it
    assert compared["rl_run"].tolist() == ["set3-early_fusion-target0-seed0", "set4-early_fusion-target0-seed0"]
    # both jobs shared one dataset; a direct command with the same choices finds every artefact made
    assert len(list((tmp_path / "outputs/small_square/data").glob("*.npz"))) == 1
    again = ok(srl("train-srl", "priors=set4", *SRL_TINY, "env.max_steps=20", cwd=tmp_path))
    assert "nothing to do" in again.stderr


@SWEEPS
@pytest.mark.slow
def test_the_basic_and_joblib_launchers_give_the_same_metrics(two_job_sweeps):
    frames = [_summary(cwd / "outputs/multirun/sweep").drop(columns="seconds") for cwd, _ in two_job_sweeps.values()]
    pd.testing.assert_frame_equal(*frames)


@pytest.mark.slow
def test_one_dataset_and_one_encoder_of_the_room_serve_both_targets_of_a_sweep(srl, tmp_path):
    # appendix F: the large square's one set-3 encoder, DDPG to each of its two targets
    ok(srl("sweep", "-m", "env=large_square", "env.target=0,1", *SWEEP_TINY, NO_PLOT, cwd=tmp_path))
    summary = _summary(tmp_path / "outputs/multirun/sweep")
    assert summary["status"].tolist() == ["ok", "ok"] and summary["target"].tolist() == [0, 1]
    room = tmp_path / "outputs/large_square"
    assert [p.name for p in (room / "data").glob("*.npz")] == ["train.npz"]
    runs = lambda stage: sorted(p.name for p in (room / stage).iterdir() if p.is_dir())  # noqa: E731  (no locks)
    assert runs("srl") == ["set3-early_fusion-seed0"]
    assert runs("rl") == ["set3-early_fusion-target0-seed0", "set3-early_fusion-target1-seed0"]
    # gathered with the room's own target, whose distances its rewards are
    assert read_meta(room / "data/train.npz")["config"]["env"]["target"] == 0
    target1 = load_payload(room / "rl/set3-early_fusion-target1-seed0/actor.pt", "actor", "")
    assert target1["config"]["env"]["target"] == 1
    assert target1["encoder"]["path"].endswith("large_square/srl/set3-early_fusion-seed0/encoder.pt")


@pytest.mark.slow
def test_learner_seeds_reuse_the_encoder_of_their_seed_and_are_runs_of_one_identity(srl, tmp_path):
    # seed picks the dataset's encoder, rl.seed the learner: one encoder, two learner runs on it
    ok(srl("sweep", "-m", "seed=0", "rl.seed=0,1", *SWEEP_TINY, NO_PLOT, "hydra/launcher=joblib", cwd=tmp_path))
    room = tmp_path / "outputs/small_square"
    runs = lambda stage: sorted(p.name for p in (room / stage).iterdir() if p.is_dir())  # noqa: E731  (no locks)
    assert runs("srl") == ["set3-early_fusion-seed0"]
    assert runs("rl") == ["set3-early_fusion-target0-seed0", "set3-early_fusion-target0-seed0-rl1"]
    records = [json.loads((tmp_path / f"outputs/multirun/sweep/{n}/job.json").read_text()) for n in (0, 1)]
    assert sorted(r["rl_seed"] for r in records) == [0, 1] and {r["seed"] for r in records} == {0}
    assert records[0]["identity"] == records[1]["identity"]  # the same config: one row, two runs
    first, second = (pd.read_csv(room / "rl" / name / "episodes.csv") for name in runs("rl"))
    assert not first["reward"].equals(second["reward"])  # another learner seed, other episodes
    report = pd.read_csv(tmp_path / "outputs/multirun/sweep/report/report.csv").iloc[0]
    assert (report["seeds"], report["encoders"], str(report["learner_runs"])) == (2, 1, "2")
    # the learner seed of rl.seed=0 with seed 0 is the run's own: the same run as without rl.seed
    again = ok(srl("train-rl", "state=srl", "seed=0", "rl.seed=0", *SRL_TINY, *RL_TINY, cwd=tmp_path))
    assert "already exists with this config" in again.stdout + again.stderr
    # a ground-truth run has no encoder: a learner seed of its own is refused before anything is written
    gt = srl("train-rl", "state=gt", "seed=0", "rl.seed=1", *RL_TINY, cwd=tmp_path)
    assert gt.returncode == 2 and "rl.seed" in gt.stderr and "sweep seed=" in gt.stderr
    assert "\n" not in gt.stderr.strip() and not (room / "rl/gt-target0-seed0-rl1").exists()


@pytest.mark.slow
def test_a_failing_job_is_reported_and_the_others_finish(srl, tmp_path):
    proc = srl("sweep", "-m", "env.target=0,3", *SWEEP_TINY, cwd=tmp_path)
    assert proc.returncode == 2
    summary = _summary(tmp_path / "outputs/multirun/sweep")
    assert summary["status"].tolist() == ["ok", "failed"]
    assert "env.target=3 is out of range" in summary["reason"].iloc[1]
    assert "Failed jobs" in (tmp_path / "outputs/multirun/sweep/summary.md").read_text()
    report = (tmp_path / "outputs/multirun/sweep/report/report.md").read_text()
    assert "## Failed jobs" in report and "env.target=3 is out of range" in report
    assert "env.target=3 is out of range" in proc.stderr


@pytest.mark.slow
def test_submitit_local_runs_a_sweep_job(srl, tmp_path):
    ok(srl("sweep", "-m", "seed=0", *SWEEP_TINY, NO_PLOT, "hydra/launcher=submitit_local",
           "hydra.launcher.timeout_min=10", cwd=tmp_path))
    summary = _summary(tmp_path / "outputs/multirun/sweep")
    assert summary["status"].tolist() == ["ok"]


def test_the_shipped_cluster_launcher_configs_compose(srl, tmp_path):
    slurm = ok(srl("sweep", "hydra/launcher=slurm", "--cfg", "hydra", cwd=tmp_path)).stdout
    assert "SlurmLauncher" in slurm and "cpus_per_task: 2" in slurm and "timeout_min: 180" in slurm
    local = ok(srl("sweep", "hydra/launcher=local", "--cfg", "hydra", cwd=tmp_path)).stdout
    assert "LocalLauncher" in local


@pytest.mark.slow
def test_experiment_configs_set_the_thesis_matrices(srl, tmp_path):
    from srlcli.config import compose_config

    rq1 = ok(srl("sweep", "+experiment=rq1", "--cfg", "hydra", cwd=tmp_path)).stdout
    assert "priors: set1,set2,set3,set4" in rq1 and "env: small_square,l_shape,large_square" in rq1
    assert "dir: ${out_root}/multirun/rq1" in rq1  # each experiment in its own folder, for srl report
    recommended = ok(srl("sweep", "+experiment=rq1_recommended", "--cfg", "hydra", cwd=tmp_path)).stdout
    assert "priors: set3,set4" in recommended and "env: small_square,l_shape,large_square" in recommended
    assert "seed: 0,1,2,3,4" in recommended and "dir: ${out_root}/multirun/rq1_recommended" in recommended
    learner = compose_config("sweep", ["+experiment=rq1_recommended"]).rl
    assert (learner.name, learner.algorithm) == ("recommended", "sac")  # sets 3 and 4 under the recommended learner
    gt = ok(srl("sweep", "+experiment=ground_truth", "--cfg", "job", cwd=tmp_path)).stdout
    assert "source: gt" in gt
    rq2 = ok(srl("sweep", "+experiment=rq2_large_square", "--cfg", "hydra", cwd=tmp_path)).stdout
    assert "method: early_fusion,recurrent" in rq2  # each encoder with its own prior set, chosen by the method
    rq2_thesis = ok(srl("sweep", "+experiment=rq2_thesis", "--cfg", "hydra", cwd=tmp_path)).stdout
    assert "method: late_fusion_thesis,recurrent_late_fusion_thesis" in rq2_thesis and "env.target: 0,1" in rq2_thesis
    for name in ("rq2_large_square", "rq2_l_shape_one_color", "rq2_cones", "rq2_feature", "rq2_obstacle"):
        hydra = ok(srl("sweep", f"+experiment={name}", "--cfg", "hydra", cwd=tmp_path)).stdout
        assert "seed: 0,1,2" in hydra and f"dir: ${{out_root}}/multirun/{name}" in hydra  # RQ2 rows over 3 seeds


def test_the_thesis_experiments_use_the_thesis_encoder_as_its_text_describes_it():
    """rq1_thesis and rq2_thesis: fig. 4.5's late fusion (4.2.2: 3x3 convolutions of stride 1, batch norm
    after each, sigma 1e-6 noise on the output, streams concatenated before one final dense layer; the lidar
    filters fewer than fig. 4.7's 32), and for RQ2 fig. 4.8's LSTMs on those streams with set3_recurrent."""
    from torch import nn

    from srlcli.config import compose_config
    from srlcli.srl.encoders import ObservationSpec, build_encoder, encoder_options

    # 4.2.2: "Each of the convolutional layers in the network has a kernel size of 3 and a stride of 1", "After
    # each convolutional layer, a batch normalisation layer ... is added", "At the output of the network, gaussian
    # noise is added, with sigma = 10^-6", "The two streams are concatenated before going into the final Dense
    # layer"; of fig. 4.7 against 4.5: "The number of filters for the lidar sensor data is increased to 32";
    # "The network architecture presented in Figure 4.5 is used in all experiments unless specified otherwise".
    cfg = compose_config("sweep", ["+experiment=rq1_thesis"])
    assert (cfg.encoder.arch, cfg.priors.name) == ("late_fusion", "set3")
    assert list(cfg.encoder.camera_channels) == [32, 64] and list(cfg.encoder.lidar_channels) == [16]
    encoder = build_encoder("late_fusion", ObservationSpec((24, 32, 3), 40, 3.5),
                            **encoder_options(dict(cfg.encoder)))
    convs = [m for m in encoder.modules() if isinstance(m, nn.Conv1d | nn.Conv2d)]
    assert len(convs) == 3 and all(c.kernel_size in ((3,), (3, 3)) and c.stride in ((1,), (1, 1)) for c in convs)
    mods = list(encoder.modules())
    assert all(isinstance(mods[mods.index(c) + 1], nn.BatchNorm1d | nn.BatchNorm2d) for c in convs)
    assert isinstance(encoder.fusion, nn.Linear) and encoder.output_noise_std == 1e-6  # one linear layer after
    for method, (arch, base, priors) in {"late_fusion_thesis": ("late_fusion", None, "set3"),
                                         "recurrent_late_fusion_thesis": ("recurrent", "late_fusion",
                                                                          "set3_recurrent")}.items():
        cfg = compose_config("sweep", ["+experiment=rq2_thesis", f"method={method}"])
        assert (cfg.encoder.arch, cfg.encoder.get("base"), cfg.priors.name) == (arch, base, priors)
        assert list(cfg.encoder.camera_channels) == [32, 64] and list(cfg.encoder.lidar_channels) == [16]
