"""The end of a multirun (`srl sweep -m`): its folder held for its life, a note of each invocation in
sweep.json, and when the jobs are done the summary of every record (summary.csv, summary.md, summary.png, the
reward bands), the comparisons of the representations it learned, its report and an Optuna study's files.

The jobs themselves are srlcli/sweep.py's; this module reads what they recorded, so it works the same for
jobs run in this process, under joblib or on a cluster.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

import pandas as pd
from hydra.experimental.callback import Callback
from omegaconf import DictConfig

from srlcli.analysis.thesis import thesis_result
from srlcli.config import compose_config
from srlcli.errors import ArtefactError, SrlError, SweepJobFailed
from srlcli.paths import conf_dir
from srlcli.progress import stderr_console
from srlcli.runs import (
    RL_FILES,
    atomic_write,
    compare_dir,
    compare_run_name,
    git_commit,
    machine,
    srl_run_name,
    sweep_job_dirs,
)
from srlcli.runs.records import (
    ARCHIVED,
    each_run_once,
    job_label,
    next_job_number,
    read_invocations,
    read_job_records,
    reason,
    record_learner_seed,
    sweep_lock,
    write_invocations,
)
from srlcli.schema.orchestration import check_objective_direction
from srlcli.stages import run_stage


def write_summary(sweep_dir: Path) -> pd.DataFrame | None:
    """Gathers every job.json under ``sweep_dir`` into summary.csv, summary.md and summary.png, each finished run
    once (a rerun into the folder records the runs it found done a second time)."""
    from srlcli.plots.summary import summary_figure

    records = each_run_once(read_job_records(sweep_dir))
    if not records:
        return None
    rows = []
    for r in records:
        row = {k: r.get(k) for k in ("env", "target", "state", "encoder", "online", "seed", "status")}
        row["rl_seed"] = record_learner_seed(r)
        row.update(r.get("metrics", {}))
        row["thesis_solved"] = thesis_result(r["env"], r["target"], r["state"], r.get("encoder", "")).solved
        row["seconds"] = r.get("seconds")
        row["reason"] = r.get("reason", "")
        rows.append(row)
    frame = pd.DataFrame(rows)
    with atomic_write(sweep_dir / "summary.csv") as tmp:
        frame.to_csv(tmp, index=False, float_format="%.4g")
    with atomic_write(sweep_dir / "summary.md") as tmp:
        tmp.write_text(summary_markdown(frame))
    ok = frame[frame["status"] == "ok"]
    if len(ok) and "hits_last100" in ok:
        summary_figure(ok, sweep_dir / "summary.png")
    _reward_bands(records, sweep_dir)
    return frame


def compare_runs(records: list[dict[str, Any]], sweep_dir: Path, out_root: str) -> list[Path]:
    """For every room, target and seed in which the multirun learned more than one representation (recurrent
    and not, or several prior sets), runs `srl compare` on them: outputs/<env>/compare/<sweep>-target<t>-seed<n>/.
    Returns the folders written; a comparison that cannot be made is reported, not raised."""
    groups: dict[tuple[str, int, int], dict[str, str]] = {}  # SRL run -> the RL run this multirun made on it
    for r in records:
        if r.get("status") == "ok" and r["state"] != "gt" and not r.get("online") and r.get("rl_run_dir"):
            runs = groups.setdefault((r["env"], r["target"], r["seed"]), {})
            runs.setdefault(srl_run_name(r["state"], r["encoder"], r["seed"]), Path(r["rl_run_dir"]).name)
    written = []
    for (env, target, seed), runs in groups.items():
        if len(runs) < 2:
            continue
        name = compare_run_name(sweep_dir.name, target, seed)
        result = run_stage("compare", compose_config(
            "compare", [f"env={env}", f"env.target={target}", f"seed={seed}", f"runs=[{','.join(runs)}]",
                        f"rl_runs=[{','.join(runs.values())}]", f"name={name}", f"out_root={out_root}"]))
        if result.ok:
            written.append(compare_dir(out_root, env, name))
        else:
            stderr_console().print(f"sweep: no comparison of {', '.join(runs)} in {env}: {reason(result.failure)}",
                                   markup=False)
    return written


def report_on(sweep_dir: Path, out_root: str) -> Path | None:
    """`srl report` on this multirun alone, into <sweep dir>/report/ (IQM and intervals over its seeds).
    Returns the folder, or None with the reason printed when there is nothing to report."""
    out = sweep_dir / "report"
    result = run_stage("report", compose_config(
        "report", [f"sweeps=['{sweep_dir}']", f"out='{out}'", f"out_root='{out_root}'"]))
    if result.ok:
        return out
    stderr_console().print(f"sweep: no report: {reason(result.failure, limit=10_000)}",  # whole: a command ends it
                           markup=False)  # its archive=[/...] is text, not markup
    return None


def _reward_bands(records: list[dict[str, Any]], sweep_dir: Path) -> None:
    """rewards_<env>.png: per room, each state source's episode reward (10-episode average), mean and band
    across seeds (fig. 5.1a over seeds)."""
    from srlcli.plots.figures import runs_band

    by_env: dict[str, dict[str, list]] = {}
    for r in records:
        episodes = Path(r.get("rl_run_dir", "")) / RL_FILES["episodes"]
        if r.get("status") == "ok" and r.get("rl_run_dir") and episodes.exists():
            label = f"{r['state']}{' (' + r['encoder'] + ')' if r.get('encoder') else ''}, target {r['target']}"
            by_env.setdefault(r["env"], {}).setdefault(label, []).append(pd.read_csv(episodes)["reward"].to_numpy())
    for env, groups in by_env.items():
        runs_band(groups, "episode reward", f"{env}: reward over seeds (mean, +-1 sd)",
                  sweep_dir / f"rewards_{env}.png")


def _gtc_cell(g: pd.DataFrame) -> str:
    """The GTC column of one row of the summary, means over its seeds: a room's "x / y / theta"; a task's
    entries by name ("x 0.07 / y 0.05 / ..." for the lander, whose ground truth has an x and a y but no theta);
    "-" where no seed has one (the ground truth itself)."""
    present = [c for c in g.columns if c.startswith("gtc_") and c != "gtc_mean" and g[c].notna().any()]
    room = [f"gtc_{k}" for k in ("x", "y", "theta")]
    if set(present) == set(room):
        return " / ".join(f"{g[c].mean():.2f}" for c in room)
    return " / ".join(f"{c.removeprefix('gtc_')} {g[c].mean():.2f}" for c in present) or "-"


def summary_markdown(frame: pd.DataFrame) -> str:
    """The results table: per room and state source, hits in the last 100 (mean over seeds, each seed),
    GTC, and what the thesis found; failed jobs listed with their reasons."""
    lines = ["| env | target | state | seeds | hits in last 100 (mean; each seed) | reward of the last 10 (mean) | "
             "GTC (x / y / theta in a room) | KNN-MSE | thesis: solved? |", "|---|---|---|---|---|---|---|---|---|"]
    ok = frame[frame["status"] == "ok"]
    for (env, target, state, encoder), g in ok.groupby(["env", "target", "state", "encoder"], sort=False):
        hits = g["hits_last100"].dropna().astype(int).tolist() if "hits_last100" in g else []
        gtc = _gtc_cell(g)
        knn = f"{g['knn_mse'].mean():.3f}" if "knn_mse" in g and g["knn_mse"].notna().any() else "-"
        solved = g["thesis_solved"].iloc[0]
        thesis = "-" if solved is None or pd.isna(solved) else ("yes" if solved else "no")
        mean = f"{sum(hits) / len(hits):.0f}; {', '.join(map(str, hits))}" if hits else "-"
        reward = (f"{g['mean_reward_last10'].mean():.1f}" if "mean_reward_last10" in g
                  and g["mean_reward_last10"].notna().any() else "-")
        shown = f"{state} ({encoder})" if encoder else state
        lines.append(f"| {env} | {target} | {shown} | {len(g)} | {mean} | {reward} | {gtc} | {knn} | {thesis} |")
    failed = frame[frame["status"] != "ok"]
    if len(failed):
        lines += ["", "Failed jobs:", ""]
        lines += [f"- {r.env}/{r.state}/target{r.target}/seed{r.seed}: {r.reason}" for r in failed.itertuples()]
    return "\n".join(lines) + "\n"


class SweepSummary(Callback):
    """Hydra callback: notes the multirun in sweep.json when it starts (beside the earlier ones: records are
    never deleted), and when it ends writes the summary of every record in the folder, its comparisons and its
    report."""

    def on_multirun_start(self, config: DictConfig, **kwargs: Any) -> None:
        sweep_dir = Path(str(config.hydra.sweep.dir))
        invocations = read_invocations(sweep_dir)
        typed = [a for a in sys.argv[1:] if not a.startswith("hydra.sweep.subdir='${job_num:")]  # not the user's
        invocations.append({"command": " ".join(["srl", "sweep", *typed]) if Path(sys.argv[0]).name == "srl"
                            else " ".join(sys.argv), "commit": git_commit(), "machine": machine(),
                            "started": _now(), "ended": None, "wall_seconds": None,
                            "first_job": next_job_number(sweep_dir), "last_job": None})
        write_invocations(sweep_dir, invocations)
        self._t0 = time.perf_counter()

    def on_multirun_end(self, config: DictConfig, **kwargs: Any) -> None:
        sweep_dir = Path(str(config.hydra.sweep.dir))
        self._note_end(sweep_dir)  # the jobs are done: the report below must not call the sweep running
        frame = write_summary(sweep_dir)
        console = stderr_console()
        archived = sum(r.get("status") == ARCHIVED for r in read_job_records(sweep_dir, archived=True))
        skipped = f", {archived} found in the archive and not run" if archived else ""
        if frame is None:
            console.print(f"sweep: no runs under {sweep_dir}" + (f" ({skipped[2:]})" if archived else ""), markup=False)
        else:
            failed = int((frame["status"] != "ok").sum())
            compare_runs(read_job_records(sweep_dir), sweep_dir, str(config.out_root))
            report_on(sweep_dir, str(config.out_root))
            console.print((sweep_dir / "summary.md").read_text(), markup=False)
            console.print(f"sweep summary: {sweep_dir / 'summary.csv'}, summary.md, summary.png "
                          f"({len(frame) - failed} ok, {failed} failed{skipped})", markup=False)
            if "optuna" in str(config.hydra.sweeper.get("_target_", "")).lower():
                _study_report(config, sweep_dir, console)
        # again: the wall time covers the summary, comparisons and report too; and that they were made (Hydra turns
        # a callback's exception into a warning: HeldMultirun.failures reads this to fail the command instead)
        self._note_end(sweep_dir, summarised=True)

    def _note_end(self, sweep_dir: Path, summarised: bool = False) -> None:
        invocations = read_invocations(sweep_dir)
        if hasattr(self, "_t0") and invocations:
            last = next_job_number(sweep_dir) - 1
            invocations[-1].update(ended=_now(), wall_seconds=round(time.perf_counter() - self._t0, 1),
                                   last_job=last if last >= invocations[-1]["first_job"] else None,
                                   summarised=summarised)
            write_invocations(sweep_dir, invocations)


def multirun_config(args: list[str]) -> DictConfig:
    """The config a `srl sweep -m` with these arguments composes, Hydra's own node included (its folder, sweeper
    and launcher), as Hydra composes a multirun's config: without the swept values. An optimising sweep whose
    direction would make its objective worse is refused here, before any job runs."""
    from hydra import compose, initialize_config_dir
    from hydra.core.override_parser.overrides_parser import OverridesParser

    parsed = OverridesParser.create().parse_overrides([a for a in args if not a.startswith("-")])
    fixed = [o.input_line for o in parsed if not o.is_sweep_override()]
    with initialize_config_dir(config_dir=str(conf_dir()), version_base=None, job_name="sweep"):
        cfg = compose(config_name="sweep", overrides=fixed, return_hydra_config=True)
    if "optuna" in str(cfg.hydra.sweeper.get("_target_", "")).lower():
        check_objective_direction(cfg.get("objective"), str(cfg.hydra.sweeper.get("direction")))
    return cfg


def multirun_folder(args: list[str]) -> Path:
    """The folder (hydra.sweep.dir) a `srl sweep -m` with these arguments writes into."""
    return Path(str(multirun_config(args).hydra.sweep.dir))


@dataclass(frozen=True)
class HeldMultirun:
    """A `srl sweep -m` holding its folder: the overrides that number its jobs after the earlier ones, and the
    first job number it runs, from which the records of its own jobs are read once it ends."""

    sweep_dir: Path
    first_job: int
    overrides: list[str]

    def failures(self) -> list[SrlError]:
        """This multirun's failed jobs, read from their records (so jobs run in other processes or on other
        machines count): each with its reason and its log (the launcher's log files where its record names them,
        as a submitit job's does, else its folder); a job folder left without a finished record failed before
        its stages ran."""
        records = {r["job"]: r for r in read_job_records(self.sweep_dir, archived=True)}
        found = []
        for job in sweep_job_dirs(self.sweep_dir):
            n = int(job.name)
            record = records.get(n)
            if n < self.first_job or (record is not None and record.get("status") in ("ok", ARCHIVED)):
                continue
            why = (f"job {job_label(record)} failed: {record.get('reason', 'it did not finish')}" if record
                   else f"job {n} left no record")
            log = ", ".join(record.get("log", [])) if record else ""  # a launcher's log files (Slurm's)
            found.append(SweepJobFailed(f"{why}; its log: {log or job}"))
        mine = [i for i in read_invocations(self.sweep_dir) if i.get("first_job") == self.first_job]
        if mine and mine[-1].get("summarised") is not True:  # its end did not finish (a warning above says why)
            found.append(ArtefactError(f"the summary of {self.sweep_dir} was not finished (see the warning above); "
                                       f"its job records are whole: `srl report sweeps=[{self.sweep_dir}]` reports "
                                       "them"))
        return found


@contextmanager
def multirun(args: list[str]) -> Iterator[HeldMultirun]:
    """Holds the multirun's folder for its life (a second `srl sweep -m` into it meanwhile is refused) and
    yields the overrides that number its jobs after the job folders already there, so that no earlier record
    is overwritten."""
    sweep_dir = multirun_folder(args)
    with sweep_lock(sweep_dir):
        offset = next_job_number(sweep_dir)
        given = any(a.startswith("hydra.sweep.subdir=") for a in args)
        extra = [] if offset == 0 or given else [f"hydra.sweep.subdir='${{job_num:${{hydra.job.num}},{offset}}}'"]
        yield HeldMultirun(sweep_dir, offset, extra)


def _study_report(config: DictConfig, sweep_dir: Path, console) -> None:
    """After an Optuna multirun: every trial of its stored study (this run's and earlier ones') into study.csv,
    study.png and best_trial.yaml, and the best trial printed with the command that trains it again."""
    from srlcli.tuning import best_command, read_study, write_study

    sweeper = config.hydra.sweeper
    if not sweeper.get("storage"):
        console.print("sweep: the Optuna study was kept in memory (hydra.sweeper.storage=null); its best trial is "
                      f"in {sweep_dir / 'optimization_results.yaml'}")
        return
    result = read_study(str(sweeper.storage), str(sweeper.study_name))
    choices = dict(config.hydra.runtime.choices)
    command = (best_command(result.best_params, choices, list(config.hydra.overrides.task))
               if result.best_number is not None else "")
    paths = write_study(result, str(config.objective), sweep_dir, command)
    finished = int((result.trials["state"] == "COMPLETE").sum()) if len(result.trials) else 0
    if result.best_number is None:
        console.print(f"sweep: the study {sweeper.study_name} has no finished trial; see {paths['trials']}")
        return
    console.print(f"study {sweeper.study_name}: {finished} finished trials of {len(result.trials)}; best: trial "
                  f"{result.best_number}, {config.objective} {result.best_value:.4g} ({result.direction})\n"
                  f"  the whole pipeline on its weights: {command}\n"
                  f"  every trial: {paths['trials']}, {paths['figure'].name}, {paths['best'].name}")


def _now() -> str:
    return datetime.now(timezone.utc).isoformat(timespec="seconds")
