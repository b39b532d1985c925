"""What a stage gives back: every stage's one entry point is ``run(cfg) -> StageResult``.

A stage raises SrlError for bad input (library code raises); ``srlcli.stages.run_stage`` and the CLI turn
that into ``StageResult.failure``, so the sweep, calibrate and the CLI's exit code read failures from the
result, never from a module's global state.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from srlcli.errors import SrlError


@dataclass(frozen=True)
class StageResult:
    """One stage's outcome: the run folder (or file) it made or read, what it measured, the files it wrote
    beyond the run (figures, pages), the value an optimising sweeper reads, and the failure, if any."""

    stage: str
    run: Path | None = None
    metrics: dict[str, Any] = field(default_factory=dict)
    files: tuple[Path, ...] = ()
    value: float | None = None
    failure: SrlError | None = None

    @property
    def ok(self) -> bool:
        return self.failure is None

    def failed(self, exc: SrlError) -> StageResult:
        """This result with ``exc`` as its failure."""
        return StageResult(self.stage, self.run, self.metrics, self.files, self.value, exc)
