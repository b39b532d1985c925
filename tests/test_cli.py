"""The `srl` dispatcher: command list, unknown commands, Hydra's own flags per command."""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import refused

from srlcli.cli import COMMANDS


def test_srl_alone_and_help_list_every_command(srl, tmp_path: Path):
    for args in ((), ("--help",)):
        proc = srl(*args, cwd=tmp_path)
        assert proc.returncode == 0
        for name in COMMANDS:
            assert name in proc.stdout


def test_unknown_command_prints_the_list_and_exits_2(srl, tmp_path: Path):
    proc = srl("trian-srl", cwd=tmp_path)
    assert proc.returncode == 2
    assert "unknown command 'trian-srl'" in proc.stderr
    assert "collect" in proc.stderr


@pytest.mark.slow
def test_every_registered_command_has_a_primary_config_and_hydra_help(srl, tmp_path: Path):
    for name in COMMANDS:
        proc = srl(name, "--help", cwd=tmp_path)
        assert proc.returncode == 0, proc.stderr
        assert f"srl {name}" in proc.stdout
        assert "== Configuration groups ==" in proc.stdout and "== Config ==" in proc.stdout


def group_lines(text: str) -> dict[str, str]:
    section = text.split("== Configuration groups ==")[1].split("== Config ==")[0]
    return dict(line.split(": ", 1) for line in section.splitlines() if ": " in line)


@pytest.mark.slow
def test_help_lists_only_the_groups_a_command_composes_with_the_chosen_option_marked(srl, tmp_path: Path):
    collect = group_lines(srl("collect", "--help", cwd=tmp_path).stdout)
    assert set(collect) == {"env", "robot", "size"} and "small_square*" in collect["env"]  # no priors, encoder, state
    assert collect["size"] == "quick, thesis*"  # and not size/collect, which size=... picks for itself
    train = group_lines(srl("train-srl", "priors=set4", "--help", cwd=tmp_path).stdout)
    assert {"env", "robot", "priors", "encoder", "method", "logger", "size"} == set(train)
    assert "set4*" in train["priors"]
    assert "csv*" in train["logger"] and "mlflow" in train["logger"] and "tensorboard" in train["logger"]
    assert "recurrent" in train["method"] and "state" not in train
    sweep = group_lines(srl("sweep", "--help", cwd=tmp_path).stdout)
    assert {"state", "rl", "+experiment", "hydra/launcher"} <= set(sweep) and "rq1" in sweep["+experiment"]
    report = srl("report", "--help", cwd=tmp_path).stdout
    assert group_lines(report) == {} and "sweeps: []" in report
    bad = srl("train-srl", "priors=set9", "--help", cwd=tmp_path)  # a bad override is one line, not a help page
    assert bad.returncode == 2 and "unknown priors 'set9'" in bad.stderr and not bad.stdout


def test_bash_completion_installs_for_srl_and_completes_commands_and_overrides(srl, tmp_path: Path):
    proc = srl("collect", "-sc", "install=bash", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip().endswith("-F hydra_bash_completion srl")

    def query(line: str) -> list[str]:
        out = srl("-sc", "query=bash", cwd=tmp_path, env={"COMP_LINE": line})
        assert out.returncode == 0, out.stderr
        return out.stdout.split()

    assert query("srl col") == ["collect"]
    assert query("srl collect env=large") == ["env=large_square", "env=large_square_cones",
                                              "env=large_square_feature"]
    assert "samples=" in query("srl collect ")


def test_make_run_ends_by_saying_where_srl_is_and_where_its_runs_are():
    import subprocess
    from pathlib import Path

    root = Path(__file__).parents[1]
    out = subprocess.run(["make", "-n", "run"], cwd=root, capture_output=True, text=True, timeout=60).stdout
    assert "source .venv/bin/activate" in out and "out_root=outputs/quick" in out, out
    tour = (root / "README.md").read_text()
    assert "srl train-rl state=srl rl=sac out_root=outputs/quick" in tour  # the tour goes on from make run's runs


@pytest.mark.parametrize(("override", "suggestion"), [
    ("priors.wieghts.x=1", "did you mean priors.weights?"), ("priors.epoch=3", "did you mean priors.epochs?"),
    ("seeed=1", "did you mean seed?"), ("env=smal_square", "did you mean small_square"),
])
def test_a_misspelt_key_or_option_is_refused_with_the_closest_one(srl, tmp_path: Path, override: str,
                                                                     suggestion: str):
    refused(srl("train-srl", override, cwd=tmp_path), suggestion)
    assert not any(tmp_path.iterdir())  # nothing written


@pytest.mark.parametrize(("command", "override"), [
    ("train-srl", "priors.weights.causality_continuous=inf"), ("train-rl", "rl.lr_critic=inf"),
    ("train-rl", "rl.reward.shaping=inf"), ("train-rl", "rl.lr_actor=nan"),
])
def test_a_number_that_is_not_finite_is_refused_naming_its_key(srl, tmp_path: Path, command: str, override: str):
    key = override.split("=")[0]
    refused(srl(command, override, cwd=tmp_path), f"{key}=")
    assert "must be a finite number" in srl(command, override, cwd=tmp_path).stderr
    assert not any(tmp_path.iterdir())


def test_a_sweep_plan_lists_the_matrix_with_an_estimate_and_runs_nothing(srl, tmp_path: Path):
    proc = srl("sweep", "-m", "priors=set1,set2", "plan=true", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert "srl sweep plan: 2 jobs, nothing run" in proc.stderr
    assert "priors=set1" in proc.stderr and "priors=set2" in proc.stderr
    assert "collect (job 0)" in proc.stderr  # the second prior set reuses the first's dataset
    assert "core-minutes" in proc.stderr and "run it without plan=true" in proc.stderr
    assert not any(tmp_path.iterdir())  # no job folder, no sweep.json, no run


def test_cfg_job_with_a_multirun_points_to_the_plan(srl, tmp_path: Path):
    proc = srl("sweep", "-m", "priors=set1,set2", "--cfg", "job", cwd=tmp_path)
    refused(proc, "plan=true")


def test_a_plan_counts_an_experiments_own_matrix(srl, tmp_path: Path):
    # +experiment=rq1 names its matrix in hydra.sweeper.params (3 learner seeds x 4 sets x 3 rooms x 5 encoder
    # seeds) and runs two jobs at once; seed=0 env=small_square narrow it to 12 jobs
    proc = srl("sweep", "-m", "+experiment=rq1", "seed=0", "env=small_square", "plan=true", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert "srl sweep plan: 12 jobs, nothing run" in proc.stderr and "with 2 job(s) at once" in proc.stderr
