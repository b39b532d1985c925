"""srl sweep: the whole pipeline (collect, train-srl, train-rl, evaluate, plot) as one Hydra job.

Each stage gets the config its own command would compose with the same choices, so a stage whose artefact
already exists with that config does nothing, and artefacts are shared with direct `srl <stage>` runs.
Jobs that would make the same artefact (several prior sets on one dataset) take a file lock on it and run
that stage one after another. Under ``-m`` every job writes ``job.json`` in its sweep folder, a failing job
is recorded with its reason while the others go on; what happens when the multirun ends (its summary,
comparisons, report) is srlcli/multirun.py's. Stages are run through srlcli/stages.py, each returning a
StageResult.
"""

from __future__ import annotations

import math
import os
import time
import traceback
from pathlib import Path
from typing import Any

from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode
from omegaconf import DictConfig, OmegaConf
from threadpoolctl import threadpool_limits

from srlcli.config import compose_stage, load_room
from srlcli.errors import SrlError, SweepJobFailed
from srlcli.outcome import StageResult
from srlcli.progress import stderr_console
from srlcli.runs import dataset_path, file_lock, provenance, rl_run_dir, srl_run_dir
from srlcli.runs.archive import archive_collection, archive_job, archived_run
from srlcli.runs.jobs import describe_job, headline_metrics, job_variant
from srlcli.runs.records import ARCHIVED, job_identity, job_label, reason, run_artefacts, write_job_record
from srlcli.runtime import keep_freed_memory, set_threads
from srlcli.schema import StateSource, SweepConfig, to_object, validate_sweep
from srlcli.stages import run_stage
from srlcli.tracking import check_tracker

__all__ = ["job_variant", "objective_value", "run", "stage_config", "stages_for"]

# Which of the sweep's nodes each stage's config takes (replaced whole, never merged: a prior set's weights
# must not be unioned with another's).
_SHARED = {"collect": ("env", "robot", "out_root"),  # the dataset's seed is collect.seed: one dataset per room
           "train_srl": ("env", "robot", "priors", "encoder", "seed", "out_root", "precision", "logger"),
           "train_rl": ("env", "robot", "priors", "encoder", "rl", "state", "seed", "out_root", "threads",
                        "precision", "logger"),
           "evaluate": ("env", "robot", "priors", "encoder", "state", "seed", "out_root"),
           "plot": ("env", "robot", "priors", "encoder", "state", "seed", "out_root", "logger")}


def stages_for(c: SweepConfig) -> list[str]:
    """The stages this job runs: all five, or without collect/train-srl for a ground-truth state."""
    if c.state.source == StateSource.gt:
        return [s for s in c.stages if s in ("train_rl", "evaluate", "plot")]
    return list(c.stages)


def stage_config(stage: str, cfg: DictConfig) -> DictConfig:
    """The config `srl <stage>` would compose with this job's choices and the sweep's ``<stage>.*`` keys."""
    resolved = OmegaConf.to_container(cfg, resolve=True, enum_to_str=True)
    values: dict[str, Any] = {}
    if stage == "collect":
        values["name"] = resolved["dataset"]
    if stage == "train_srl":
        values["dataset"] = resolved["dataset"]
    if stage in ("train_srl", "train_rl") and resolved["resume"]:  # a killed job's unfinished run goes on
        values["resume"] = True
    if stage in ("evaluate", "plot"):  # the RL run they read is named after the job's learner and its seed
        values["learner"], values["rl_seed"] = resolved["rl"]["name"], resolved["rl"]["seed"]
    if stage in ("evaluate", "plot") and resolved["state"]["source"] == "gt":
        values["what"] = "rl"
    elif stage in ("evaluate", "plot") and "train_rl" not in resolved["stages"]:  # a representation alone
        values["what"] = "srl"
    keys = _SHARED[stage]
    if stage == "train_rl" and resolved["state"]["source"] == "gt":  # as `srl train-rl state=gt`: no encoder
        keys = tuple(k for k in keys if k not in ("priors", "encoder"))
    out = OmegaConf.merge(compose_stage(stage, cfg, keys, **values), resolved.get(stage) or {})
    if stage in ("collect", "train_srl"):  # the room's own dataset and encoder serve every target (appendix F)
        out.env.target = room_target(out.env.name)
    return out


def room_target(env: str) -> int:
    """The target conf/env/<env>.yaml names: the one a sweep's dataset is gathered with (its rewards, which the
    priors read, are distances to it), whichever env.target the job's DDPG drives to."""
    return load_room(env).target


def _lock_target(stage: str, stage_cfg: DictConfig) -> Path:
    """The artefact a stage makes, whose lock serialises jobs that would make the same one."""
    env = stage_cfg.env.name
    if stage == "collect":
        return dataset_path(stage_cfg.out_root, env, stage_cfg.name)
    if stage == "train_srl":  # the folder, as `srl train-srl` locks it
        return srl_run_dir(stage_cfg.out_root, env, stage_cfg.run)
    if stage == "train_rl":
        return rl_run_dir(stage_cfg.out_root, env, stage_cfg.run)
    return rl_run_dir(stage_cfg.out_root, env, stage_cfg.rl_run) / f"{stage}.pending"


def _figure_folders(plot_cfg: DictConfig) -> list[str]:
    folders = []
    if plot_cfg.what in ("srl", "all"):
        folders.append(srl_run_dir(plot_cfg.out_root, plot_cfg.env.name, plot_cfg.srl_run) / "figures")
    if plot_cfg.what in ("rl", "all"):
        folders.append(rl_run_dir(plot_cfg.out_root, plot_cfg.env.name, plot_cfg.rl_run) / "figures")
    return [str(f) for f in folders]


def _job_dir() -> Path | None:
    """This job's folder in a multirun (``hydra.sweep.dir/<n>``); None for a single run."""
    hc = HydraConfig.get()
    return Path(hc.runtime.output_dir) if hc.mode == RunMode.MULTIRUN else None


def _launcher_log() -> list[str]:
    """The files this job's output goes to where its launcher keeps them (submitit, on Slurm or on this machine:
    <sweep dir>/.submitit/<job id>/<job id>_<task>_log.out, and its .err unless stderr goes to the same file);
    [] under a launcher that keeps none (basic, joblib)."""
    if "SUBMITIT_FOLDER" not in os.environ:  # set by submitit in the jobs it runs
        return []
    from submitit import JobEnvironment

    paths = JobEnvironment().paths
    return [str(p) for p in (paths.stdout, paths.stderr) if p.exists()]


def run(cfg: DictConfig) -> StageResult:
    """Runs one pipeline job, its stages in order, and in a multirun writes its record (job.json). Returns the
    job's result: the record as its metrics, the objective's value for an optimising sweeper
    (hydra/sweeper=optuna), or the failure, which the record holds too."""
    c: SweepConfig = to_object(cfg, SweepConfig)
    validate_sweep(c)
    check_tracker(c.logger)  # before collect: a store that cannot be written stops the job at once
    # One thread per job by default: two jobs fill two cores, and the results do not depend on the launcher
    # (torch's reductions give other last bits with another thread count).
    set_threads(c.threads)
    keep_freed_memory()  # again in a launcher's own worker process (joblib, Slurm): srl's main() ran elsewhere
    if c.threads:  # OpenMP/BLAS pools too (t-SNE, PCA): parallel jobs must not each take every core
        threadpool_limits(limits=c.threads)
    job_dir = _job_dir()
    stages = stages_for(c)
    config, digest = job_identity(cfg, stages, c.state.source == StateSource.gt)
    record: dict[str, Any] = {**describe_job(c), "status": "running", "identity": digest, "config": config,
                              "provenance": provenance(), "stages": {}, "threads": c.threads,
                              "precision": c.precision}
    if job_dir is not None:
        record["overrides"] = list(HydraConfig.get().overrides.task)
    collection = archive_collection(c.archive_to, job_dir)
    if collection is not None and (found := archived_run([collection], record)) is not None:
        record.update(status=ARCHIVED, archived=str(found), seconds=0.0)  # it runs nothing
        write_job_record(job_dir, record)
        stderr_console().print(f"sweep job {job_label(record)}: its run is archived already ({found}); nothing run",
                                 markup=False)
        return StageResult("sweep", metrics=record)
    start, failure = time.perf_counter(), None
    try:
        _run_stages(cfg, stages, record)
        if c.objective is not None:
            record["objective"] = {"name": c.objective, "value": objective_value(record, c.objective)}
        record["status"] = "ok"
        record["seconds"] = round(time.perf_counter() - start, 2)
        if collection is not None:  # as it ends, so that a matrix killed at any time keeps every run it finished
            stderr_console().print(f"sweep job {job_label(record)}: archived as "
                                   f"{archive_job(record, job_dir, collection)}", markup=False)
    except Exception as exc:  # the record says why; the multirun goes on with the next job
        record.update(status="failed", reason=reason(exc))
        if not isinstance(exc, SrlError):
            record["traceback"] = traceback.format_exc()
        if log := _launcher_log():  # on a cluster the job's folder holds its record, these files its output
            record["log"] = log
        failure = SweepJobFailed(f"job {job_label(record)} failed: {record['reason']}")
    finally:
        record.setdefault("seconds", round(time.perf_counter() - start, 2))
        if job_dir is not None:
            write_job_record(job_dir, record)
    if failure is not None:
        return StageResult("sweep", metrics=record, failure=failure)
    console = stderr_console()
    if job_dir is None:  # a single run: the table and the figures, for the person at the terminal
        _report(record, console)
    else:
        console.print(f"sweep job {job_label(record)} done in {record['seconds']:.0f} s: "
                      + ", ".join(f"{k} {v}" for k, v in _flat_metrics(record).items()), markup=False)
    value = None if c.objective is None else record["objective"]["value"]
    return StageResult("sweep", metrics=record, value=value)


def _run_stages(cfg: DictConfig, stages: list[str], record: dict[str, Any]) -> None:
    """Runs the job's stages in order, each under the lock of the artefact it makes, noting in ``record`` each
    one's seconds and what it made; raises the first stage's failure."""
    for stage in stages:
        stage_cfg = stage_config(stage, cfg)
        t0 = time.perf_counter()
        with file_lock(_lock_target(stage, stage_cfg)):
            result = run_stage(stage, stage_cfg)
        record["stages"][stage] = round(time.perf_counter() - t0, 2)
        if result.failure is not None:
            raise result.failure
        if stage == "evaluate":
            record["metrics"] = headline_metrics(result.metrics)
        if stage == "plot":
            record["figures"] = _figure_folders(stage_cfg)
        if stage in ("train_rl", "train_srl"):
            record[f"{stage.removeprefix('train_')}_run_dir"] = str(result.run)
    record["artefacts"] = run_artefacts(*(Path(record[k]) if k in record else None
                                          for k in ("rl_run_dir", "srl_run_dir")))


def objective_value(record: dict[str, Any], name: str) -> float:
    """The job's value of metric ``name``; raises SrlError when the job made no such metric or it is not finite
    (an optimiser must not rank a diverged run)."""
    metrics = record.get("metrics", {})
    if name not in metrics:
        raise SrlError(f"objective={name} is not a metric of this job; choose one of: {', '.join(metrics)}")
    value = metrics[name]
    if value is None or not math.isfinite(float(value)):
        raise SrlError(f"objective {name} is {value} in this job: the run gives no value to optimise; "
                       "check its losses, or narrow the search space")
    return float(value)


def _report(record: dict[str, Any], console) -> None:
    from rich.table import Table

    table = Table(title=f"srl sweep {job_label(record)}: {record['seconds']:.0f} s "
                        f"({', '.join(f'{k} {v:.0f} s' for k, v in record['stages'].items())})")
    table.add_column("metric")
    table.add_column("value", justify="right")
    names = {"hits_last100": "target hits in the last 100 episodes",
             "mean_reward_last100": "mean episode reward, last 100",
             "mean_reward_last10": "mean episode reward, last 10",
             "solved_after": "solved after episode (10-episode hit rate >= 0.9 to the end)",
             "gtc_x": "GTC x", "gtc_y": "GTC y", "gtc_theta": "GTC theta", "gtc_mean": "GTC mean",
             "knn_mse": "KNN-MSE (x, y) [m^2]", "knn_mse_reference": "KNN-MSE of the ground truth itself",
             "target_probe": "target probe accuracy", "crash_optimum": "learned to crash",
             "eval_success": "evaluation success (deterministic policy, after the last episode)",
             "eval_steps": "evaluation episodes' mean steps"}
    for key, value in _flat_metrics(record).items():
        table.add_row(names.get(key, key), str(value))
    console.print(table)
    for folder in record.get("figures", []):
        console.print(f"figures: [bold]{folder}[/]/*.png")


def _flat_metrics(record: dict[str, Any]) -> dict[str, Any]:
    return {k: (f"{v:.3g}" if isinstance(v, float) else v) for k, v in record.get("metrics", {}).items()}


