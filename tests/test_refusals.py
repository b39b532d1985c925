"""Every bad input the README promises to refuse (tests/try_refusals.py's cases), each given to `srl` in a
folder of its own: exit code 2, one line naming the problem and the fix, no traceback, nothing written."""

from __future__ import annotations

import multiprocessing
from pathlib import Path

import pytest
from try_refusals import CASES, KILLED, make_killed_runs, run_case, warm_srl

from srlcli.errors import TrackerError
from srlcli.schema import LoggerConfig
from srlcli.tracking import check_tracker

WORKSPACE = pytest.mark.xdist_group("refusals_killed_train_srl")  # the cases on the killed runs: one worker


def marks(case) -> list:
    """Slow: the cases on the killed runs (a dataset and two train-srl runs to make first) and those on a file
    system of their own (the installed `srl` in a mount namespace, not a warm fork)."""
    return [*([WORKSPACE] if case.workspace else []), *([pytest.mark.slow] if case.workspace or case.mount else [])]


class WarmSrl:
    """`srl args` forked from the suite's warm server (as the ``srl`` fixture runs it), to be killed."""

    def __init__(self, args: list[str], cwd: Path):
        self.proc = multiprocessing.get_context("forkserver").Process(target=warm_srl, args=(args, str(cwd)))
        self.proc.start()

    def alive(self) -> bool:
        return self.proc.is_alive()

    def kill(self) -> None:
        self.proc.kill()
        self.proc.join()


@pytest.fixture(scope="module")
def killed_runs(tmp_path_factory, srl) -> Path:
    """A dataset and two train-srl runs killed after their first epoch (one fresh, one overwriting)."""
    return make_killed_runs(tmp_path_factory.mktemp("killed"), lambda args, cwd: srl(*args, cwd=cwd), WarmSrl)


@pytest.mark.parametrize("case", [pytest.param(c, id=c.name, marks=marks(c)) for c in CASES])
def test_bad_input_is_refused_in_one_line_with_exit_2_and_nothing_written(srl, request, case):
    workspaces = {KILLED: request.getfixturevalue("killed_runs")} if case.workspace == KILLED else {}
    outcome = run_case(case, lambda args, cwd: srl(*args, cwd=cwd), workspaces)
    assert outcome.ok, f"{case.name}: {'; '.join(outcome.problems)}\n{outcome.stderr}"


def test_the_cases_cover_every_input_the_readme_names():
    # the list the README's promise stands on: a case dropped from it must fail here, not pass silently
    names = {c.name for c in CASES}
    assert {"misspelt_key", "critic_loss_blows_up", "target_in_wall_collect", "target_in_wall_train_rl",
            "inf_prior_weight", "inf_learning_rate", "inf_reward_shaping", "optuna_objective_against_direction",
            "bogus_objective_single_run", "empty_out_root", "read_only_out_root", "full_disk",
            "mlflow_store_read_only", "evaluate_killed_train_srl", "plot_killed_train_srl"} <= names
    assert {c.name for c in CASES if c.mount} >= {"read_only_out_root", "full_disk", "mlflow_store_read_only"}


def test_a_tracker_folder_that_cannot_be_made_is_refused_and_a_writable_store_checked_without_a_trace(tmp_path):
    blocker = tmp_path / "a_file"
    blocker.write_text("not a folder")
    with pytest.raises(TrackerError, match=r"logger=tensorboard cannot write to .*a_file is a file, not a folder"):
        check_tracker(LoggerConfig(kind="tensorboard", save_dir=str(blocker / "tensorboard")))
    with pytest.raises(TrackerError, match=r"cannot write its tracking store sqlite:///.*a_file is a file"):
        check_tracker(LoggerConfig(kind="mlflow", tracking_uri=f"sqlite:///{blocker}/mlflow.db", experiment="srl"))
    before = sorted(tmp_path.rglob("*"))
    check_tracker(LoggerConfig(kind="mlflow", tracking_uri=f"sqlite:///{tmp_path}/mlruns/mlflow.db",
                               experiment="srl"))
    check_tracker(LoggerConfig(kind="tensorboard", save_dir=str(tmp_path / "tensorboard")))
    assert sorted(tmp_path.rglob("*")) == before  # the folders are not made, the test file not left
