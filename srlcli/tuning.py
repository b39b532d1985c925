"""Prior-weight search with Optuna (``srl sweep -m +experiment=tune_weights``): the search space Hydra's Optuna
sweeper asks for each trial, and the study read back after the multirun (every trial, the best one, and the
command that trains it again).

The study lives in an SQLite file in the multirun's folder, so the same command run again loads it and adds
its trials to the ones already there (Optuna's ``load_if_exists``).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd
from omegaconf import DictConfig

# Each weight of the chosen prior set is searched log-uniformly between these multiples of its set's value, and
# the learning rate likewise. Adam makes the loss's overall scale irrelevant, so it is the ratios between the
# weights that the search moves. A weight of 0 (a prior the set leaves out) stays 0.
WEIGHT_FACTORS = (0.1, 10.0)
LR_FACTORS = (0.2, 5.0)
STUDY_FILES = {"trials": "study.csv", "figure": "study.png", "best": "best_trial.yaml"}


def prior_weights_space(cfg: DictConfig, trial: Any) -> None:
    """Suggests every nonzero weight of ``cfg.priors`` and its lr for one Optuna trial (the sweeper's
    ``custom_search_space``): ``priors.weights.<prior>`` and ``priors.lr``, which become the trial's overrides."""
    low, high = WEIGHT_FACTORS
    for name, weight in cfg.priors.weights.items():
        if weight > 0:
            trial.suggest_float(f"priors.weights.{name}", weight * low, weight * high, log=True)
    lr = float(cfg.priors.lr)
    trial.suggest_float("priors.lr", lr * LR_FACTORS[0], lr * LR_FACTORS[1], log=True)


@dataclass(frozen=True)
class StudyResult:
    """A study read back: every trial (number, state, value, params) and the best finished one."""

    trials: pd.DataFrame
    best_number: int | None
    best_value: float | None
    best_params: dict[str, Any]
    direction: str


def read_study(storage: str, study_name: str) -> StudyResult:
    """Returns the trials of the stored study ``study_name`` and its best finished trial."""
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study = optuna.load_study(study_name=study_name, storage=storage)
    rows = [{"trial": t.number, "state": t.state.name, "value": t.value,
             **{f"param:{k}": v for k, v in t.params.items()}} for t in study.trials]
    complete = [t for t in study.trials if t.state == optuna.trial.TrialState.COMPLETE]
    best = study.best_trial if complete else None
    return StudyResult(trials=pd.DataFrame(rows), best_number=best.number if best else None,
                       best_value=best.value if best else None, best_params=dict(best.params) if best else {},
                       direction=study.direction.name.lower())


def best_command(best_params: dict[str, Any], choices: dict[str, str], overrides: list[str]) -> str:
    """The `srl sweep` command that runs the whole pipeline (down to DDPG) on the best trial's weights: the
    study's room, set and encoder, its other command-line ``overrides`` (not those the search set), the best
    params, and the set named ``<set>_tuned`` so its runs sit beside the default set's, not in their folders."""
    picked = [f"{group}={choices[group]}" for group in ("env", "priors", "encoder") if group in choices]
    dropped = ("+experiment=", "experiment=", "env=", "priors=", "encoder=", "objective=", "stages=")
    kept = [o for o in overrides if not o.startswith(dropped) and o.split("=", 1)[0] not in best_params]
    # every digit: DDPG and the priors' training move a long way on a weight's sixth digit
    params = [f"{k}={v!r}" for k, v in best_params.items()]
    return " ".join(["srl sweep", *picked, *kept, f"priors.name={choices.get('priors', 'priors')}_tuned", *params])


def write_study(result: StudyResult, objective: str, sweep_dir: Path, command: str) -> dict[str, Path]:
    """Writes study.csv (every trial), study.png (the objective per trial and the best so far) and
    best_trial.yaml (the best trial, its value and command) into ``sweep_dir``; returns their paths."""
    from omegaconf import OmegaConf

    from srlcli.plots.study import study_figure
    from srlcli.runs import atomic_write

    paths = {key: sweep_dir / name for key, name in STUDY_FILES.items()}
    with atomic_write(paths["trials"]) as tmp:
        result.trials.to_csv(tmp, index=False, float_format="%.6g")
    study_figure(result.trials, objective, result.direction, paths["figure"])
    best = {"trial": result.best_number, "objective": objective, "value": result.best_value,
            "direction": result.direction, "params": result.best_params, "command": command}
    with atomic_write(paths["best"]) as tmp:
        tmp.write_text(OmegaConf.to_yaml(OmegaConf.create(best)))
    return paths
