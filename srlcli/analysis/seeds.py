"""Results over seeds from sweep job records: one row per room, target and state source (thesis 5.1, 5.2).

Pure functions on the records' dicts (as `srl sweep -m` writes them in <sweep>/<n>/job.json): the report
stage reads the folders and writes what these return.
"""

from __future__ import annotations

from itertools import combinations
from typing import Any

import numpy as np
import pandas as pd

from srlcli.analysis.statistics import improvement_interval, iqm_interval, nested_iqm_interval
from srlcli.analysis.thesis import RQ1_ROOMS, task_finding, thesis_result
from srlcli.runs.identity import flatten
from srlcli.runs.records import record_learner_seed

# variant: how the run departs from the thesis ("standardized", "episodes=500"), with the keys that tell apart
# runs of other configs (distinguish); run: the identity and numerics version the row pools
KEY = ("env", "target", "state", "encoder", "online", "variant", "run")
_KEY_DEFAULTS = {"encoder": "", "online": False, "variant": ""}
_STATE_ORDER = {"gt": 0, "set1": 1, "set2": 2, "set3": 3, "set4": 4}


def source_label(record: dict[str, Any]) -> str:
    """The state source of a record as the tables name it: gt, or the prior set with its encoder."""
    variant = record.get("variant") or ""
    if record["state"] == "gt":
        return f"gt ({variant})" if variant else "gt"
    online = ", online" if record.get("online") else ""
    return f"{record['state']} ({record.get('encoder', '')}{online}{', ' + variant if variant else ''})"


def group_key(record: dict[str, Any]) -> tuple:
    run = f"{record['identity']}-v{record['provenance'].get('numerics_version')}"
    return (*(record.get(k, _KEY_DEFAULTS.get(k)) for k in KEY[:-1]), run)


def distinguish(records: list[dict[str, Any]]) -> None:
    """Adds to each record's ``variant`` the keys in which its config differs from the other configs of its room,
    target and state source ("rl.lr_critic=0.001"; "numerics v2" where the numerics versions differ), so
    that runs of different identities never share a row's label. Changes the records in place."""
    groups: dict[tuple, dict[str, dict[str, Any]]] = {}
    for r in records:
        groups.setdefault(group_key(r)[:-1], {}).setdefault(group_key(r)[-1], r)
    extra: dict[str, str] = {}
    for runs in groups.values():
        if len(runs) < 2:
            continue
        flat = {run: flatten(r["config"]) for run, r in runs.items()}
        keys = sorted({k for f in flat.values() for k in f if len({repr(g.get(k)) for g in flat.values()}) > 1})
        versions = {run: r["provenance"].get("numerics_version") for run, r in runs.items()}
        for run, f in flat.items():
            words = [f"{k}={_value(f.get(k))}" for k in keys]
            if len(set(versions.values())) > 1:  # the same keys at two versions are two rows: say which is which
                words.append(f"numerics v{versions[run]}")
            extra[run] = " ".join(words)
    for r in records:
        words = extra.get(group_key(r)[-1])
        if words:
            r["variant"] = f"{r.get('variant') or ''} {words}".strip()


def _value(v: Any) -> str:
    if v is None:
        return "unset"
    if isinstance(v, list):
        return "[" + ",".join(map(str, v)) + "]"
    return f"{v:g}" if isinstance(v, float) else str(v)


def _order(key: tuple) -> tuple:
    env, target, state, encoder, online, variant, _ = key
    room = RQ1_ROOMS.index(env) if env in RQ1_ROOMS else len(RQ1_ROOMS)  # the thesis's order, then the others
    return room, env, target, _STATE_ORDER.get(state, 9), state, encoder, online, variant


def verdict(low: float, high: float, solved_hits: int) -> str:
    """solved: the whole interval at or above ``solved_hits``; not solved: the whole interval below; else
    undecided."""
    return "solved" if low >= solved_hits else "not solved" if high < solved_hits else "undecided"


def agreement(thesis_solved: bool | None, thesis_hits: int | None, low: float, high: float, ours: str,
              point: float | None = None, solved_hits: int = 90) -> str:
    """Whether our interval agrees with the thesis: with a thesis number, whether the interval holds it; with a
    verdict alone, whether ours is the same (undecided where our interval straddles the bar, and then "undecided,
    the IQM differs" where our point estimate, ``point`` against ``solved_hits``, says otherwise than the
    thesis)."""
    if thesis_hits is not None:
        return "yes" if low <= thesis_hits <= high else "no"
    if thesis_solved is None:
        return "-"
    if ours == "undecided":
        return "undecided" if point is None or (point >= solved_hits) == thesis_solved else \
            "undecided, the IQM differs"
    return "yes" if (ours == "solved") == thesis_solved else "no"


def run_label(record: dict[str, Any]) -> str:
    """A run as the tables name it: its seed, and ":rl<k>" where its learner seed k differs."""
    k = record_learner_seed(record)
    return str(record["seed"]) + (f":rl{k}" if k != record["seed"] else "")


def _spread(values: list[float]) -> tuple[float, float]:
    a = np.asarray([v for v in values if v is not None and np.isfinite(v)], dtype=np.float64)
    if not len(a):
        return float("nan"), float("nan")
    return float(a.mean()), float(a.std(ddof=1)) if len(a) > 1 else 0.0


def result_rows(records: list[dict[str, Any]], solved_hits: int = 90, min_seeds: int = 3, confidence: float = 0.95,
                resamples: int = 10000, seed: int = 0) -> pd.DataFrame:
    """One row per (room, target, state source) over its finished seeds: hits in the last 100 episodes
    (each seed, mean, IQM and its bootstrap interval), solved-after, GTC and KNN-MSE (mean and sd over
    seeds), failed seeds, and the thesis's value and verdict with whether ours agrees."""
    groups: dict[tuple, list[dict[str, Any]]] = {}
    failed: dict[tuple, list[int]] = {}
    for r in records:
        if r.get("status") == "ok" and "hits_last100" in r.get("metrics", {}):
            groups.setdefault(group_key(r), []).append(r)
        elif r.get("status") != "ok":
            failed.setdefault(group_key(r), []).append(r["seed"])
    rows = []
    for key in sorted(set(groups) | set(failed), key=_order):
        runs = sorted(groups.get(key, []), key=lambda r: (r["seed"], record_learner_seed(r)))
        env, target, state, encoder, online, variant, _ = key
        row: dict[str, Any] = {"env": env, "target": target, "source": source_label(runs[0] if runs else
                                                                                     dict(zip(KEY, key, strict=True))),
                               "state": state, "encoder": encoder, "online": online, "variant": variant,
                               "seeds": len(runs),
                               "seed_list": " ".join(run_label(r) for r in runs),
                               "failed_seeds": " ".join(str(s) for s in sorted(failed.get(key, [])))}
        thesis = thesis_result(env, target, state, encoder)
        row.update(thesis_hits=thesis.hits, thesis_solved=thesis.solved, thesis_source=thesis.source)
        if runs:
            hits = np.array([r["metrics"]["hits_last100"] for r in runs], dtype=np.float64)
            per_encoder: dict[int, list[float]] = {}
            for r, h in zip(runs, hits, strict=True):
                per_encoder.setdefault(r["seed"], []).append(h)
            nested = state != "gt" and any(len(v) > 1 for v in per_encoder.values())
            # several learner runs on an encoder: the two-level bootstrap (encoders, then their learner runs)
            est = (nested_iqm_interval([np.array(v) for v in per_encoder.values()], confidence, resamples, seed)
                   if nested else iqm_interval(hits, confidence, resamples, seed))
            counts = sorted({len(v) for v in per_encoder.values()})
            row.update(encoders=len(per_encoder) if nested else len(runs),
                       learner_runs="-".join(map(str, (counts[0], counts[-1]) if len(counts) > 1 else counts))
                       if nested else "1")
            solved = [r["metrics"].get("solved_after") for r in runs]
            done = [s for s in solved if s is not None]
            row["crash_seeds"] = " ".join(run_label(r) for r in runs if r["metrics"].get("crash_optimum"))
            row.update(hits=" ".join(str(int(h)) for h in hits), hits_mean=float(hits.mean()), hits_iqm=est.point,
                       ci_low=est.low, ci_high=est.high, solved_seeds=len(done),
                       solved_after_median=float(np.median(done)) if done else float("nan"))
            for name in ("gtc_mean", "gtc_x", "gtc_y", "gtc_theta", "knn_mse", "knn_mse_reference"):
                row[name], row[f"{name}_sd"] = _spread([r["metrics"].get(name) for r in runs])
            evaluated = [r["metrics"].get("eval_success") for r in runs]
            if any(e is not None for e in evaluated):  # the deterministic policy's success after training
                row["eval_success"] = " ".join("-" if e is None else f"{e:.1f}" for e in evaluated)
                row["eval_success_mean"] = _spread(evaluated)[0]
            enough = row["encoders"] >= min_seeds  # a learned state: its encoders, however many learner runs each
            ours = verdict(est.low, est.high, solved_hits) if enough else "too few seeds"
            row.update(verdict=ours, agrees=agreement(thesis.solved, thesis.hits, est.low, est.high, ours, est.point,
                                                      solved_hits) if enough else "-")
        rows.append(row)
    return pd.DataFrame(rows)


def task_rows(records: list[dict[str, Any]], confidence: float = 0.95, resamples: int = 10000,
              seed: int = 0) -> pd.DataFrame:
    """One row per gym task and state source over its finished seeds: the mean episode reward of the last 10
    episodes (each seed, mean, IQM and its bootstrap interval), the GTC of each ground-truth entry and KNN-MSE
    (means over seeds), and the thesis's finding."""
    groups: dict[tuple, list[dict[str, Any]]] = {}
    for r in records:
        if r.get("status") == "ok" and r.get("task") and r.get("metrics", {}).get("mean_reward_last10") is not None:
            groups.setdefault(group_key(r), []).append(r)
    rows = []
    for key in sorted(groups, key=_order):
        runs = sorted(groups[key], key=lambda r: r["seed"])
        env, target, state, encoder, online, variant, _ = key
        reward = np.array([r["metrics"]["mean_reward_last10"] for r in runs], dtype=np.float64)
        est = iqm_interval(reward, confidence, resamples, seed)
        names = [k.removeprefix("gtc_") for k in runs[0]["metrics"] if k.startswith("gtc_") and k != "gtc_mean"]
        row: dict[str, Any] = {"env": env, "source": source_label(runs[0]), "state": state, "encoder": encoder,
                               "variant": variant, "seeds": len(runs),
                               "seed_list": " ".join(str(r["seed"]) for r in runs),
                               "reward_last10": " ".join(f"{v:.0f}" for v in reward),
                               "reward_mean": float(reward.mean()), "reward_iqm": est.point,
                               "ci_low": est.low, "ci_high": est.high,
                               "gtc": " / ".join(f"{n} {_spread([r['metrics'].get(f'gtc_{n}') for r in runs])[0]:.2f}"
                                                 for n in names) or "-",
                               "thesis": task_finding(env, state)}
        for name in ("knn_mse", "knn_mse_reference"):
            row[name], row[f"{name}_sd"] = _spread([r["metrics"].get(name) for r in runs])
        rows.append(row)
    return pd.DataFrame(rows)


def probe_rows(records: list[dict[str, Any]]) -> pd.DataFrame:
    """One row per (room, target, state source) whose learned states were probed for the active target (a room
    that draws it per episode; analysis.metrics.target_probe): the probe's accuracy per seed and its mean and
    sd, beside the same probe on the pose alone and the most common target's share (means over seeds)."""
    groups: dict[tuple, list[dict[str, Any]]] = {}
    for r in records:
        if r.get("status") == "ok" and r.get("metrics", {}).get("target_probe") is not None:
            groups.setdefault(group_key(r), []).append(r)
    rows = []
    for key in sorted(groups, key=_order):
        runs = sorted(groups[key], key=lambda r: r["seed"])
        accuracy = [r["metrics"]["target_probe"] for r in runs]
        mean, sd = _spread(accuracy)
        rows.append({"env": key[0], "target": key[1], "source": source_label(runs[0]), "seeds": len(runs),
                     "seed_list": " ".join(str(r["seed"]) for r in runs),
                     "probe": " ".join(f"{a:.2f}" for a in accuracy), "probe_mean": mean, "probe_sd": sd,
                     "pose_mean": _spread([r["metrics"]["target_probe_pose"] for r in runs])[0],
                     "chance_mean": _spread([r["metrics"]["target_probe_chance"] for r in runs])[0],
                     "from_step": int(runs[0]["metrics"].get("target_probe_from_step", 0))})
    return pd.DataFrame(rows)


def improvement_rows(records: list[dict[str, Any]], confidence: float = 0.95, resamples: int = 10000,
                     seed: int = 0) -> pd.DataFrame:
    """Per room and target, for every two state sources: P(X > Y), the probability that a run of X hits the
    target more often in the last 100 episodes than a run of Y (ties count a half), with its interval."""
    hits: dict[tuple, list[float]] = {}
    for r in records:
        if r.get("status") == "ok" and "hits_last100" in r.get("metrics", {}):
            hits.setdefault(group_key(r), []).append(float(r["metrics"]["hits_last100"]))
    rows = []
    rooms = sorted({k[:2] for k in hits}, key=lambda room: _order((*room, "", "", False, "", "")))
    for room in rooms:
        keys = sorted((k for k in hits if k[:2] == room), key=_order)
        for y_key, x_key in combinations(keys, 2):  # the later source against the earlier one
            est = improvement_interval(np.array(hits[x_key]), np.array(hits[y_key]), confidence, resamples, seed)
            rows.append({"env": room[0], "target": room[1],
                         "x": source_label(dict(zip(KEY, x_key, strict=True))),
                         "y": source_label(dict(zip(KEY, y_key, strict=True))),
                         "x_seeds": len(hits[x_key]), "y_seeds": len(hits[y_key]),
                         "p_x_beats_y": est.point, "ci_low": est.low, "ci_high": est.high})
    return pd.DataFrame(rows)


def moving_average(values: np.ndarray, window: int) -> np.ndarray:
    """The ``window``-episode trailing moving average (shorter at the start), as the thesis's reward plots."""
    return pd.Series(np.asarray(values, dtype=np.float64)).rolling(window, min_periods=1).mean().to_numpy()
