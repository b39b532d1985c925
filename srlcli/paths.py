"""Where configs and artefacts live: the one place that knows file names and layout."""

from __future__ import annotations

import os
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from importlib import resources
from pathlib import Path

from srlcli.errors import ArtefactError


def conf_dir() -> Path:
    """Returns the Hydra config folder: ``conf/`` in a checkout, ``srlcli/conf`` in an installed wheel."""
    return Path(str(resources.files("srlcli.conf")))


def asset_path(name: str) -> Path:
    """Returns the path of a packaged asset such as the robot's URDF."""
    return Path(str(resources.files("srlcli.sim") / "assets" / name))


def env_dir(out_root: str | Path, env_name: str) -> Path:
    return Path(out_root) / env_name


def dataset_path(out_root: str | Path, env_name: str, name: str) -> Path:
    """outputs/<env>/data/<name>.npz"""
    return env_dir(out_root, env_name) / "data" / f"{name}.npz"


def dataset_config_path(dataset: Path) -> Path:
    """The resolved config written beside a dataset: <name>.yaml."""
    return dataset.with_suffix(".yaml")


def dataset_preview_path(dataset: Path) -> Path:
    """The preview figure written beside a dataset: <name>.preview.png."""
    return dataset.with_suffix(".preview.png")


def ensure_writable_dir(folder: Path) -> None:
    """Creates ``folder`` if needed and proves a file can be written there; raises ArtefactError if not."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=folder, prefix=".write-test-"):
            pass
    except OSError as exc:
        raise ArtefactError(
            f"cannot write to output folder {folder}: {exc.strerror or exc}; set out_root=<a writable folder>"
        ) from None


@contextmanager
def atomic_write(path: Path) -> Iterator[Path]:
    """Yields a temporary path beside ``path``; renames it onto ``path`` only if the block succeeds."""
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def srl_run_dir(out_root: str | Path, env_name: str, run: str) -> Path:
    """outputs/<env>/srl/<run>/ : encoder.pt, losses.csv, states.npz, config.yaml, losses.png"""
    return env_dir(out_root, env_name) / "srl" / run


SRL_FILES = {"encoder": "encoder.pt", "losses": "losses.csv", "states": "states.npz", "config": "config.yaml",
             "losses_plot": "losses.png", "train_state": "train_state.pt"}  # train_state: while it trains


def rl_run_dir(out_root: str | Path, env_name: str, run: str) -> Path:
    """outputs/<env>/rl/<run>/ : episodes.csv, episodes.png, trajectories.npz, actor.pt, critic.pt, config.yaml"""
    return env_dir(out_root, env_name) / "rl" / run


RL_FILES = {"episodes": "episodes.csv", "trajectories": "trajectories.npz", "actor": "actor.pt",
            "critic": "critic.pt", "config": "config.yaml", "checkpoint": "checkpoint.pt",
            "episodes_plot": "episodes.png"}


def tracked_run_name(out_root: str | Path, run_dir: Path) -> str:
    """Returns the name a run has in an experiment tracker: its folder under out_root, as
    ``<env>/srl/<run>`` or ``<env>/rl/<run>``, so the tracker and the folder name it alike."""
    return Path(run_dir).relative_to(Path(out_root)).as_posix()


# A multirun's folder (hydra.sweep.dir): <n>/job.json per job and sweep.json for the whole multirun.
SWEEP_FILES = {"job": "job.json", "sweep": "sweep.json"}


def sweep_job_dirs(sweep_dir: Path) -> list[Path]:
    """The job folders of a multirun (<sweep>/<n>/), in job order, with a record or not (still running)."""
    return sorted((p for p in Path(sweep_dir).iterdir() if p.is_dir() and p.name.isdigit()),
                  key=lambda p: int(p.name)) if Path(sweep_dir).is_dir() else []


def read_job_records(sweep_dir: Path) -> list[dict]:
    """Every job.json of a multirun, in job order."""
    import json

    files = [d / SWEEP_FILES["job"] for d in sweep_job_dirs(sweep_dir)]
    return [json.loads(f.read_text()) for f in files if f.exists()]


def read_sweep_record(sweep_dir: Path) -> dict | None:
    """A multirun's sweep.json (command, commit, machine, start, end, wall time), or None."""
    import json

    path = Path(sweep_dir) / SWEEP_FILES["sweep"]
    return json.loads(path.read_text()) if path.exists() else None


def compare_dir(out_root: str | Path, env_name: str, name: str) -> Path:
    """outputs/<env>/compare/<name>/ : the SRL runs of one room side by side (srl compare)"""
    return env_dir(out_root, env_name) / "compare" / name


def calibrate_dir(out_root: str | Path, env_name: str, name: str) -> Path:
    """outputs/<env>/calibrate/<name>/ : calibration.md, calibration.csv, episode_lengths.png, runs/"""
    return env_dir(out_root, env_name) / "calibrate" / name


CALIBRATE_FILES = {"markdown": "calibration.md", "rows": "calibration.csv", "lengths": "episode_lengths.png",
                   "runs": "runs"}


def report_dir(out_root: str | Path, name: str) -> Path:
    """outputs/report/<name>/ : report.md, report.csv, improvement.csv, hits.png, rewards_<env>_target<t>.png"""
    return Path(out_root) / "report" / name


REPORT_FILES = {"markdown": "report.md", "rows": "report.csv", "improvement": "improvement.csv",
                "hits": "hits.png", "tasks": "tasks.csv", "probes": "probes.csv",
                "probe_figure": "probes.png"}


_HELD: set[Path] = set()  # the artefact locks this process holds: a stage inside a sweep job takes its own again


@contextmanager
def file_lock(artefact: Path, wait: bool = True) -> Iterator[None]:
    """Holds an exclusive lock on ``.<name>.lock`` beside ``artefact`` for the block, so that no two processes
    make the same artefact at once. ``wait``: parallel sweep jobs that would make the same artefact (a shared
    dataset, say) run one after another: the first makes it, the others then find it and skip. Without
    ``wait`` (a stage's own command), an artefact another process is making is refused at once with
    ArtefactError, since its config may differ. Taking a lock this process already holds is a no-op. A POSIX
    advisory lock: released when the holder exits, even if killed."""
    import fcntl

    created = [d for d in (artefact.parent, *artefact.parent.parents) if not d.exists()]
    try:
        artefact.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ArtefactError(f"cannot write to output folder {artefact.parent}: {exc.strerror or exc}; "
                            "set out_root=<a writable folder>") from None
    lock = (artefact.parent / f".{artefact.name}.lock").resolve()
    if lock in _HELD:
        yield
        return
    with open(lock, "a") as handle:
        try:
            fcntl.flock(handle, fcntl.LOCK_EX if wait else fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise ArtefactError(f"another srl process is making {artefact} right now; wait for it to finish, "
                                "or give this run another name (name=... for collect, run=... otherwise)") from None
        _HELD.add(lock)
        try:
            yield
        except BaseException:
            if created:  # refused or failed in folders this call made: leave nothing behind, not even the lock
                lock.unlink(missing_ok=True)
                for folder in created:  # innermost first
                    try:
                        folder.rmdir()
                    except OSError:  # something else was written there meanwhile
                        break
            raise
        finally:
            _HELD.discard(lock)
            fcntl.flock(handle, fcntl.LOCK_UN)
