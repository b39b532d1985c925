"""`srl sweep -m ... plan=true`: the jobs a matrix would run, what of each is already made, and what it would cost,
without running anything. With ``archive=[results/<name>,...]`` a job whose run the archive already holds (the same
identity, seeds and numerics version) is marked archived and costs nothing: what a matrix spread over sessions and
machines has left to run.

Each job is composed as the multirun would compose it; a stage counts as made when its finished artefact is on
disk (the stage itself still checks that its config matches). The cost of a stage to run comes from the job
records of earlier multiruns under ``<out_root>/multirun/`` (this machine's own rates: seconds per sample,
per epoch and sample, per episode), or, with none, from reference rates of a 2-core CPU.
"""

from __future__ import annotations

import os
import statistics
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from hydra._internal.core_plugins.basic_sweeper import BasicSweeper
from hydra.core.override_parser.overrides_parser import OverridesParser
from omegaconf import DictConfig

from srlcli import NUMERICS_VERSION
from srlcli.config import compose_config
from srlcli.errors import ConfigError
from srlcli.multirun import multirun_config
from srlcli.runs import RL_FILES, SRL_FILES, dataset_path, rl_run_dir, srl_run_dir
from srlcli.runs.archive import archived_run
from srlcli.runs.jobs import describe_job
from srlcli.runs.records import job_identity, read_job_records
from srlcli.schema import StateSource, SweepConfig, to_object
from srlcli.sweep import stage_config, stages_for

# Seconds per unit of each stage where no record says better: collect per sample (about 350 samples/s), train-srl
# per epoch and sample (about 100 ms a 256-sample step), train-rl per episode step (about 200 env steps/s on an
# encoder's state, half of max_steps an episode), evaluate and plot per job.
REFERENCE = {"collect": 1 / 350, "train_srl": 0.1 / 256, "train_rl": 1 / 200, "evaluate": 20.0, "plot": 60.0}


@dataclass(frozen=True)
class PlannedJob:
    overrides: list[str]
    made: list[str]  # stages whose artefact is already on disk
    to_run: list[str]
    seconds: float  # the estimated core-seconds of the stages to run
    archived: str = ""  # the archive collection that holds the job's run, if one does
    seed_key: str = "rl.seed"  # the seed one multirun of the jobs left runs over: a ground-truth run's is its seed


def _units(stage: str, c: SweepConfig) -> float:
    """How many units of its rate a stage of this job takes."""
    if stage == "collect":
        return float(c.collect["samples"]) if c.collect and "samples" in c.collect else 30000.0
    if stage == "train_srl":
        samples = float(c.collect["samples"]) if c.collect and "samples" in c.collect else 30000.0
        return float(c.priors.epochs) * samples
    if stage == "train_rl":
        return float(c.rl.episodes) * c.env.max_steps / 2
    return 1.0


def measured_rates(out_root: str) -> tuple[dict[str, float], int]:
    """Seconds per unit of each stage from the finished job records under ``<out_root>/multirun/`` (stages that
    took under 2 s were reused, not run, and do not count); with the number of records read."""
    per: dict[str, list[float]] = {}
    records = [r for folder in sorted(Path(out_root, "multirun").glob("*")) if folder.is_dir()
               for r in read_job_records(folder) if r.get("status") == "ok"]
    for r in records:
        try:
            c = to_object(compose_config("sweep", r.get("overrides", [])), SweepConfig)
        except Exception:  # a record whose overrides this version no longer composes: its rates are left out
            continue
        for stage, seconds in r.get("stages", {}).items():
            if seconds >= 2.0:
                per.setdefault(stage, []).append(seconds / _units(stage, c))
    return {stage: statistics.median(v) for stage, v in per.items()}, len(records)


def _artefact(stage: str, cfg: DictConfig) -> Path:
    """The file whose presence says the stage of this job is done."""
    s = stage_config(stage, cfg)
    if stage == "collect":
        return dataset_path(s.out_root, s.env.name, s.name)
    if stage == "train_srl":
        return srl_run_dir(s.out_root, s.env.name, s.run) / SRL_FILES["states"]
    if stage == "train_rl":
        return rl_run_dir(s.out_root, s.env.name, s.run) / RL_FILES["actor"]
    folder = (rl_run_dir(s.out_root, s.env.name, s.rl_run) if s.what == "rl"
              else srl_run_dir(s.out_root, s.env.name, s.srl_run))
    return folder / ("metrics.json" if stage == "evaluate" else "figures")


def _archive_folders(args: list[str]) -> list[Path]:
    """The folders of ``archive=[a,b]`` (or ``archive=a``) among ``args``, each refused unless it exists."""
    given = [OverridesParser.create().parse_override(a).value() for a in args if a.startswith("archive=")]
    folders = [Path(f) for v in given for f in (v if isinstance(v, list) else [v])]
    for folder in folders:
        if not folder.is_dir():
            raise ConfigError(f"archive={folder}: no such folder; give an archive collection such as results/rq1")
    return folders


def _archived(cfg: DictConfig, c: SweepConfig, folders: list[Path]) -> Path | None:
    """The archive entry of this job's run (its identity, seeds and this numerics version) in ``folders``, or in
    the collection the job archives into (archive_to)."""
    stages = stages_for(c)
    record = {**describe_job(c), "identity": job_identity(cfg, stages, c.state.source == StateSource.gt)[1]}
    return archived_run(folders + ([Path(c.archive_to)] if c.archive_to else []), record)


def plan(args: list[str]) -> tuple[list[PlannedJob], dict[str, Any]]:
    """The jobs of `srl sweep -m <args>` (without plan=true; ``archive=[...]`` names archive folders whose runs
    count as made) and what they would cost: (jobs, totals)."""
    folders = _archive_folders(args)
    overrides = [a for a in args if not a.startswith(("-", "archive=")) and a != "plan=true"]
    hydra_cfg = multirun_config(overrides)
    # as Hydra's basic sweeper does: an experiment's hydra.sweeper.params, then the command line's overrides
    params = [f"{k}={v}" for k, v in (hydra_cfg.hydra.sweeper.get("params") or {}).items()]
    given = {o.split("=", 1)[0] for o in overrides}
    job_overrides = [p for p in params if p.split("=", 1)[0] not in given] + overrides
    parsed = OverridesParser.create().parse_overrides([o for o in job_overrides if not o.startswith("hydra")])
    combos = [job for batch in BasicSweeper.split_arguments(parsed, None) for job in batch]
    jobs, c0, planned = [], None, {}
    for n, job in enumerate(combos):
        cfg = compose_config("sweep", job)
        c = to_object(cfg, SweepConfig)
        c0 = c0 or c
        if (entry := _archived(cfg, c, folders)) is not None:
            jobs.append((PlannedJob(job, [], [], 0.0, archived=entry.parent.name), c))
            continue
        made, to_run = [], []
        for stage in stages_for(c):
            path = _artefact(stage, cfg)
            if path.exists():
                made.append(stage)
            elif path in planned:  # an earlier job of the matrix makes it (one dataset for every prior set)
                made.append(f"{stage} (job {planned[path]})")
            else:
                planned[path] = n
                to_run.append(stage)
        jobs.append((PlannedJob(job, made, to_run, 0.0), c))
    rates, n_records = measured_rates(c0.out_root) if c0 is not None else ({}, 0)
    costed = []
    for job, c in jobs:
        rate = {**REFERENCE, **rates}
        seconds = sum(rate[s] * _units(s, c) for s in job.to_run)
        costed.append(replace(job, seconds=seconds, seed_key="seed" if c.state.source == StateSource.gt else "rl.seed"))
    n = hydra_cfg.hydra.launcher.get("n_jobs", 1)
    parallel = (os.cpu_count() or 1) if n in (None, -1) else int(n)  # joblib's n_jobs; 1 for the basic launcher
    core = sum(j.seconds for j in costed)
    left = sum(1 for j in costed if j.to_run)
    archived = sum(1 for j in costed if j.archived)
    return costed, {"core_seconds": core, "wall_seconds": core / max(1, min(parallel, left or 1)),
                    "parallel": parallel, "archived": archived, "records": n_records, "measured": sorted(rates),
                    "gt": c0 is not None and c0.state.source == StateSource.gt}


def left_commands(jobs: list[PlannedJob], args: list[str]) -> list[str]:
    """The `srl sweep -m` commands that run the jobs the archive lacks: one for each group of jobs that differ
    only in their learner seed (one encoder and its learner runs; a ground-truth run's seed is its learner's),
    with the Hydra settings given in ``args``."""
    hydra_args = [a for a in args if a.startswith("hydra")]
    groups: dict[tuple[str, tuple[str, ...]], list[str]] = {}
    for job in jobs:
        if job.archived:
            continue
        prefix = f"{job.seed_key}="
        key = (job.seed_key, tuple(o for o in job.overrides if not o.startswith(prefix)))
        groups.setdefault(key, []).extend(o.split("=", 1)[1] for o in job.overrides if o.startswith(prefix))
    return [" ".join(["srl sweep -m", *rest, *([f"{seed_key}={','.join(seeds)}"] if seeds else []), *hydra_args])
            for (seed_key, rest), seeds in groups.items()]


_NOT_RUN = ("-m", "--multirun", "plan=true")  # of a plan's arguments, those that the command it stands for lacks


def print_plan(args: list[str]) -> None:
    """Prints the plan of `srl sweep -m <args>`: one row a job, then the totals and what the estimate rests on."""
    from rich.markup import escape
    from rich.table import Table

    from srlcli.progress import stderr_console

    jobs, totals = plan(args)
    table = Table(title=f"srl sweep plan: {len(jobs)} jobs, nothing run")
    for column in ("job", "overrides", "made (reused)", "to run", "est. min"):
        table.add_column(column, justify="right" if column in ("job", "est. min") else "left", overflow="fold")
    for n, job in enumerate(jobs):
        made = f"archived ({job.archived})" if job.archived else ", ".join(job.made) or "-"
        table.add_row(str(n), escape(" ".join(job.overrides)), made, ", ".join(job.to_run) or "-",
                      f"{job.seconds / 60:.1f}")
    console = stderr_console()
    console.print(table)
    if any(a.startswith(("archive=", "archive_to=")) for a in args):
        console.print(f"archived: {totals['archived']} of {len(jobs)} jobs (numerics version {NUMERICS_VERSION}); "
                      f"{len(jobs) - totals['archived']} left to run")
        commands = left_commands(jobs, args)
        if commands:
            console.print(f"the jobs left, in {len(commands)} multirun(s), one encoder and its learner runs each "
                          "(the ground truth's seeds in one):")
            for command in commands:
                console.print(f"  {escape(command)}")
        if commands and any(a.startswith("archive_to=") for a in args):
            console.print("or all of them at once, each job archived as it ends (stop it at any time and run it "
                          "again, here or elsewhere, to go on):\n  "
                          + escape(" ".join(["srl sweep -m", *(a for a in args if a not in _NOT_RUN)])))
    basis = (f"rates measured in {totals['records']} job records under the out_root's multirun/ "
             f"({', '.join(totals['measured'])}; reference rates for the rest)" if totals["measured"]
             else "reference rates of a 2-core CPU (no earlier job records to measure this machine by)")
    console.print(f"estimate: {totals['core_seconds'] / 60:.0f} core-minutes, about "
                  f"{totals['wall_seconds'] / 60:.0f} minutes with {totals['parallel']} job(s) at once, from {basis}; "
                  "run it without plan=true")
