"""srl report: results over seeds, with intervals, from one or more sweep folders (thesis 5.1, 5.2).

Reads the job records (``<sweep>/<n>/job.json``) and ``sweep.json`` of each folder and writes, into
``outputs/report/<name>/`` (or ``out``): ``report.md``, ``report.csv`` (one row per room, target and state
source: hits in the last 100 episodes per seed, mean, IQM and its bootstrap interval, solved-after, GTC,
KNN-MSE, the thesis's value and verdict, whether ours agrees), ``improvement.csv`` (P(X > Y) for every two
sources of a room), ``hits.png`` and ``rewards_<env>_target<t>.png``; the gym tasks from pixels, which have no
target to hit, get ``tasks.csv`` instead (the mean episode reward of the last 10 episodes per seed, with its
IQM and interval, GTC per ground-truth entry, KNN-MSE, the thesis's finding).

A row pools the runs of one identity (the digest of their config) at one numerics version, whatever commit or
machine made them; runs that differ in anything else are rows of their own, labelled by the keys in which their
configs differ. It reads the archive (``archive=``, ``srl archive``'s
folders) as it reads sweep folders, and each run's episodes at the version its record names.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from omegaconf import DictConfig, OmegaConf

from srlcli.analysis.outcomes import crash_optimum
from srlcli.analysis.seeds import (
    distinguish,
    improvement_rows,
    moving_average,
    probe_rows,
    result_rows,
    source_label,
    task_rows,
)
from srlcli.analysis.statistics import mean_band
from srlcli.errors import ArtefactError
from srlcli.outcome import StageResult
from srlcli.paths import conf_dir
from srlcli.plots.report import hits_figure, probe_figure, reward_bands
from srlcli.progress import stderr_console
from srlcli.runs import (
    REPORT_FILES,
    RL_FILES,
    SWEEP_FILES,
    atomic_write,
    ensure_writable_dir,
    report_dir,
    sweep_job_dirs,
)
from srlcli.runs.records import (
    ARCHIVED,
    archive_files,
    checked_artefact,
    invocation_of,
    read_archive_entry,
    read_episodes,
    read_invocations,
    read_job_records,
    run_key,
)
from srlcli.schema import ReportConfig, to_object, validate_report


def command_line(c: ReportConfig) -> str:
    """The `srl report` command that makes this report: the sweeps or archive and every key not at its default."""
    default = OmegaConf.load(conf_dir() / "report.yaml")  # the keys' defaults, written there alone
    parts = [f"sweeps=[{','.join(c.sweeps)}]"] if c.sweeps else []
    parts += [f"archive=[{','.join(c.archive)}]"] if c.archive else []
    for f in fields(ReportConfig):
        value = getattr(c, f.name)
        if f.name not in ("sweeps", "archive", "figures") and value != default.get(f.name):  # figures: no number
            parts.append(f"{f.name}={str(value).lower() if isinstance(value, bool) else value}")
    return "srl report " + " ".join(parts)


@dataclass
class Loaded:
    """What a report reads: the job records (each with its ``run_key``), one line of facts per multirun, the
    finished runs' episodes by run key, the finished runs that have no episodes table, and the archive entries
    that jobs of the sweep folders found their runs in (and ran nothing)."""

    records: list[dict[str, Any]] = field(default_factory=list)
    sweeps: list[dict[str, Any]] = field(default_factory=list)
    episodes: dict[str, pd.DataFrame] = field(default_factory=dict)
    missing: list[str] = field(default_factory=list)
    archived: list[str] = field(default_factory=list)  # the entries that jobs of the sweep folders found archived


def _sweep_line(folder: str, invocation: dict[str, Any], found: list[dict[str, Any]], unfinished: int | str) -> dict:
    return {"folder": folder, "command": invocation.get("command", ""), "commit": invocation.get("commit") or
            ", ".join(sorted({r["provenance"].get("commit", "unknown") for r in found})),
            "machine": invocation.get("machine", ""), "started": invocation.get("started", ""),
            "wall_seconds": invocation.get("wall_seconds"),
            "job_seconds": float(sum(r.get("seconds", 0) or 0 for r in found)),
            "ok": sum(r.get("status") == "ok" for r in found), "failed": sum(r.get("status") != "ok" for r in found),
            "unfinished": unfinished}


def _load_sweep(folder: str, into: Loaded) -> None:
    path = Path(folder)
    jobs = sweep_job_dirs(path)
    if not jobs:
        raise ArtefactError(f"no sweep at {folder}: it has no job folders <n>/{SWEEP_FILES['job']}; give the "
                            "folder of an `srl sweep -m` run (its hydra.sweep.dir), e.g. outputs/multirun/sweep")
    every = read_job_records(path, archived=True)
    found = [r for r in every if r.get("status") != ARCHIVED]  # a job that found its run archived ran nothing
    into.archived += [r["archived"] for r in every if r.get("status") == ARCHIVED]
    invocations = read_invocations(path) or [{}]
    by_invocation: dict[int | None, list[dict[str, Any]]] = {}
    for r in found:
        by_invocation.setdefault(invocation_of(r["job"], invocations), []).append(r)
    done = {r["job"] for r in every}
    for i, inv in enumerate(invocations):  # a job folder without its record: still running, or killed
        own = [int(j.name) for j in jobs if invocation_of(int(j.name), invocations) == i]
        into.sweeps.append(_sweep_line(folder, inv, by_invocation.get(i, []), sum(j not in done for j in own)))
    for r in found:
        r["run_key"] = run_key(r)
        if r.get("status") != "ok" or not r.get("rl_run_dir"):
            continue
        episodes = checked_artefact(r, "rl_episodes")
        if episodes is None:
            into.missing.append(str(Path(r["rl_run_dir"]) / RL_FILES["episodes"]))
            continue
        into.episodes[r["run_key"]] = read_episodes(episodes, r["config"].get("rl", {}).get("episodes"))
    into.records += found


def _load_archive(folder: str, into: Loaded) -> None:
    files = archive_files(Path(folder))
    if not files:
        raise ArtefactError(f"no archived runs under {folder}; write them with `srl archive sweeps=[<sweep folder>] "
                            f"into={folder}`")
    lines: dict[tuple, dict[str, Any]] = {}
    for f in files:
        entry = read_archive_entry(f)
        sweep = entry.get("sweep", {})
        r = {**entry["record"], "sweep": sweep.get("folder") or folder}
        r["run_key"] = run_key(r)
        if "episodes" in entry:
            into.episodes[r["run_key"]] = pd.DataFrame(entry["episodes"])
        into.records.append(r)
        lines.setdefault((sweep.get("folder"), sweep.get("command"), sweep.get("started")), {**sweep, "runs": []}
                         )["runs"].append(r)
    for line in sorted(lines.values(), key=lambda x: (str(x.get("started")), str(x.get("folder")))):
        into.sweeps.append(_sweep_line(line.get("folder") or folder, line, line["runs"], "-"))


def _jobs(n: int) -> str:
    return f"{n} job" + ("" if n == 1 else "s")


def load_runs(c: ReportConfig) -> Loaded:
    """Every record of the sweep folders and archive folders, each finished run once with its episodes read at
    the version its record names; raises ArtefactError for a folder that is neither, a bad record or artefact,
    or one run recorded twice with different results."""
    loaded = Loaded()
    for folder in c.sweeps:
        _load_sweep(folder, loaded)
    for folder in c.archive:
        _load_archive(folder, loaded)
    if not any(r.get("status") == "ok" for r in loaded.records):
        where = ", ".join([*c.sweeps, *c.archive])
        if loaded.archived:
            first = Path(loaded.archived[0])
            others = len(loaded.records)  # failed or unfinished: no run of theirs either
            raise ArtefactError(f"no run finished in {where}: {_jobs(len(loaded.archived))} found the run archived "
                                "already" + (f", {_jobs(others)} did not finish" if others else "")
                                + f"; report the archive: archive=[{first.parent}]")
        raise ArtefactError(f"no finished job in {where}: wait for the sweep to finish, or rerun it")
    loaded.records = _once(loaded.records, loaded.episodes)
    for r in loaded.records:
        frame = loaded.episodes.get(r["run_key"])
        if frame is not None:  # the crash-optimum verdict from the episodes, where the record has none
            r.setdefault("metrics", {}).setdefault("crash_optimum", crash_optimum(frame)["detected"])
    distinguish(loaded.records)
    return loaded


def _once(records: list[dict[str, Any]], episodes: dict[str, pd.DataFrame]) -> list[dict[str, Any]]:
    """The finished records with each run once: the same run recorded twice (a sweep rerun into another folder
    that found it done, or a run archived and also in its sweep folder) counts once; two records of one run
    whose results differ are refused."""
    kept: dict[str, dict[str, Any]] = {}
    out = []
    for r in records:
        if r.get("status") != "ok":
            out.append(r)
            continue
        first = kept.get(r["run_key"])
        if first is None:
            kept[r["run_key"]] = r
            out.append(r)
        elif first.get("metrics") != r.get("metrics"):
            raise ArtefactError(f"the run {r['env']}/target{r['target']}/{r['state']}/seed{r['seed']} (identity "
                                f"{r['identity']}) is recorded twice with different results, in {first['sweep']} and "
                                f"{r['sweep']}; report one of them")
    return out


def reward_curves(records: list[dict[str, Any]], episodes: dict[str, pd.DataFrame], c: ReportConfig) -> dict:
    """Per (room, target), per state source: the bootstrap band of the moving-average reward over seeds
    (cut to the shortest run)."""
    runs: dict[tuple, dict[str, list[np.ndarray]]] = {}
    for r in records:
        if r.get("status") == "ok" and r.get("run_key") in episodes:
            reward = episodes[r["run_key"]]["reward"].to_numpy()
            runs.setdefault((r["env"], r["target"]), {}).setdefault(source_label(r), []).append(
                moving_average(reward, c.window))
    bands: dict[tuple, dict] = {}
    for room, groups in runs.items():
        for label, curves in groups.items():
            length = min(len(x) for x in curves)
            mean, low, high = mean_band(np.stack([x[:length] for x in curves]), c.confidence,
                                        min(c.resamples, 2000), c.seed)
            bands.setdefault(room, {})[label] = (mean, low, high, len(curves))
    return bands


def _fmt(value: Any, spec: str = ".0f") -> str:
    return "-" if value is None or (isinstance(value, float) and np.isnan(value)) else format(value, spec)


def _thesis(row: pd.Series) -> str:
    if pd.notna(row["thesis_hits"]):
        return f"{int(row['thesis_hits'])} ({row['thesis_source']})"
    if row["thesis_solved"] is None or pd.isna(row["thesis_solved"]):
        return "-"
    return f"{'solved' if row['thesis_solved'] else 'not solved'} ({row['thesis_source']})"


def _task_lines(c: ReportConfig, tasks: pd.DataFrame) -> list[str]:
    lines = ["", "## Gym tasks from pixels: episode reward", "",
             "Per task and state source over its seeds: the mean episode reward of each seed's last 10 episodes, "
             f"their mean, and the IQM with its {c.confidence:.0%} percentile bootstrap interval over seeds. GTC: "
             "per ground-truth entry, the max |r| over the state dimensions (mean over seeds, training data); "
             "KNN-MSE on the whole ground truth, mean ± sd over seeds.", "",
             "| task | state | seeds | reward of the last 10 per seed | mean | IQM [95% CI] | GTC | KNN-MSE | "
             "thesis |", "|---|---|---|---|---|---|---|---|---|"]
    for _, t in tasks.iterrows():
        knn = "-" if np.isnan(t["knn_mse"]) else f"{t['knn_mse']:.4f} ± {t['knn_mse_sd']:.4f}"
        lines.append(f"| {t['env']} | {t['source']} | {t['seeds']} | {t['reward_last10']} | {t['reward_mean']:.1f} | "
                     f"{t['reward_iqm']:.1f} [{t['ci_low']:.1f}, {t['ci_high']:.1f}] | {t['gtc']} | {knn} | "
                     f"{t['thesis']} |")
    return lines + _reference_lines(tasks, "task", "")


def _reference_lines(rows: pd.DataFrame, what: str, unit: str) -> list[str]:
    """One line after a table: per room or task, the KNN-MSE of its ground truth scored as its own state (SRL
    Zoo's ground-truth row: the floor on the same samples), averaged over the learned-state rows that have it."""
    if "knn_mse_reference" not in rows or not rows["knn_mse_reference"].notna().any():
        return []
    floor = rows.dropna(subset=["knn_mse_reference"]).groupby("env", sort=False)["knn_mse_reference"].mean()
    return ["", f"KNN-MSE of the ground truth itself, the floor a perfect state reaches on the same samples, per "
                f"{what}: " + ", ".join(f"{env} {value:.5f}{unit}" for env, value in floor.items()) + "."]


def markdown(c: ReportConfig, rows: pd.DataFrame, improvement: pd.DataFrame, sweeps: list[dict[str, Any]],
             records: list[dict[str, Any]], figures: list[str], missing: list[str], link: str = "",
             tasks: pd.DataFrame | None = None, probes: pd.DataFrame | None = None) -> str:
    """The report as markdown; figure links are ``link`` + file name."""
    commits = sorted({r["provenance"].get("commit", "unknown") for r in records})
    versions = sorted({r["provenance"].get("numerics_version") for r in records}, key=str)
    pooled = (f"; a row pools the runs of one identity (config digest) at one numerics version across the "
              f"{len(commits)} commits" if len(commits) > 1 else "")
    lines = ["# Results over seeds", "",
             f"Made by `{command_line(c)}` from the sweeps below; commit {', '.join(f'`{x}`' for x in commits)}, "
             f"numerics version {', '.join(map(str, versions))}{pooled}.", "",
             "## Sweeps", "",
             "| folder | command | commit | machine | started | wall time | jobs ok / failed / unfinished |",
             "|---|---|---|---|---|---|---|"]
    for s in sweeps:
        wall = (f"{s['wall_seconds'] / 60:.0f} min" if s["wall_seconds"] else
                f"{s['job_seconds'] / 60:.0f} min of jobs (" + ("running when its runs were recorded)"
                                                              if s["started"] else "no sweep.json)"))
        lines.append(f"| {s['folder']} | `{s['command'] or '-'}` | {s['commit'][:12]} | {s['machine'] or '-'} | "
                     f"{s['started'] or '-'} | {wall} | {s['ok']} / {s['failed']} / {s['unfinished']} |")
    if tasks is not None and len(tasks):
        lines += _task_lines(c, tasks)
    if len(rows):
        lines += _hits_lines(c, rows)
    if probes is not None and len(probes):
        lines += _probe_lines(probes)
    return _closing_lines(c, lines, improvement, records, figures, missing, link)


def _hits_lines(c: ReportConfig, rows: pd.DataFrame) -> list[str]:
    lines = ["", "## Target hits in the last 100 episodes", "",
              f"Per room, target and state source over its seeds: the hits of each seed, their mean, the "
              f"interquartile mean (IQM) with a {c.confidence:.0%} percentile bootstrap interval over seeds "
              f"({c.resamples} resamples, `scipy.stats.bootstrap`). Seeds: the runs n; where a learned state's "
              "encoders each carry several learner runs (`rl.seed`), encoders × learner runs per encoder, the hits "
              "grouped by encoder (seed:rl<k> is encoder seed and learner seed), the IQM over all runs and the "
              "interval a two-level bootstrap (encoders drawn with replacement, then the learner runs within "
              "each). With 3 runs a percentile interval is their min-max. Our verdict: solved when the whole "
              f"interval is at least {c.solved_hits}, not solved when it is all below, undecided otherwise; rows "
              f"with fewer than {c.min_seeds} seeds (encoders) get none. Agrees: the thesis's number lies in our "
              "interval, or its verdict is ours; undecided, the IQM differs: our interval is undecided and our IQM "
              "is on the other side of the bar from the thesis's verdict. Solved after: the episode after which "
              "the 10-episode hit rate stays at or above 0.9 (median over the seeds that got there). GTC and "
              "KNN-MSE: mean ± sd over seeds, on the training data. "
              "†: the seed's policy learned to crash (at least 80% of its last 50 episodes collisions, at most half "
              "as long as its first 50).", ""]
    evaluated = "eval_success" in rows and rows["eval_success"].notna().any()
    if evaluated:  # runs that played evaluation episodes: their success beside the thesis's headline
        lines += ["Evaluation: the share of the evaluation episodes after the last training episode (the "
                        "deterministic policy, no noise, from the room's start unless `rl.evaluation.starts` says "
                        "otherwise) that reached the target, per seed, and its mean.", ""]
    lines += ["| room | target | state | seeds | hits per seed | mean | IQM [95% CI] | solved after (seeds) | "
              "GTC mean (x / y / theta) | KNN-MSE | thesis | ours | agrees |"
              + (" evaluation (mean) |" if evaluated else ""),
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|" + ("---|" if evaluated else "")]
    for _, r in rows.iterrows():
        failed = f"; failed: seed {r['failed_seeds']}" if r["failed_seeds"] else ""
        if not r["seeds"]:
            lines.append(f"| {r['env']} | {r['target']} | {r['source']} | 0{failed} | - | - | - | - | - | - | "
                         f"{_thesis(r)} | - | - |" + (" - |" if evaluated else ""))
            continue
        gtc = "-" if np.isnan(r["gtc_mean"]) else (f"{r['gtc_mean']:.2f} ± {r['gtc_mean_sd']:.2f} "
                                                   f"({r['gtc_x']:.2f} / {r['gtc_y']:.2f} / {r['gtc_theta']:.2f})")
        knn = "-" if np.isnan(r["knn_mse"]) else f"{r['knn_mse']:.4f} ± {r['knn_mse_sd']:.4f}"
        crashed = set(str(r["crash_seeds"]).split()) if r["crash_seeds"] else set()
        labels = str(r["seed_list"]).split()
        marked = [f"{h}†" if label in crashed else h for label, h in zip(labels, str(r["hits"]).split(), strict=True)]
        nested = str(r["learner_runs"]) != "1"
        if nested:  # one group of learner runs per encoder
            encoders = [label.split(":")[0] for label in labels]
            hits = " / ".join(" ".join(h for h, e in zip(marked, encoders, strict=True) if e == enc)
                              for enc in dict.fromkeys(encoders))
        else:
            hits = " ".join(marked)
        n = f"{r['encoders']} × {r['learner_runs']}" if nested else f"{r['seeds']}"
        lines.append(f"| {r['env']} | {r['target']} | {r['source']} | {n}{failed} | {hits} | "
                     f"{r['hits_mean']:.1f} | {r['hits_iqm']:.1f} [{r['ci_low']:.1f}, {r['ci_high']:.1f}] | "
                     f"{_fmt(r['solved_after_median'])} ({r['solved_seeds']}/{r['seeds']}) | {gtc} | {knn} | "
                     f"{_thesis(r)} | {r['verdict']} | {r['agrees']} |" + (_evaluation_cell(r) if evaluated else ""))
    return lines + _reference_lines(rows, "room", " m^2")


def _evaluation_cell(r: pd.Series) -> str:
    if not isinstance(r.get("eval_success"), str):
        return " - |"
    return f" {r['eval_success']} ({r['eval_success_mean']:.2f}) |"


def _probe_lines(probes: pd.DataFrame) -> list[str]:
    lines = ["", "## What the state remembers of the active target", "",
             "In a room that draws its target per episode, the accuracy of a linear probe (logistic regression, "
             "5-fold with whole episodes held out) reading the active target from the learned state, on the "
             "training data from the step the cue is hidden on; beside it the same probe on the robot's pose alone "
             "(what the position tells of the target in that data) and the most common target's share. A state "
             "that remembers the cue beats both.", "",
             "| room | state | seeds | from step | probe per seed | mean ± sd | pose alone | chance |",
             "|---|---|---|---|---|---|---|---|"]
    for _, p in probes.iterrows():
        lines.append(f"| {p['env']} | {p['source']} | {p['seeds']} | {p['from_step']} | {p['probe']} | "
                     f"{p['probe_mean']:.2f} ± {p['probe_sd']:.2f} | {p['pose_mean']:.2f} | {p['chance_mean']:.2f} |")
    return lines


def _closing_lines(c: ReportConfig, lines: list[str], improvement: pd.DataFrame, records: list[dict[str, Any]],
                   figures: list[str], missing: list[str], link: str) -> str:
    if len(improvement):
        lines += ["", "## Which state source beats which", "",
                  "P(X > Y): the probability that a run of X hits the target more often in the last 100 episodes "
                  f"than a run of Y (ties count a half), with its {c.confidence:.0%} bootstrap interval; 0.5 is "
                  "no difference.", "", "| room | target | X | Y | seeds X / Y | P(X > Y) [95% CI] |",
                  "|---|---|---|---|---|---|"]
        for _, p in improvement.iterrows():
            lines.append(f"| {p['env']} | {p['target']} | {p['x']} | {p['y']} | {p['x_seeds']} / {p['y_seeds']} | "
                         f"{p['p_x_beats_y']:.2f} [{p['ci_low']:.2f}, {p['ci_high']:.2f}] |")
    lines += ["", "## Figures", ""] + [f"![{Path(f).stem}]({link}{f})" for f in figures]
    failed = [r for r in records if r.get("status") != "ok"]
    if failed:
        lines += ["", "## Failed jobs", ""]
        lines += [f"- {r['env']}/target{r['target']}/{r['state']}/seed{r['seed']} ({r['sweep']}): "
                  f"{r.get('reason', 'no reason recorded')}" for r in failed]
    if missing:
        lines += ["", f"Reward curves left out: {len(missing)} finished runs have no episodes file "
                      f"({', '.join(missing[:3])}{' ...' if len(missing) > 3 else ''})."]
    return "\n".join(lines) + "\n"


def _publish(tmp: Path, out: Path) -> None:
    """Moves the freshly written files from ``tmp`` into ``out``, removing an older report's files first (a
    room that is no longer reported must not keep its old figure)."""
    out.mkdir(parents=True, exist_ok=True)
    for old in [*(out / f for f in REPORT_FILES.values()), *out.glob("rewards_*.png")]:
        old.unlink(missing_ok=True)
    for f in tmp.iterdir():
        os.replace(f, out / f.name)
    tmp.rmdir()


def run(cfg: DictConfig) -> StageResult:
    """Writes the report of the sweep folders in a composed ``report`` config; returns its folder as the run,
    with its tables as metrics."""
    c: ReportConfig = to_object(cfg, ReportConfig)
    validate_report(c)
    console = stderr_console()
    loaded = load_runs(c)
    records, sweeps, missing = loaded.records, loaded.sweeps, loaded.missing
    bands = reward_curves(records, loaded.episodes, c)
    rooms = [r for r in records if not r.get("task")]  # the gym tasks have no target to hit: a table of their own
    rows = result_rows(rooms, c.solved_hits, c.min_seeds, c.confidence, c.resamples, c.seed)
    improvement = improvement_rows(rooms, c.confidence, c.resamples, c.seed)
    tasks = task_rows(records, c.confidence, c.resamples, c.seed)
    probes = probe_rows(rooms)

    out = Path(c.out) if c.out else report_dir(c.out_root, c.name)
    ensure_writable_dir(out.parent)
    tmp = out.parent / f".{out.name}.tmp-{os.getpid()}"
    tmp.mkdir(exist_ok=True)
    try:
        rows.to_csv(tmp / REPORT_FILES["rows"], index=False, float_format="%.6g")
        improvement.to_csv(tmp / REPORT_FILES["improvement"], index=False, float_format="%.6g")
        figures = []
        if len(rows):
            figures.append(REPORT_FILES["hits"])
            if c.figures:
                hits_figure(rows, c.solved_hits, c.confidence, tmp / REPORT_FILES["hits"])
        if len(tasks):
            tasks.to_csv(tmp / REPORT_FILES["tasks"], index=False, float_format="%.6g")
        if len(probes):
            probes.to_csv(tmp / REPORT_FILES["probes"], index=False, float_format="%.6g")
            if c.figures:
                probe_figure(probes, tmp / REPORT_FILES["probe_figure"])
            figures.append(REPORT_FILES["probe_figure"])
        task_envs = {r["env"] for r in records if r.get("task")}
        for (env, target), curves in sorted(bands.items()):
            name = f"rewards_{env}_target{target}.png"
            if c.figures:
                reward_bands(curves, c.window, c.confidence, env if env in task_envs else f"{env}, target {target}",
                             tmp / name)
            figures.append(name)
        (tmp / REPORT_FILES["markdown"]).write_text(markdown(c, rows, improvement, sweeps, records, figures, missing,
                                                             tasks=tasks, probes=probes))
        if c.markdown:
            page = Path(c.markdown)
            link = os.path.relpath(out, page.parent or Path(".")).replace(os.sep, "/") + "/"
            text = markdown(c, rows, improvement, sweeps, records, figures, missing, link, tasks, probes)
        _publish(tmp, out)
    except BaseException:
        for f in tmp.glob("*"):
            f.unlink()
        tmp.rmdir()
        raise
    if c.markdown:
        ensure_writable_dir(page.parent)
        with atomic_write(page) as f:
            f.write_text(text)
    for _, t in tasks.iterrows():
        console.print(f"{t['env']}/{t['source']}: {t['seeds']} seeds, reward of the last 10 {t['reward_last10']}, "
                      f"IQM {t['reward_iqm']:.1f} [{t['ci_low']:.1f}, {t['ci_high']:.1f}]")
    for _, r in (rows[rows["seeds"] > 0] if len(rows) else rows).iterrows():
        console.print(f"{r['env']}/target{r['target']}/{r['source']}: {r['seeds']} seeds, hits {r['hits']}, "
                      f"IQM {r['hits_iqm']:.1f} [{r['ci_low']:.1f}, {r['ci_high']:.1f}], {r['verdict']}"
                      + (f", thesis {_thesis(r)}: agrees {r['agrees']}" if r["agrees"] != "-" else ""))
    console.print(f"wrote [bold]{out}[/]: " + ", ".join(sorted(p.name for p in out.iterdir()))
                  + (f"; and {c.markdown}" if c.markdown else ""))
    return StageResult("report", run=out, metrics={"rows": rows, "improvement": improvement})
