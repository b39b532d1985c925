"""The pipeline's stages by name, each one typed entry point: a composed config in, a StageResult out.

The sweep, calibrate, pages and the end of a multirun run stages through ``run_stage``, so a reader follows
each call to the stage's ``run``. A stage's module is imported where it is called (stages load torch or
pybullet, and a command needs only its own), and no stage imports another stage.
"""

from __future__ import annotations

from collections.abc import Callable

from omegaconf import DictConfig

from srlcli.errors import SrlError
from srlcli.outcome import StageResult


def collect(cfg: DictConfig) -> StageResult:
    from srlcli import collect as stage

    return stage.run(cfg)


def train_srl(cfg: DictConfig) -> StageResult:
    from srlcli import train_srl as stage

    return stage.run(cfg)


def train_rl(cfg: DictConfig) -> StageResult:
    from srlcli import train_rl as stage

    return stage.run(cfg)


def evaluate(cfg: DictConfig) -> StageResult:
    from srlcli import evaluate as stage

    return stage.run(cfg)


def plot(cfg: DictConfig) -> StageResult:
    from srlcli import plot as stage

    return stage.run(cfg)


def compare(cfg: DictConfig) -> StageResult:
    from srlcli import compare as stage

    return stage.run(cfg)


def report(cfg: DictConfig) -> StageResult:
    from srlcli import report as stage

    return stage.run(cfg)


def archive(cfg: DictConfig) -> StageResult:
    from srlcli import archive as stage

    return stage.run(cfg)


STAGES: dict[str, Callable[[DictConfig], StageResult]] = {
    "collect": collect, "train_srl": train_srl, "train_rl": train_rl, "evaluate": evaluate, "plot": plot,
    "compare": compare, "report": report, "archive": archive}


def run_stage(name: str, cfg: DictConfig) -> StageResult:
    """Runs stage ``name`` on ``cfg``; bad input (SrlError) comes back as the result's failure. Anything else
    (a bug) and Ctrl-C propagate."""
    try:
        return STAGES[name](cfg)
    except SrlError as exc:
        return StageResult(name, failure=exc)
