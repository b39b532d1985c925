"""srl sweep: the whole pipeline (collect, train-srl, train-rl, evaluate, plot) as one Hydra job.

Each stage gets the config its own command would compose with the same choices, so a stage whose artefact
already exists with that config does nothing, and artefacts are shared with direct `srl <stage>` runs.
Jobs that would make the same artefact (several prior sets on one dataset) take a file lock on it and run
that stage one after another. Under ``-m`` every job writes ``job.json`` in its sweep folder, a failing job
is recorded with its reason while the others go on, and the end of the multirun gathers every record into
``summary.csv``, ``summary.md`` and ``summary.png`` (the thesis's results table, regenerated).
"""

from __future__ import annotations

import importlib
import math
import sys
import time
import traceback
from collections.abc import Iterator
from contextlib import contextmanager
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

import pandas as pd
from hydra.core.hydra_config import HydraConfig
from hydra.experimental.callback import Callback
from hydra.types import RunMode
from omegaconf import DictConfig, OmegaConf
from threadpoolctl import threadpool_limits

from srlcli.analysis.thesis import thesis_result
from srlcli.config import compose_config, compose_stage, load_room
from srlcli.errors import SrlError
from srlcli.paths import conf_dir
from srlcli.progress import stderr_console
from srlcli.runs import (
    RL_FILES,
    atomic_write,
    compare_dir,
    compare_run_name,
    dataset_path,
    file_lock,
    git_commit,
    learner_seed,
    machine,
    provenance,
    rl_run_dir,
    srl_run_dir,
    srl_run_name,
)
from srlcli.runs.records import (
    job_identity,
    next_job_number,
    read_invocations,
    read_job_records,
    record_learner_seed,
    run_artefacts,
    sweep_lock,
    write_invocations,
    write_job_record,
)
from srlcli.runtime import set_threads
from srlcli.schema import SWEEP_STAGES, DdpgConfig, StateSource, SweepConfig, to_object, validate_sweep

STAGES = {stage: f"srlcli.{stage}" for stage in SWEEP_STAGES}  # each stage's module
# Which of the sweep's nodes each stage's config takes (replaced whole, never merged: a prior set's weights
# must not be unioned with another's).
_SHARED = {"collect": ("env", "robot", "out_root"),  # the dataset's seed is collect.seed: one dataset per room
           "train_srl": ("env", "robot", "priors", "encoder", "seed", "out_root", "precision", "logger"),
           "train_rl": ("env", "robot", "priors", "encoder", "rl", "state", "seed", "out_root", "threads",
                        "precision", "logger"),
           "evaluate": ("env", "robot", "priors", "encoder", "state", "seed", "out_root"),
           "plot": ("env", "robot", "priors", "encoder", "state", "seed", "out_root", "logger")}


class SweepJobFailed(SrlError):
    """One sweep job failed; its record holds the reason."""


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
    if stage in ("evaluate", "plot"):  # the RL run they read is named after the job's learner and its seed
        values["learner"], values["rl_seed"] = resolved["rl"]["name"], resolved["rl"]["seed"]
    if stage in ("evaluate", "plot") and resolved["state"]["source"] == "gt":
        values["what"] = "rl"
    elif stage in ("evaluate", "plot") and "train_rl" not in resolved["stages"]:  # a representation alone
        values["what"] = "srl"
    out = OmegaConf.merge(compose_stage(stage, cfg, _SHARED[stage], **values), resolved.get(stage) or {})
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


def _describe(c: SweepConfig) -> dict[str, Any]:
    state = "gt" if c.state.source == StateSource.gt else c.priors.name
    return {"env": c.env.name, "target": c.env.target, "state": state,
            "encoder": c.encoder.name if state != "gt" else "", "online": bool(c.state.online.enabled),
            "variant": job_variant(c), "seed": c.seed, "rl_seed": learner_seed(c.seed, c.rl.seed),
            "task": c.env.gym is not None}


def job_variant(c: SweepConfig) -> str:
    """How the job departs from the thesis's state and reward: "reward_variation=eq3_5" (a learned state's
    encoder trained on another reading of Delta r), "standardized", "+target+previous_action",
    "beside=set3-early_fusion" (a second encoder's state beside the first),
    "collision=timeout", "shaping=1", "distance=path", "start_curriculum=150", "curriculum_gate=0.8",
    "episodes=500" (other than conf/rl/ddpg.yaml's 250), "sac" (rl=sac), TD3's keys ("critics=2 policy_delay=2
    target_noise=0.2" for rl=td3), "heading=sincos", "gt=cos_theta,sin_theta" (a task's
    ground truth in part), "velocity" ([s, s - s_prev]; "velocity*20" with its difference scaled), several of
    them joined by spaces, or ""; "srl_epochs=5" where the encoder trained for other epochs than its prior
    set's file says; "channels_last" for an encoder trained with encoder.channels_last."""
    reward = c.rl.reward
    departures = (  # (departs, label), in the order they are named
        (c.state.source != StateSource.gt and c.priors.reward_variation != "next",
         f"reward_variation={c.priors.reward_variation}"),
        (c.state.standardize, "standardized"),
        (bool(c.state.append), "".join(f"+{x}" for x in c.state.append)),
        (bool(c.state.beside), f"beside={c.state.beside}"),
        (reward.collision != "thesis", f"collision={reward.collision}"),
        (bool(reward.shaping), f"shaping={reward.shaping:g}"),
        (reward.distance != "euclidean", f"distance={reward.distance}"),
        (bool(c.rl.start_curriculum), f"start_curriculum={c.rl.start_curriculum}"),
        (bool(c.rl.curriculum_gate), f"curriculum_gate={c.rl.curriculum_gate:g}"),
        (c.rl.episodes != DdpgConfig.episodes, f"episodes={c.rl.episodes}"),
        (c.rl.algorithm != DdpgConfig.algorithm, c.rl.algorithm),
        (c.rl.algorithm == "ddpg" and c.rl.critics != DdpgConfig.critics, f"critics={c.rl.critics}"),
        (c.rl.policy_delay != DdpgConfig.policy_delay, f"policy_delay={c.rl.policy_delay}"),
        (c.rl.target_noise != DdpgConfig.target_noise, f"target_noise={c.rl.target_noise:g}"),
        (c.state.heading != "angle", f"heading={c.state.heading}"),
        (c.state.source == StateSource.gt and c.state.ground_truth is not None,
         f"gt={','.join(c.state.ground_truth or [])}"),
        (c.state.velocity, "velocity" if c.state.velocity_scale == 1 else f"velocity*{c.state.velocity_scale:g}"),
        (c.state.velocity_lag != 1, f"velocity_lag={c.state.velocity_lag}"),
        (c.state.source != StateSource.gt and c.priors.epochs != _set_epochs(c.priors.name),
         f"srl_epochs={c.priors.epochs}"),
        (c.state.source != StateSource.gt and c.encoder.channels_last, "channels_last"),
    )
    return " ".join(label for departs, label in departures if departs)


def _set_epochs(prior_set: str) -> int | None:
    """The epochs conf/priors/<prior_set>.yaml trains for (None for a set that is not a shipped file)."""
    path = conf_dir() / "priors" / f"{prior_set}.yaml"
    return OmegaConf.load(path).get("epochs") if path.exists() else None


def _reason(exc: BaseException, limit: int = 300) -> str:
    text = str(exc).strip().splitlines()[0] if str(exc).strip() else ""
    text = text if isinstance(exc, SrlError) else f"{type(exc).__name__}: {text}"
    return text if len(text) <= limit else text[: limit - 3] + "..."


def main(cfg: DictConfig) -> dict[str, Any] | float:
    """Runs one pipeline job; returns its record (status, timings, metrics), or with ``objective`` set that
    metric alone, the value an optimising sweeper (hydra/sweeper=optuna) reads."""
    c: SweepConfig = to_object(cfg, SweepConfig)
    validate_sweep(c)
    # One thread per job by default: two jobs fill two cores, and the results do not depend on the launcher
    # (torch's reductions give other last bits with another thread count).
    set_threads(c.threads)
    if c.threads:  # OpenMP/BLAS pools too (t-SNE, PCA): parallel jobs must not each take every core
        threadpool_limits(limits=c.threads)
    console = stderr_console()
    job_dir = _job_dir()
    stages = stages_for(c)
    config, digest = job_identity(cfg, stages, c.state.source == StateSource.gt)
    record: dict[str, Any] = {**_describe(c), "status": "running", "identity": digest, "config": config,
                              "provenance": provenance(), "stages": {}, "threads": c.threads,
                              "precision": c.precision}
    if job_dir is not None:
        record["overrides"] = list(HydraConfig.get().overrides.task)
    start = time.perf_counter()
    try:
        for stage in stages:
            stage_cfg = stage_config(stage, cfg)
            t0 = time.perf_counter()
            with file_lock(_lock_target(stage, stage_cfg)):
                result = importlib.import_module(STAGES[stage]).main(stage_cfg)
            record["stages"][stage] = round(time.perf_counter() - t0, 2)
            if stage == "evaluate":
                record["metrics"] = _headline(result)
            if stage == "plot":
                record["figures"] = _figure_folders(stage_cfg)
            if stage == "train_rl":
                record["rl_run_dir"] = str(result)
            if stage == "train_srl":
                record["srl_run_dir"] = str(result)
        record["artefacts"] = run_artefacts(*(Path(record[k]) if k in record else None
                                              for k in ("rl_run_dir", "srl_run_dir")))
        if c.objective is not None:
            record["objective"] = {"name": c.objective, "value": objective_value(record, c.objective)}
        record["status"] = "ok"
    except Exception as exc:  # the record says why; the multirun goes on with the next job
        record.update(status="failed", reason=_reason(exc))
        if not isinstance(exc, SrlError):
            record["traceback"] = traceback.format_exc()
        raise SweepJobFailed(f"job {_label(record)} failed: {record['reason']}") from None
    finally:
        record["seconds"] = round(time.perf_counter() - start, 2)
        if job_dir is not None:
            write_job_record(job_dir, record)
    if job_dir is None:  # a single run: the table and the figures, for the person at the terminal
        _report(record, console)
    else:
        console.print(f"sweep job {_label(record)} done in {record['seconds']:.0f} s: "
                      + ", ".join(f"{k} {v}" for k, v in _flat_metrics(record).items()))
    return record if c.objective is None else record["objective"]["value"]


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

    table = Table(title=f"srl sweep {_label(record)}: {record['seconds']:.0f} s "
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


def _label(record: dict[str, Any]) -> str:
    rl_seed = record_learner_seed(record)
    return (f"{record['env']}/{record['state']}/target{record['target']}/seed{record['seed']}"
            + (f"/rl{rl_seed}" if rl_seed != record["seed"] else ""))


def _headline(metrics: dict[str, Any]) -> dict[str, Any]:
    """The numbers of the results table from evaluate's output."""
    out: dict[str, Any] = {}
    if "rl" in metrics:
        rl = metrics["rl"]
        out.update(hits_last100=rl["hits_last"], mean_reward_last100=rl["mean_reward_last"],
                   mean_reward_last10=rl.get("mean_reward_last10"),
                   solved_after=rl["solved_after_episode"], crash_optimum=rl["crash_optimum"]["detected"])
        if "evaluation" in rl:  # the deterministic policy after the last training episode
            out.update(eval_success=rl["evaluation"]["success"], eval_steps=rl["evaluation"]["mean_steps"])
    if "srl" in metrics:
        train = metrics["srl"]["train"]
        out.update({f"gtc_{k}": v for k, v in train["gtc"].items()},
                   knn_mse=train["knn_mse_xy"] if "knn_mse_xy" in train else train["knn_mse"])
        reference = train.get("knn_mse_xy_reference", train.get("knn_mse_reference"))
        if reference is not None:  # metrics of an SRL run evaluated before the reference existed have none
            out["knn_mse_reference"] = reference
        probe = train.get("target_probe")
        if probe:  # a room that draws its target per episode: what the state remembers of it
            out.update(target_probe=probe["accuracy"], target_probe_pose=probe["pose_accuracy"],
                       target_probe_chance=probe["chance"], target_probe_from_step=probe["from_step"])
    return out


def _flat_metrics(record: dict[str, Any]) -> dict[str, Any]:
    return {k: (f"{v:.3g}" if isinstance(v, float) else v) for k, v in record.get("metrics", {}).items()}


# ---- the summary of a multirun ----

def write_summary(sweep_dir: Path) -> pd.DataFrame | None:
    """Gathers every job.json under ``sweep_dir`` into summary.csv, summary.md and summary.png."""
    from srlcli.plots.summary import summary_figure

    records = read_job_records(sweep_dir)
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
    compare = importlib.import_module("srlcli.compare")  # a stage, run by name as the other stages are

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
        try:
            compare.main(compose_config("compare", [f"env={env}", f"env.target={target}", f"seed={seed}",
                                                    f"runs=[{','.join(runs)}]", f"rl_runs=[{','.join(runs.values())}]",
                                                    f"name={name}", f"out_root={out_root}"]))
            written.append(compare_dir(out_root, env, name))
        except SrlError as exc:
            stderr_console().print(f"sweep: no comparison of {', '.join(runs)} in {env}: {_reason(exc)}")
    return written


def report_on(sweep_dir: Path, out_root: str) -> Path | None:
    """`srl report` on this multirun alone, into <sweep dir>/report/ (IQM and intervals over its seeds).
    Returns the folder, or None with the reason printed when there is nothing to report."""
    out = sweep_dir / "report"
    try:
        importlib.import_module("srlcli.report").main(compose_config(
            "report", [f"sweeps=['{sweep_dir}']", f"out='{out}'", f"out_root='{out_root}'"]))
        return out
    except SrlError as exc:
        stderr_console().print(f"sweep: no report: {_reason(exc)}")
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
        invocations = read_invocations(sweep_dir)
        if hasattr(self, "_t0") and invocations:
            last = next_job_number(sweep_dir) - 1
            invocations[-1].update(ended=_now(), wall_seconds=round(time.perf_counter() - self._t0, 1),
                                   last_job=last if last >= invocations[-1]["first_job"] else None)
            write_invocations(sweep_dir, invocations)
        frame = write_summary(sweep_dir)
        console = stderr_console()
        if frame is None:
            console.print(f"sweep: no job records under {sweep_dir}")
            return
        failed = int((frame["status"] != "ok").sum())
        FAILED.append(failed)
        compare_runs(read_job_records(sweep_dir), sweep_dir, str(config.out_root))
        report_on(sweep_dir, str(config.out_root))
        console.print((sweep_dir / "summary.md").read_text())
        console.print(f"sweep summary: {sweep_dir / 'summary.csv'}, summary.md, summary.png "
                      f"({len(frame) - failed} ok, {failed} failed)")
        if "optuna" in str(config.hydra.sweeper.get("_target_", "")).lower():
            _study_report(config, sweep_dir, console)


def multirun_folder(args: list[str]) -> Path:
    """The folder (hydra.sweep.dir) a `srl sweep -m` with these arguments writes into, composed as Hydra
    composes a multirun's config: without the swept values."""
    from hydra import compose, initialize_config_dir
    from hydra.core.override_parser.overrides_parser import OverridesParser

    parsed = OverridesParser.create().parse_overrides([a for a in args if not a.startswith("-")])
    fixed = [o.input_line for o in parsed if not o.is_sweep_override()]
    with initialize_config_dir(config_dir=str(conf_dir()), version_base=None, job_name="sweep"):
        cfg = compose(config_name="sweep", overrides=fixed, return_hydra_config=True)
    return Path(str(cfg.hydra.sweep.dir))


@contextmanager
def multirun(args: list[str]) -> Iterator[list[str]]:
    """Holds the multirun's folder for its life (a second `srl sweep -m` into it meanwhile is refused) and
    yields the overrides that number its jobs after the job folders already there, so that no earlier record
    is overwritten."""
    sweep_dir = multirun_folder(args)
    with sweep_lock(sweep_dir):
        offset = next_job_number(sweep_dir)
        given = any(a.startswith("hydra.sweep.subdir=") for a in args)
        yield [] if offset == 0 or given else [f"hydra.sweep.subdir='${{job_num:${{hydra.job.num}},{offset}}}'"]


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


# Failed-job counts of the multiruns that ended in this process, for the CLI's exit code. Hydra runs this
# callback after the jobs and swallows what it raises (a warning), and the jobs under joblib run in other
# processes, so the count reaches the CLI here; the CLI takes and clears it after each command.
FAILED: list[int] = []
