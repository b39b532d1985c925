"""srl calibrate: does DDPG on the ground-truth state solve this room, and if not, how does it fail?

For every seed, `srl train-rl state=gt` with the room's settings (its runs kept under the calibration's
folder, so a changed room never clashes with the shipped one's runs), then a verdict per seed and the room's
over its seeds by their IQM (srlcli/analysis/calibration.py); where the room is not solved, the command that
calibrates it with the recommended learner setting (``rl=recommended``) and what fixed comparable rooms.
Writes ``outputs/<env>/calibrate/<name>/``: ``calibration.md``, ``calibration.csv``, ``episode_lengths.png``
and each run's figures under ``runs/``.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig
from rich.markup import escape

from srlcli.analysis.calibration import SUGGESTIONS, overall_verdict, seed_score, seed_verdict
from srlcli.config import compose_stage
from srlcli.outcome import StageResult
from srlcli.plots.calibration import episode_lengths
from srlcli.plots.figures import visited_positions
from srlcli.progress import stderr_console
from srlcli.rl.curriculum import LEVELS, crash_baseline_steps, gated_level
from srlcli.rl.reward import PATH_MARGIN_M, path_margin, robot_paths
from srlcli.runs import CALIBRATE_FILES, RL_FILES, atomic_write, calibrate_dir, ensure_writable_dir, git_commit
from srlcli.schema import CalibrateConfig, to_object, validate_calibrate
from srlcli.sim.geodesic import PathDistance
from srlcli.stages import run_stage

RECOMMENDED = "recommended"  # conf/rl/recommended.yaml: the learner setting that solved the shipped rooms


def train_rl_config(cfg: DictConfig, seed: int, runs_root: Path) -> DictConfig:
    """The `srl train-rl state=gt` config of one seed with this calibration's room, robot and DDPG."""
    return compose_stage("train_rl", cfg, ("env", "robot", "rl", "threads", "overwrite"), ["state=gt"], seed=seed,
                         out_root=str(runs_root))


def start_to_target(c: CalibrateConfig) -> tuple[float, float]:
    """The straight-line and the shortest collision-free path distance from the start to the room's target (to
    the farthest of its targets along the path where it draws one per episode)."""
    start = (c.env.start.x, c.env.start.y)
    targets = c.env.targets if c.env.target_draw == "episode" else [c.env.targets[c.env.target]]
    paths = PathDistance(c.env, c.robot.collision_distance_m)
    target = max(targets, key=lambda t: paths(*start, t))
    return math.dist(start, target), paths(*start, target)


def _geometry(c: CalibrateConfig) -> tuple[str, float, float, PathDistance]:
    """The page's sentence on the way from start to target, its straight and path lengths (``start_to_target``),
    and the room's ``robot_paths``. Raises ConfigError where no path joins the start to the target."""
    paths = robot_paths(c.env, c.robot.collision_distance_m)
    margin = path_margin(paths, c.robot.collision_distance_m)
    straight, path = start_to_target(c)
    return (f"Start to target: {straight:.1f} m in a straight line, {path:.1f} m along the shortest collision-free "
            "path." + (f" The learner's path options keep {margin:g} m beyond the collision distance from walls and "
                       f"blocks here, not {PATH_MARGIN_M:g} m: the full margin closes a passage between them."
                       if margin < PATH_MARGIN_M else ""), straight, path, paths)


def _overrides() -> list[str] | None:
    """This calibration's overrides (the job's own inside a multirun), after the search path it was given (a
    room of the user's own is found there, so the commands the page names need it too); None outside a Hydra
    app (tests, Python)."""
    try:
        overrides = HydraConfig.get().overrides
    except ValueError:
        return None
    return [*(o for o in overrides.hydra if o.startswith("hydra.searchpath=")), *overrides.task]


def _command() -> str:
    """This calibration's command line."""
    overrides = _overrides()
    return "srl calibrate (from Python)" if overrides is None else " ".join(["srl calibrate", *overrides])


def recommended_command(overrides: list[str] | None, room: str) -> str:
    """The command that calibrates the same room, seeds and robot with the recommended learner setting
    (``rl=recommended``, conf/rl/recommended.yaml): this command's overrides less its learner settings (``rl``,
    ``rl.*``) and name, plus ``rl=recommended name=recommended``."""
    kept = [o for o in (overrides if overrides is not None else [f"env={room}"])
            if not o.lstrip("+~").startswith(("rl=", "rl.", "name="))]
    return " ".join(["srl calibrate", *kept, f"rl={RECOMMENDED}", f"name={RECOMMENDED}"])


def longer_command(overrides: list[str] | None, room: str, c: CalibrateConfig) -> str:
    """The command that calibrates the same room, seeds and learner with twice the episodes and twice the start
    curriculum's (``rl.episodes``, ``rl.start_curriculum``), under a name of its own."""
    kept = [o for o in (overrides if overrides is not None else [f"env={room}"])
            if not o.lstrip("+~").startswith(("rl.episodes=", "rl.start_curriculum=", "name="))]
    return " ".join(["srl calibrate", *kept, f"rl.episodes={2 * c.rl.episodes}",
                     f"rl.start_curriculum={2 * c.rl.start_curriculum}", f"name={c.name}_longer"])


def _gated(c: CalibrateConfig) -> bool:
    return c.rl.start_curriculum > 0 and c.rl.curriculum_gate > 0


def _level(level: int) -> str:
    return "finished" if level > LEVELS else f"level {level} of {LEVELS}"


def _suggestion(c: CalibrateConfig, overall: str, results: dict[int, dict[str, Any]], straight: float,
                path: float) -> str:
    """What to try where the room is not solved: the recommended setting (where this was not it), twice the
    budget where a gated curriculum stopped short of the room's start in most seeds not solved, and what fixed
    comparable rooms for the room's failure."""
    if overall == "solved":
        return ""
    suggestion = SUGGESTIONS.get(overall, "")
    if path > 1.2 * straight and c.rl.reward.distance != "path":  # eq. 4.3 on the straight-line distance only
        suggestion += (f"; here a wall stands on the straight line ({path:.1f} m round it against {straight:.1f} m "
                       "straight), so eq. 4.3's step reward pulls toward the wall's near side")
    failed = [r for r in results.values() if r["verdict"] != "solved"]
    short = [r["curriculum_level"] for r in failed if _gated(c) and r["curriculum_level"] <= LEVELS]
    if failed and 2 * len(short) >= len(failed):
        suggestion = (f"the gated start curriculum stopped short of the room's start in {len(short)} of the "
                      f"{len(failed)} seeds not solved (level {', '.join(map(str, short))} of {LEVELS} after its "
                      f"{c.rl.start_curriculum} episodes), so their last episodes begin farther out than the policy "
                      f"was ever brought; twice the budget: `{longer_command(_overrides(), c.env.name, c)}`"
                      + (f"; otherwise {suggestion}" if suggestion else ""))
    if c.rl.name != RECOMMENDED:
        suggestion = (f"the recommended setting, `{recommended_command(_overrides(), c.env.name)}`"
                      + (f"; otherwise {suggestion}" if suggestion else ""))
    return suggestion


def run(cfg: DictConfig) -> StageResult:
    """Calibrates one room; returns the calibration folder as the run, with metrics {"overall": verdict, "iqm":
    Estimate, "seeds": {seed: verdict numbers}}; a seed's failing train-rl fails the calibration."""
    c: CalibrateConfig = to_object(cfg, CalibrateConfig)
    validate_calibrate(c)
    geometry, straight, path, paths = _geometry(c)  # before anything is written: a room no path crosses is refused
    console = stderr_console()
    out = calibrate_dir(c.out_root, c.env.name, c.name)
    ensure_writable_dir(out)
    runs_root = out / CALIBRATE_FILES["runs"]
    episodes: dict[int, pd.DataFrame] = {}
    results: dict[int, dict[str, Any]] = {}
    # a start curriculum's first episodes are short by design: the crash check compares with the shortest drive
    baseline = crash_baseline_steps(c.env, c.rl.start_curriculum, c.robot.collision_distance_m, paths)
    for seed in c.seeds:
        console.print(f"calibrate {c.env.name}: seed {seed} ({len(episodes) + 1} of {len(c.seeds)})")
        trained = run_stage("train_rl", train_rl_config(cfg, seed, runs_root))
        if trained.failure is not None:
            raise trained.failure
        run_dir = Path(trained.run)
        episodes[seed] = pd.read_csv(run_dir / RL_FILES["episodes"])
        evaluation = run_dir / RL_FILES["evaluation"]
        results[seed] = {"run": str(run_dir), **seed_verdict(episodes[seed], c.solved_hits, baseline,
                                                             pd.read_csv(evaluation) if evaluation.exists() else None)}
        if _gated(c):  # where its curriculum got to, read back from the run's own outcomes
            results[seed]["curriculum_level"] = gated_level(episodes[seed]["outcome"].tolist(), c.rl.start_curriculum,
                                                            c.rl.curriculum_gate)
        with np.load(run_dir / RL_FILES["trajectories"]) as traj:
            visited_positions(traj["pose"], traj["episode"], c.env, f"{c.env.name}, seed {seed}: visited positions",
                              out / f"visited_seed{seed}.png")
    overall, estimate = overall_verdict([r["verdict"] for r in results.values()],
                                        [seed_score(r) for r in results.values()], c.solved_hits)
    verdicts = {seed: r["verdict"] for seed, r in results.items()}
    episode_lengths(episodes, verdicts, f"{c.env.name} on ground truth: {overall}", out / CALIBRATE_FILES["lengths"])
    rows = pd.DataFrame([{"seed": seed, **r} for seed, r in results.items()])
    with atomic_write(out / CALIBRATE_FILES["rows"]) as tmp:
        rows.to_csv(tmp, index=False, float_format="%.4g")
    suggestion = _suggestion(c, overall, results, straight, path)
    n = len(results)
    judged = (f"IQM of the seeds' scores {estimate.point:.1f}, 95% bootstrap interval [{estimate.low:.1f}, "
              f"{estimate.high:.1f}], n = {n} seeds; a seed's score is its hits in the last 100 episodes or its "
              "evaluation success in percent, whichever is higher; solved at an IQM of "
              f"{c.solved_hits} or more" + ("; with 3 seeds or fewer the percentile interval is their min-max"
                                             if n <= 3 else ""))
    lines = [f"# Calibration of {c.env.name} on ground truth", "",
             f"Made by `{_command()}` at commit `{git_commit()}`.", "",
             geometry, "",
             f"{c.rl.algorithm.upper()} (rl={c.rl.name}) on (x_r, y_r, theta_r, x_t, y_t) with the room's settings, "
             f"{c.rl.episodes} episodes, seeds "
             f"{', '.join(map(str, c.seeds))}. Overall: **{overall}** ({judged})."
             + (f" Suggestion: {suggestion}." if suggestion else ""), "",
             "| seed | verdict | hits in the last 100 | evaluation success | collisions / time-outs / targets | "
             "mean steps, first 50 / last 50 | time-outs in the last 50 | hits, last 50 minus the 50 before |",
             "|---|---|---|---|---|---|---|---|"]
    for seed, r in results.items():
        first = (f"{r['crash_baseline_steps']:.0f} (shortest drive)" if r["crash_baseline"] == "shortest path"
                 else f"{r['mean_steps_first50']:.0f}") if r["mean_steps_first50"] is not None else None
        steps = f"{first} / {r['mean_steps_last50']:.0f}" if first is not None else "-"
        evaluated = "-" if r["eval_success"] is None else f"{r['eval_success']:.0%}"
        verdict = r["verdict"] + (f" (curriculum {_level(r['curriculum_level'])})" if _gated(c) else "")
        lines.append(f"| {seed} | {verdict} | {r['hits_last100']} | {evaluated} | {r['collisions']} / "
                     f"{r['timeouts']} / "
                     f"{r['targets']} | {steps} | {r['timeout_share_last50']:.0%} | {r['hit_trend_last50']:+d} |")
    lines += ["", f"![episode lengths]({CALIBRATE_FILES['lengths']})"]
    lines += [f"![seed {seed}](visited_seed{seed}.png)" for seed in c.seeds]
    with atomic_write(out / CALIBRATE_FILES["markdown"]) as tmp:
        tmp.write_text("\n".join(lines) + "\n")
    for seed, r in results.items():
        console.print(f"calibrate {c.env.name}: seed {seed}: {r['verdict']} ({r['hits_last100']} hits in the last "
                      f"100)")
    console.print(f"calibrate {c.env.name}: [bold]{overall}[/] (IQM {estimate.point:.1f} [{estimate.low:.1f}, "
                  f"{estimate.high:.1f}], n = {n})" + (f"; {escape(suggestion)}" if suggestion else "")
                  + f"; wrote [bold]{escape(str(out))}[/]")  # a command's [..] is text, not markup
    return StageResult("calibrate", run=out, metrics={"overall": overall, "iqm": estimate, "seeds": results})
