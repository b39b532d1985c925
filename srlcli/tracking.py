"""Experiment trackers: where train-srl, train-rl and plot report a run besides its own files (``logger=``).

One small interface and three trackers: ``csv`` reports nowhere besides the run's own files (losses.csv,
episodes.csv, config.yaml, figures/), ``tensorboard`` writes event files, ``mlflow`` logs to a tracking store
or server. A tracker names the run as its folder under out_root (``small_square/srl/set3-early_fusion-seed0``).
TensorBoard and MLflow are imported only when chosen, so ``logger=csv`` costs nothing. A tracker writes nothing
into the run's folder and no identity holds it: a run's files are the same whichever tracker it reported to.
"""

from __future__ import annotations

import logging
import time
import urllib.error
import urllib.parse
import urllib.request
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Protocol

import yaml

from srlcli.errors import TrackerError
from srlcli.runs import flatten, tracked_run_name
from srlcli.schema import LoggerConfig

# The step the config and the figures are logged at: before every epoch and episode (1, 2, ...), so that a
# resumed run, which replaces the steps after its checkpoint, keeps them.
START_STEP = 0


class Tracker(Protocol):
    """What a stage reports a run through, all of it after ``start``.

    ``start(replace_from)`` opens the tracker's record of the run. ``replace_from`` is the first step this
    session logs, and what the record holds from that step on is replaced: 0 for a run trained afresh (a new
    record), k + 1 for one resumed after step k (its record goes on); None adds to the latest record, or makes
    one (plot's figures). ``close(status)`` ends it as FINISHED, FAILED or KILLED; a tracker never started
    closes without a trace.
    """

    def start(self, replace_from: int | None) -> None: ...

    def log_config(self, config: Mapping[str, Any]) -> None: ...

    def log_metrics(self, step: int, metrics: Mapping[str, float]) -> None: ...

    def log_figure(self, path: Path) -> None: ...

    def close(self, status: str) -> None: ...


class CsvTracker:
    """logger=csv: the run's own files are its record; nothing is written besides them."""

    def __init__(self, c: LoggerConfig, name: str):
        pass

    def start(self, replace_from: int | None) -> None:
        pass

    def log_config(self, config: Mapping[str, Any]) -> None:
        pass

    def log_metrics(self, step: int, metrics: Mapping[str, float]) -> None:
        pass

    def log_figure(self, path: Path) -> None:
        pass

    def close(self, status: str) -> None:
        pass


class TensorBoardTracker:
    """logger=tensorboard: a folder of event files per run, ``<save_dir>/<run name>/``: each metric a scalar
    per step (epoch or episode), the config as text (YAML), each figure as an image holding the PNG's bytes."""

    def __init__(self, c: LoggerConfig, name: str):
        self.name, self.folder = name, Path(c.save_dir) / name
        self._writer = None

    def start(self, replace_from: int | None) -> None:
        from tensorboard.compat.proto.event_pb2 import Event, SessionLog
        from tensorboard.summary.writer.event_file_writer import EventFileWriter

        try:
            self.folder.mkdir(parents=True, exist_ok=True)
            if replace_from == 0:  # trained afresh: the record of the run it replaces goes with that run
                for old in self.folder.glob("events.out.tfevents.*"):
                    old.unlink()
            self._writer = EventFileWriter(str(self.folder))
        except OSError as exc:
            raise TrackerError(f"logger=tensorboard cannot write to {self.folder}: {exc.strerror or exc}; "
                               "set logger.save_dir=<a writable folder>") from None
        if replace_from:  # resumed: readers drop what an earlier session logged from this step on
            self._add(Event(step=replace_from, session_log=SessionLog(status=SessionLog.START)))

    def log_config(self, config: Mapping[str, Any]) -> None:
        from tensorboard.plugins.text.summary_v2 import text_pb

        text = yaml.safe_dump(dict(config), sort_keys=False)
        self._add_summary(START_STEP, text_pb("config", "".join(f"    {line}\n" for line in text.splitlines())))

    def log_metrics(self, step: int, metrics: Mapping[str, float]) -> None:
        from tensorboard.compat.proto.summary_pb2 import Summary

        self._add_summary(step, Summary(value=[Summary.Value(tag=key, simple_value=float(value))
                                               for key, value in metrics.items()]))

    def log_figure(self, path: Path) -> None:
        from PIL import Image
        from tensorboard.compat.proto.summary_pb2 import Summary

        with Image.open(path) as im:
            height, width, channels = im.height, im.width, len(im.getbands())
        image = Summary.Image(height=height, width=width, colorspace=channels, encoded_image_string=path.read_bytes())
        self._add_summary(START_STEP, Summary(value=[Summary.Value(tag=f"figures/{path.stem}", image=image)]))

    def close(self, status: str) -> None:
        if self._writer is not None:
            self._writer.close()
            self._writer = None

    def _add_summary(self, step: int, summary) -> None:
        from tensorboard.compat.proto.event_pb2 import Event

        self._add(Event(step=step, summary=summary))
        self._writer.flush()  # a TensorBoard open meanwhile shows each epoch or episode as it ends

    def _add(self, event) -> None:
        event.wall_time = time.time()
        self._writer.add_event(event)


class MlflowTracker:
    """logger=mlflow: an MLflow run named after the run's folder, in experiment ``logger.experiment``: each
    metric per step (epoch or episode), the config as params (its keys dotted, values up to 500 characters) and
    whole as the artifact config.yaml, each figure as an artifact in figures/."""

    def __init__(self, c: LoggerConfig, name: str):
        self.c, self.name = c, name
        self._client, self._run_id = None, None

    def start(self, replace_from: int | None) -> None:
        _check_server(self.c.tracking_uri)
        store = _sqlite_file(self.c.tracking_uri)
        if store is not None:
            try:
                store.parent.mkdir(parents=True, exist_ok=True)
            except OSError as exc:
                raise TrackerError(f"logger=mlflow cannot make its store's folder {store.parent}: "
                                   f"{exc.strerror or exc}; set out_root or logger.tracking_uri elsewhere") from None
            for chatty in ("mlflow.store.db.utils", "alembic.runtime.migration"):  # "creating tables" on every start
                logging.getLogger(chatty).setLevel(logging.WARNING)
        from mlflow.tracking import MlflowClient

        with self._errors("open the tracking store"):
            self._client = MlflowClient(tracking_uri=self.c.tracking_uri)
            location = Path(self.c.artifact_location).resolve().as_uri() \
                if store is not None and self.c.artifact_location else None
            experiment_id = _experiment_id(self._client, self.c.experiment, location)
            latest = None if replace_from == 0 else self._client.search_runs(
                [experiment_id], filter_string=f"attributes.run_name = '{self.name}'",
                order_by=["attributes.start_time DESC"], max_results=1)
            if latest:
                self._run_id = latest[0].info.run_id
                self._client.update_run(self._run_id, status="RUNNING")
            else:
                env = self.name.split("/")[0]
                self._run_id = self._client.create_run(experiment_id, run_name=self.name,
                                                       tags={"env": env}).info.run_id

    def log_config(self, config: Mapping[str, Any]) -> None:
        from mlflow.entities import Param

        params = [Param(key, str(value)) for key, value in flatten(config).items() if len(str(value)) <= 500]
        with self._errors("log the config"):
            for i in range(0, len(params), 100):  # MLflow takes at most 100 params a call
                self._client.log_batch(self._run_id, params=params[i:i + 100])
            self._client.log_text(self._run_id, yaml.safe_dump(dict(config), sort_keys=False), "config.yaml")

    def log_metrics(self, step: int, metrics: Mapping[str, float]) -> None:
        from mlflow.entities import Metric

        now_ms = int(time.time() * 1000)
        with self._errors("log metrics"):
            self._client.log_batch(self._run_id, metrics=[Metric(key, float(value), now_ms, step)
                                                          for key, value in metrics.items()])

    def log_figure(self, path: Path) -> None:
        with self._errors("log a figure"):
            self._client.log_artifact(self._run_id, str(path), artifact_path="figures")

    def close(self, status: str) -> None:
        if self._run_id is not None:
            with self._errors("end the run"):
                self._client.set_terminated(self._run_id, status)
            self._run_id = None

    @contextmanager
    def _errors(self, doing: str) -> Iterator[None]:
        """Turns MLflow's errors into one-line TrackerErrors naming the store."""
        from mlflow.exceptions import MlflowException

        try:
            yield
        except MlflowException as exc:
            first = str(exc.message).strip().splitlines()[0] if str(exc.message).strip() else type(exc).__name__
            raise TrackerError(f"logger=mlflow could not {doing} at {self.c.tracking_uri}: {first[:400]}; check "
                               "logger.tracking_uri (conf/logger/mlflow.yaml's default is a local store)") from None


TRACKERS: dict[str, type] = {"csv": CsvTracker, "tensorboard": TensorBoardTracker, "mlflow": MlflowTracker}


@contextmanager
def tracking(c: LoggerConfig, out_root: str | Path, run_dir: Path) -> Iterator[Tracker]:
    """Yields the tracker of the run in ``run_dir``, not yet started (a stage that finds its run done starts
    none), once ``check_tracker`` has found it can be written; when the block ends, a started one is closed:
    FINISHED, FAILED if the block raised, KILLED on Ctrl-C."""
    check_tracker(c)  # a store that cannot be written or reached stops the stage here, before its work
    tracker: Tracker = TRACKERS[c.kind](c, tracked_run_name(out_root, run_dir))
    try:
        yield tracker
    except BaseException as exc:
        try:
            tracker.close("KILLED" if isinstance(exc, KeyboardInterrupt) else "FAILED")
        except TrackerError:  # the error that ended the block is the one to report
            pass
        raise
    tracker.close("FINISHED")


def log_figures(c: LoggerConfig, out_root: str | Path, run_dir: Path, figures: list[Path]) -> None:
    """Adds ``figures`` to the tracker's record of the run in ``run_dir`` (logger=csv: to nothing)."""
    with tracking(c, out_root, run_dir) as tracker:
        tracker.start(replace_from=None)
        for path in figures:
            tracker.log_figure(path)


def check_tracker(c: LoggerConfig) -> None:
    """Raises TrackerError when the chosen tracker cannot be written or reached: a TensorBoard folder or an
    MLflow store (a SQLite file, a file store) on a folder that takes no file, an MLflow server or database
    server that does not answer. For a stage to stop before its work rather than after it (MLflow itself
    retries an unwritable store for about two minutes); writes nothing."""
    if c.kind == "tensorboard":
        problem = _unwritable(Path(c.save_dir))
        if problem:
            raise TrackerError(f"logger=tensorboard cannot write to {c.save_dir}: {problem}; set "
                               "logger.save_dir=<a writable folder>")
    if c.kind != "mlflow":
        return
    uri = c.tracking_uri
    _check_server(uri)
    scheme = urllib.parse.urlsplit(uri).scheme
    local = _sqlite_file(uri) or (Path(urllib.parse.urlsplit(uri).path) if scheme in ("", "file") else None)
    problem = _unwritable(local) if local is not None else _unreachable_database(uri)
    if problem:
        raise TrackerError(f"logger=mlflow cannot {'write' if local is not None else 'reach'} its tracking store "
                           f"{uri}: {problem}; give logger.tracking_uri=sqlite:///<a writable folder>/mlflow.db "
                           "(or a server that answers), or leave it at its default, a store under out_root")


def _unwritable(path: Path) -> str | None:
    """Why nothing can be written at ``path`` (a file, or a folder made if missing), or None: a file there must
    open for writing, and a new file must be possible in its folder, or in its nearest one that exists (tried
    and removed at once: nothing is left)."""
    import tempfile

    path = path.absolute()
    existing = next(p for p in (path, *path.parents) if p.exists())
    if existing != path and not existing.is_dir():
        return f"{existing} is a file, not a folder"
    folder = existing if existing.is_dir() else existing.parent
    for tried in ([existing] if existing.is_file() else []) + [folder]:
        try:
            if tried.is_file():
                with open(tried, "r+b"):  # opened for writing; nothing written
                    pass
            else:
                with tempfile.NamedTemporaryFile(dir=tried, prefix=".srl-write-test-"):
                    pass
        except OSError as exc:
            return f"{tried}: {exc.strerror or exc}"
    return None


_DATABASE_PORTS = {"postgresql": 5432, "mysql": 3306, "mssql": 1433}


def _unreachable_database(uri: str) -> str | None:
    """Why the database server of an SQL store (postgresql://, mysql://, mssql://, with or without a driver
    after '+') does not answer, or None; MLflow retries a down one for minutes before it gives up."""
    import socket

    parts = urllib.parse.urlsplit(uri)
    port = _DATABASE_PORTS.get(parts.scheme.split("+")[0])
    if port is None or not parts.hostname:
        return None
    try:
        with socket.create_connection((parts.hostname, parts.port or port), timeout=5):
            return None
    except OSError as exc:
        return f"{parts.hostname}:{parts.port or port} does not answer ({exc.strerror or exc})"


def _check_server(uri: str) -> None:
    """Raises TrackerError when ``uri`` names a tracking server (http, https) that does not answer; any answer,
    an error status too, means it is there."""
    if not uri.startswith(("http://", "https://")):
        return
    try:
        with urllib.request.urlopen(f"{uri.rstrip('/')}/health", timeout=5):
            pass
    except urllib.error.HTTPError:
        return
    except OSError as exc:  # URLError, a timeout, a refused connection
        reason = getattr(exc, "reason", None) or exc
        raise TrackerError(f"logger=mlflow cannot reach the tracking server at {uri} ({reason}); start it "
                           "(`mlflow server --host <host> --port <port>`), or leave logger.tracking_uri at its "
                           "default, a local store under out_root") from None


def _sqlite_file(uri: str) -> Path | None:
    """The database file of a ``sqlite:///<path>`` store (``sqlite:////abs`` is absolute); None for others."""
    prefix = "sqlite:///"
    return Path(uri[len(prefix):]) if uri.startswith(prefix) else None


def _experiment_id(client, name: str, artifact_location: str | None) -> str:
    """The id of experiment ``name``, made if it does not exist (by a parallel sweep job meanwhile, too)."""
    from mlflow.exceptions import MlflowException

    found = client.get_experiment_by_name(name)
    if found is not None:
        return found.experiment_id
    try:
        return client.create_experiment(name, artifact_location=artifact_location)
    except MlflowException:
        found = client.get_experiment_by_name(name)
        if found is None:
            raise
        return found.experiment_id
