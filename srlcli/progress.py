"""The one progress-bar helper: a rich bar with a rate column."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

from rich.console import Console
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TaskProgressColumn,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)


class _RateColumn(TextColumn):
    def __init__(self, unit: str):
        super().__init__("")
        self.unit = unit

    def render(self, task):  # noqa: D102
        speed = task.finished_speed or task.speed
        return f"{speed:,.0f} {self.unit}/s" if speed else f"- {self.unit}/s"


@contextmanager
def progress_bar(description: str, total: int, unit: str = "it") -> Iterator[Progress]:
    """Yields a started rich Progress with one task (id 0) of ``total`` steps, shown on stderr."""
    bar = Progress(TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(),
                   TaskProgressColumn(), _RateColumn(unit), TimeElapsedColumn(), TextColumn("eta"),
                   TimeRemainingColumn(), TextColumn("{task.fields[status]}"),
                   console=Console(stderr=True), transient=False)
    with bar:
        bar.add_task(description, total=total, status="")
        try:
            yield bar
        except BaseException:
            bar.live.transient = True  # on failure the bar clears, leaving the error message alone
            raise


def stderr_console() -> Console:
    """The console for a stage's messages: stderr, lines never wrapped (logs and pipes read them whole)."""
    return Console(stderr=True, soft_wrap=True)
