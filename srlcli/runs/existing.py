"""What to do with what a run's folder already holds: make the run, find it done, continue it, or refuse.

The one decision collect, train-srl and train-rl share: a folder holding the same config finished is done,
unfinished is continued with resume=true; holding another config it is refused unless overwrite=true.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum
from pathlib import Path
from typing import Any

from srlcli.errors import ArtefactError
from srlcli.runs.identity import config_diff


class Decision(Enum):
    fresh = "fresh"  # nothing there, or overwrite=true: make the run from the start
    done = "done"  # the same run, finished: nothing to do
    resume = "resume"  # the same run, unfinished, and resume=true: continue it


@dataclass(frozen=True)
class Found:
    """What a run's folder holds: the identity it was made with, whether it finished and how far it got."""

    identity: dict[str, Any]
    finished: bool
    progress: str = ""  # of an unfinished run: "epoch 3 of 20", "episode 50/250"


def decide(what: str, where: Path, found: Found | None, identity: dict[str, Any], overwrite: bool,
           resume: bool = False, rename: str = "run=<other name>") -> Decision:
    """The decision for a run of ``identity`` at ``where``; raises ArtefactError, before anything is written,
    when the folder holds another config, or an unfinished run without resume=true. ``rename``: the key that
    names the run elsewhere (``name=<other>`` for a dataset)."""
    if found is None or overwrite:
        return Decision.fresh
    state = "a finished" if found.finished else "an unfinished"
    if found.identity != identity:
        resume_note = "; resume needs the same config" if not found.finished and resume else ""
        raise ArtefactError(f"{where} holds {state} {what} with a different config "
                            f"({config_diff(found.identity, identity)}){resume_note}; pass overwrite=true to replace "
                            f"it, or {rename} to keep both")
    if found.finished:
        return Decision.done
    if not resume:
        raise ArtefactError(f"{where} holds an unfinished {what} ({found.progress}); pass resume=true to continue "
                            "it, or overwrite=true to start over")
    return Decision.resume
