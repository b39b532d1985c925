"""The prior-weight search: runs named after their weights, the search space of a set, the objective a sweep job
returns, and an Optuna study through `srl sweep -m +experiment=tune_weights` that is stored, resumed and read."""

from __future__ import annotations

import json
import re
from pathlib import Path

import optuna
import pandas as pd
import pytest
from omegaconf import OmegaConf

from srlcli.config import compose_config
from srlcli.errors import ConfigError, SrlError
from srlcli.schema import SweepConfig, digest, to_object, validate_sweep
from srlcli.sweep import objective_value
from srlcli.tuning import LR_FACTORS, WEIGHT_FACTORS, best_command, prior_weights_space

TINY = ("collect.samples=300", "collect.preview_frames=2", "priors.epochs=1", "priors.batch_size=64",
        "priors.split_size=100")


def test_digest_names_runs_after_their_values():
    weights = OmegaConf.create({"a": 1.0, "b": 2.0})
    assert digest(weights, 5e-4) == digest({"b": 2.0, "a": 1.0}, 5e-4)  # a node or its values, any key order
    assert digest(weights, 5e-4) != digest(weights, 1e-3)
    assert digest(weights, 5e-4) != digest({"a": 1.0, "b": 2.5}, 5e-4)
    assert len(digest(weights)) == 8 and int(digest(weights), 16) >= 0


@pytest.mark.parametrize("prior_set", ["set1", "set3"])
def test_the_search_space_is_every_weight_of_the_set_and_its_lr(prior_set):
    cfg = compose_config("sweep", [f"priors={prior_set}", f"priors.weights.{_first_weight(prior_set)}=0"])
    trial = optuna.create_study(sampler=optuna.samplers.RandomSampler(seed=0)).ask()
    prior_weights_space(cfg, trial)
    searched = {k.removeprefix("priors.weights.") for k in trial.params if k.startswith("priors.weights.")}
    nonzero = {k for k, w in cfg.priors.weights.items() if w > 0}
    assert searched == nonzero and _first_weight(prior_set) not in searched  # a left-out prior stays left out
    for name in nonzero:
        value, weight = trial.params[f"priors.weights.{name}"], cfg.priors.weights[name]
        assert weight * WEIGHT_FACTORS[0] <= value <= weight * WEIGHT_FACTORS[1]
    assert cfg.priors.lr * LR_FACTORS[0] <= trial.params["priors.lr"] <= cfg.priors.lr * LR_FACTORS[1]


def _first_weight(prior_set: str) -> str:
    return next(iter(compose_config("sweep", [f"priors={prior_set}"]).priors.weights))


def test_the_best_command_takes_the_study_s_choices_and_the_best_weights():
    command = best_command({"priors.lr": 0.000123456789, "priors.weights.causality_continuous": 2.5},
                           {"env": "l_shape", "priors": "set3", "encoder": "early_fusion"},
                           ["+experiment=tune_weights", "env=l_shape", "priors.epochs=5", "seed=2",
                            "priors.lr=tag(log, interval(1e-4,1e-3))"])
    assert command == ("srl sweep env=l_shape priors=set3 encoder=early_fusion priors.epochs=5 seed=2 "
                       "priors.name=set3_tuned priors.lr=0.000123456789 priors.weights.causality_continuous=2.5")


@pytest.mark.parametrize(("args", "needle"), [
    (("objective=gtc_mean", "stages=[collect,train_srl]"), "'gtc_mean' is out of range: comes from srl evaluate"),
    (("objective=hits_last100", "stages=[collect,train_srl,evaluate]"), "is an RL metric: add train_rl"),
    (("objective=gtc_mean", "state=gt"), "is a learned state's metric: use state=srl"),
    (("objective=bogus", "stages=[collect,train_srl,evaluate]"), "an optimiser reads one of gtc_mean"),
    (("objective=knn_ms", "stages=[collect,train_srl,evaluate]"), "(did you mean knn_mse?)"),
])
def test_an_objective_the_job_cannot_make_is_refused(args, needle):
    with pytest.raises(ConfigError, match=re.escape(needle)):
        validate_sweep(to_object(compose_config("sweep", list(args)), SweepConfig))


def test_the_cli_refuses_an_impossible_objective_before_any_work(srl, tmp_path):
    proc = srl("sweep", "objective=hits_last100", "stages=[collect,train_srl,evaluate]", cwd=tmp_path)
    assert proc.returncode == 2 and "is an RL metric: add train_rl to stages" in proc.stderr, proc.stderr
    assert not (tmp_path / "outputs").exists()


@pytest.mark.parametrize(("metrics", "needle"), [
    ({"gtc_x": 0.5, "gtc_mean": 0.5},
     "objective=gtc_nowhere is not a metric of this job; choose one of: gtc_x, gtc_mean"),
    ({"gtc_nowhere": float("nan")}, "objective gtc_nowhere is nan in this job"),
    ({"gtc_nowhere": None}, "objective gtc_nowhere is None in this job"),
])
def test_an_objective_the_job_did_not_make_or_that_is_not_finite_fails_the_job(metrics, needle):
    with pytest.raises(SrlError, match=re.escape(needle)):
        objective_value({"metrics": metrics}, "gtc_nowhere")
    assert objective_value({"metrics": {"gtc_nowhere": 0.25}}, "gtc_nowhere") == 0.25


@pytest.mark.slow
def test_a_study_is_stored_resumed_and_its_best_trial_named(srl, tmp_path):
    run = ("sweep", "-m", "+experiment=tune_weights", *TINY, "hydra.sweeper.n_jobs=1")
    first = srl(*run, "hydra.sweeper.n_trials=2", cwd=tmp_path)
    assert first.returncode == 0, first.stderr
    sweep_dir = tmp_path / "outputs/multirun/tune_weights_small_square_set3"
    records = [json.loads((sweep_dir / str(n) / "job.json").read_text()) for n in (0, 1)]
    trials = pd.read_csv(sweep_dir / "study.csv")
    # each trial's value is its job's GTC mean, from its own encoder, in its own folder
    assert trials["value"].tolist() == pytest.approx([r["metrics"]["gtc_mean"] for r in records], rel=1e-5)
    assert len({r["state"] for r in records}) == 2
    for r in records:
        assert (tmp_path / "outputs/small_square/srl" / f"{r['state']}-early_fusion-seed0/encoder.pt").exists()

    again = srl(*run, "hydra.sweeper.n_trials=1", cwd=tmp_path)  # the same command: the stored study goes on
    assert again.returncode == 0, again.stderr
    trials = pd.read_csv(sweep_dir / "study.csv")
    assert trials["trial"].tolist() == [0, 1, 2] and (trials["state"] == "COMPLETE").all()
    best = OmegaConf.load(sweep_dir / "best_trial.yaml")
    assert best.value == pytest.approx(trials["value"].max()) and best.trial == int(trials["value"].idxmax())
    assert best.command.startswith("srl sweep env=small_square priors=set3 encoder=early_fusion collect.samples=300")
    assert "priors.name=set3_tuned" in best.command and "priors.weights.causality_continuous=" in best.command
    assert f"best: trial {best.trial}, gtc_mean" in again.stderr + again.stdout
    assert Path(sweep_dir / "study.png").stat().st_size > 0


def test_an_optimising_sweep_that_would_make_its_objective_worse_is_refused_before_any_job(srl, tmp_path):
    proc = srl("sweep", "-m", "+experiment=tune_weights", "objective=knn_mse", cwd=tmp_path)
    assert proc.returncode == 2, proc.stderr
    line = proc.stderr.strip()
    assert "\n" not in line and "objective=knn_mse improves as it falls: use minimize" in line, line
    assert not (tmp_path / "outputs").exists()


def test_each_objective_has_a_study_of_its_own():
    # a study reused across objectives would rank a GTC value as the best hits
    cfg = compose_config("sweep", ["+experiment=tune_weights"])
    from hydra import compose, initialize_config_dir

    from srlcli.paths import conf_dir

    with initialize_config_dir(config_dir=str(conf_dir()), version_base=None):
        hydra_cfg = compose(config_name="sweep", overrides=["+experiment=tune_weights"], return_hydra_config=True)
    name = OmegaConf.to_container(hydra_cfg.hydra.sweeper, resolve=False)["study_name"]
    assert "${objective}" in name and cfg.objective == "gtc_mean"
