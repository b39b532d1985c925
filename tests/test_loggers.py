"""`logger=csv | tensorboard | mlflow` on real tiny runs: what each tracker holds, read back with that tracker's own
reader (TensorBoard's EventAccumulator, MLflow's MlflowClient) against the run's own files; the same run and the
same files whichever tracker reports it; and the refusals."""

from __future__ import annotations

import re
import shutil
import socket
import subprocess
import sys
import textwrap
from pathlib import Path

import pandas as pd
import pytest
import yaml
from conftest import refused
from hydra.errors import MissingConfigException
from mlflow.tracking import MlflowClient
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator
from tensorboard.util import tensor_util

from srlcli.config import compose_config
from srlcli.errors import ConfigError
from srlcli.schema import (
    LoggerConfig,
    PlotConfig,
    SweepConfig,
    TrainRlConfig,
    TrainSrlConfig,
    to_object,
    validate_plot,
    validate_sweep,
    validate_train_rl,
    validate_train_srl,
)
from srlcli.sweep import stage_config
from srlcli.tracking import tracking

# One job of the pipeline, tiny but real: train-srl, train-rl on its encoder and plot, in one process.
SWEEP_TINY = ("stages=[train_srl,train_rl,plot]", "priors.epochs=2", "priors.batch_size=64", "rl.episodes=2",
              "env.max_steps=20", "rl.batch_size=16", "plot.tsne_samples=100")
SRL_RUN, RL_RUN = "small_square/srl/set3-early_fusion-seed0", "small_square/rl/set3-early_fusion-target0-seed0"
WORKSPACE = pytest.mark.xdist_group("loggers_workspace")  # its tests on one worker, which builds it once


def ok(proc: subprocess.CompletedProcess) -> subprocess.CompletedProcess:
    assert proc.returncode == 0, proc.stderr
    # no FutureWarning or deprecation from a tracker's library (MLflow's store, its database layer, TensorBoard)
    assert not re.search(r"(mlflow|tensorboard|alembic|sqlalchemy)\S*:\d+: \w*Warning", proc.stderr), proc.stderr
    return proc


def pngs(run_dir: Path) -> dict[str, bytes]:
    """The run's figures (its stage's own PNG and those `srl plot` drew) by name, with their bytes."""
    return {p.stem: p.read_bytes() for p in [*run_dir.glob("*.png"), *(run_dir / "figures").glob("*.png")]}


def config_yaml(run_dir: Path) -> dict:
    return yaml.safe_load((run_dir / "config.yaml").read_text())


def csv_column(frame: pd.DataFrame, step: str, column: str) -> list[tuple[int, float]]:
    return [(int(s), float(v)) for s, v in zip(frame[step], frame[column], strict=True)]


def files_under(folder: Path) -> set[str]:
    return {p.relative_to(folder).as_posix() for p in folder.rglob("*") if p.is_file()}


@pytest.fixture(scope="module")
def workspace(tmp_path_factory, srl) -> Path:
    """A folder with a real 300-sample small-square dataset (outputs/small_square/data/) that every run here
    trains on."""
    cwd = tmp_path_factory.mktemp("loggers")
    ok(srl("collect", "samples=300", "preview_frames=2", cwd=cwd))
    return cwd


@pytest.fixture(scope="module")
def new_out_root(workspace, tmp_path_factory):
    """``new_out_root()`` returns a fresh out_root holding the workspace's dataset, for runs of their own."""
    def _make() -> Path:
        root = tmp_path_factory.mktemp("out_root")
        shutil.copytree(workspace / "outputs/small_square/data", root / "small_square/data")
        return root

    return _make


@pytest.fixture(scope="module")
def tensorboard_runs(srl, new_out_root) -> Path:
    """The out_root of a sweep job reported with logger=tensorboard."""
    root = new_out_root()
    ok(srl("sweep", *SWEEP_TINY, f"out_root={root}", "logger=tensorboard", cwd=root))
    return root


@pytest.fixture(scope="module")
def mlflow_runs(srl, new_out_root) -> Path:
    """The out_root of a sweep job reported with logger=mlflow (its default local store)."""
    root = new_out_root()
    ok(srl("sweep", *SWEEP_TINY, f"out_root={root}", "logger=mlflow", cwd=root))
    return root


# TensorBoard


def events(folder: Path) -> EventAccumulator:
    assert folder.is_dir(), f"no TensorBoard run at {folder}"
    acc = EventAccumulator(str(folder), size_guidance={"scalars": 0, "images": 0, "tensors": 0})
    acc.Reload()
    return acc


def scalars(acc: EventAccumulator, tag: str) -> list[tuple[int, float]]:
    return [(e.step, e.value) for e in acc.Scalars(tag)]


@WORKSPACE
@pytest.mark.slow
def test_tensorboard_holds_each_epochs_losses_as_in_losses_csv(tensorboard_runs):
    acc = events(tensorboard_runs / "tensorboard" / SRL_RUN)
    losses = pd.read_csv(tensorboard_runs / SRL_RUN / "losses.csv")
    assert set(acc.Tags()["scalars"]) == set(losses.columns) - {"epoch"}
    for column in set(losses.columns) - {"epoch"}:
        logged = scalars(acc, column)
        assert [s for s, _ in logged] == [1, 2]
        # losses.csv keeps 6 significant digits, TensorBoard a float32
        assert [v for _, v in logged] == pytest.approx([v for _, v in csv_column(losses, "epoch", column)], rel=1e-5)


@WORKSPACE
@pytest.mark.slow
def test_tensorboard_holds_each_episodes_metrics_as_in_episodes_csv(tensorboard_runs):
    acc = events(tensorboard_runs / "tensorboard" / RL_RUN)
    episodes = pd.read_csv(tensorboard_runs / RL_RUN / "episodes.csv")
    for column in ("reward", "terminal_reward", "steps", "sigma"):
        logged = scalars(acc, column)
        assert [s for s, _ in logged] == [1, 2]
        assert [v for _, v in logged] == pytest.approx([v for _, v in csv_column(episodes, "episode", column)],
                                                       rel=1e-5)
    assert [v for _, v in scalars(acc, "target_hit")] == [float(o == "target") for o in episodes["outcome"]]


@WORKSPACE
@pytest.mark.slow
def test_tensorboard_holds_the_config_and_the_figures_of_each_run(tensorboard_runs):
    for run in (SRL_RUN, RL_RUN):
        acc = events(tensorboard_runs / "tensorboard" / run)
        text = tensor_util.make_ndarray(acc.Tensors("config")[0].tensor_proto).item().decode()
        assert yaml.safe_load(textwrap.dedent(text)) == config_yaml(tensorboard_runs / run)
        figures = pngs(tensorboard_runs / run)
        assert len(figures) >= 4  # the stage's own figure and `srl plot`'s
        assert set(acc.Tags()["images"]) == {f"figures/{name}" for name in figures}
        for name, data in figures.items():  # the PNG as written, byte for byte
            assert acc.Images(f"figures/{name}")[-1].encoded_image_string == data


def test_tensorboard_replaces_what_a_run_logged_after_its_checkpoint_and_a_fresh_run_everything(tmp_path):
    c = LoggerConfig(kind="tensorboard", save_dir=str(tmp_path / "tensorboard"))
    run_dir = tmp_path / "small_square/rl/r"

    def session(replace_from: int, rewards: dict[int, float]) -> list[tuple[int, float]]:
        with tracking(c, tmp_path, run_dir) as tracker:
            tracker.start(replace_from)
            for step, reward in rewards.items():
                tracker.log_metrics(step, {"reward": reward})
        return scalars(events(tmp_path / "tensorboard/small_square/rl/r"), "reward")

    session(0, {1: 1.0, 2: 2.0, 3: 3.0})  # killed after episode 3, its checkpoint after episode 2
    assert session(3, {3: 30.0, 4: 40.0}) == [(1, 1.0), (2, 2.0), (3, 30.0), (4, 40.0)]  # resumed
    assert session(0, {1: -1.0}) == [(1, -1.0)]  # trained afresh (overwrite=true)


# MLflow


@pytest.fixture(scope="module")
def mlflow_client(mlflow_runs) -> MlflowClient:
    store = mlflow_runs / "mlruns/mlflow.db"
    assert store.exists()
    return MlflowClient(tracking_uri=f"sqlite:///{store}")


def mlflow_run(client: MlflowClient, name: str):
    experiment = client.get_experiment_by_name("srl")
    runs = client.search_runs([experiment.experiment_id], filter_string=f"attributes.run_name = '{name}'")
    assert len(runs) == 1, [r.info.run_name for r in runs]
    assert runs[0].info.status == "FINISHED"
    return runs[0]


def history(client: MlflowClient, run_id: str, key: str) -> list[tuple[int, float]]:
    return sorted((m.step, m.value) for m in client.get_metric_history(run_id, key))


@WORKSPACE
@pytest.mark.slow
def test_mlflow_holds_each_epochs_losses_as_in_losses_csv(mlflow_runs, mlflow_client):
    run = mlflow_run(mlflow_client, SRL_RUN)
    losses = pd.read_csv(mlflow_runs / SRL_RUN / "losses.csv")
    assert set(run.data.metrics) == set(losses.columns) - {"epoch"}
    for column in set(losses.columns) - {"epoch"}:
        logged = history(mlflow_client, run.info.run_id, column)
        assert [s for s, _ in logged] == [1, 2]
        assert [v for _, v in logged] == pytest.approx([v for _, v in csv_column(losses, "epoch", column)], rel=1e-5)


@WORKSPACE
@pytest.mark.slow
def test_mlflow_holds_each_episodes_metrics_as_in_episodes_csv(mlflow_runs, mlflow_client):
    run = mlflow_run(mlflow_client, RL_RUN)
    episodes = pd.read_csv(mlflow_runs / RL_RUN / "episodes.csv")
    for column in ("reward", "terminal_reward", "steps"):
        logged = history(mlflow_client, run.info.run_id, column)
        assert [s for s, _ in logged] == [1, 2]
        assert [v for _, v in logged] == pytest.approx([v for _, v in csv_column(episodes, "episode", column)],
                                                       rel=1e-5)
    hits = [v for _, v in history(mlflow_client, run.info.run_id, "target_hit")]
    assert hits == [float(o == "target") for o in episodes["outcome"]]


@WORKSPACE
@pytest.mark.slow
def test_mlflow_holds_the_config_and_the_figures_of_each_run(mlflow_runs, mlflow_client, tmp_path):
    for run_name in (SRL_RUN, RL_RUN):
        run = mlflow_run(mlflow_client, run_name)
        assert run.data.tags["env"] == "small_square"
        assert run.data.params["seed"] == "0" and run.data.params["env.name"] == "small_square"
        assert run.data.params["run"] == run_name.split("/")[-1]
        got = Path(mlflow_client.download_artifacts(run.info.run_id, "", str(tmp_path / run_name)))
        assert yaml.safe_load((got / "config.yaml").read_text()) == config_yaml(mlflow_runs / run_name)
        figures = pngs(mlflow_runs / run_name)
        assert len(figures) >= 4
        assert {p.stem: p.read_bytes() for p in (got / "figures").glob("*.png")} == figures


# Identity: the tracker is no part of a run


@WORKSPACE
@pytest.mark.slow
def test_a_run_made_with_logger_csv_writes_nothing_else_and_is_reused_with_any_tracker(srl, new_out_root):
    root = new_out_root()
    stages = ("stages=[train_srl,train_rl]", *SWEEP_TINY[1:-1], f"out_root={root}")
    before = files_under(root)
    ok(srl("sweep", *stages, cwd=root))  # logger=csv, the default
    made = {f for f in files_under(root) - before if not f.endswith(".lock")}
    assert made == {f"{SRL_RUN}/{name}" for name in ("encoder.pt", "losses.csv", "losses.png", "states.npz",
                                                     "config.yaml")} | \
        {f"{RL_RUN}/{name}" for name in ("episodes.csv", "episodes.png", "trajectories.npz", "actor.pt", "critic.pt",
                                         "config.yaml", "evaluation.csv")}  # the runs' own files, nothing else
    assert "logger" not in config_yaml(root / SRL_RUN) and "logger" not in config_yaml(root / RL_RUN)
    trained = {f: (root / f).stat().st_mtime_ns for f in made}
    for tracker in ("tensorboard", "mlflow"):
        again = ok(srl("sweep", *stages, f"logger={tracker}", cwd=root))
        assert again.stderr.count("already exists with this config; nothing to do") == 2  # not refused
        assert {f: (root / f).stat().st_mtime_ns for f in made} == trained  # not retrained
        assert {f for f in files_under(root) - before if not f.endswith(".lock")} == made  # nor reported


# Refusals


@pytest.mark.parametrize(("overrides", "needle"), [
    (("logger.tracking_uri=sqlite:///x.db",), "logger.tracking_uri='sqlite:///x.db' is read by logger=mlflow only, "
                                              "but this run's logger is csv: add logger=mlflow"),
    (("logger=tensorboard", "logger.experiment=mine"), "read by logger=mlflow only"),
    (("logger=mlflow", "logger.experiment="), "logger.experiment is empty, and logger=mlflow needs it"),
    (("logger=tensorboard", "logger.save_dir="), "logger.save_dir is empty"),
    (("logger.kind=wandb",), "logger.kind='wandb' is unknown; choose logger=csv, logger=tensorboard, logger=mlflow"),
])
def test_a_logger_key_the_tracker_does_not_take_is_refused_naming_the_fix(overrides, needle):
    with pytest.raises(ConfigError, match="^[^\n]+$") as info:
        validate_train_srl(to_object(compose_config("train_srl", overrides), TrainSrlConfig))
    assert needle in str(info.value)


@pytest.mark.parametrize(("command", "schema", "validate"), [
    ("train_rl", TrainRlConfig, validate_train_rl), ("plot", PlotConfig, validate_plot),
    ("sweep", SweepConfig, validate_sweep)])
def test_every_command_that_reports_checks_its_logger(command, schema, validate):
    with pytest.raises(ConfigError, match="logger.tracking_uri='x' is read by logger=mlflow only"):
        validate(to_object(compose_config(command, ["logger.tracking_uri=x"]), schema))


def test_a_sweep_hands_its_logger_to_the_stages_that_report():
    cfg = compose_config("sweep", ["logger=tensorboard", "out_root=elsewhere"])
    for stage in ("train_srl", "train_rl", "plot"):
        logger = stage_config(stage, cfg).logger
        assert (logger.kind, logger.save_dir) == ("tensorboard", "elsewhere/tensorboard")
    for stage in ("collect", "evaluate"):
        assert "logger" not in stage_config(stage, cfg)


@WORKSPACE
@pytest.mark.slow
def test_an_unreachable_tracking_server_stops_the_run_before_it_writes(srl, workspace):
    with socket.socket() as s:  # a port nothing listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    uri = f"http://127.0.0.1:{port}"
    line = refused(srl("train-srl", "priors.epochs=1", "run=down", "logger=mlflow", f"logger.tracking_uri={uri}",
                       cwd=workspace), f"cannot reach the tracking server at {uri}")
    assert "start it" in line and "logger.tracking_uri" in line
    assert not (workspace / "outputs/small_square/srl/down").exists()


def test_an_unknown_tracker_is_refused_by_the_group_with_its_choices():
    with pytest.raises(MissingConfigException) as info:
        compose_config("train_rl", ["logger=wandb"])
    assert sorted(info.value.options) == ["csv", "mlflow", "tensorboard"]  # the CLI's line lists them


def test_logger_csv_imports_neither_tensorboard_nor_mlflow():
    code = ("import sys, srlcli.cli, srlcli.train_srl, srlcli.train_rl, srlcli.plot, srlcli.sweep, srlcli.tracking; "
            "print(sorted({m.split('.')[0] for m in sys.modules} & {'tensorboard', 'mlflow'}))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"
