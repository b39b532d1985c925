"""The one progress-bar helper: a rich bar with a rate column."""

from __future__ import annotations

import sys
import time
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


class PlainProgress:
    """The bar's stand-in when stderr is not a terminal (a log, a pipe): whole plain lines with the rate and the
    time left, one each time ``every`` more steps are completed, one at least every ``SECONDS`` while steps
    complete, and one at the end, never cut to a terminal's width. ``done`` steps were completed before it started
    (a resumed run): the rate and the time left count only the steps since."""

    SECONDS = 60.0  # a long step (an epoch, a slow episode) still shows the job alive in its log this often

    def __init__(self, description: str, total: int, unit: str, every: int, done: int = 0):
        self.description, self.total, self.unit = description, total, unit
        self.every = max(1, every or total // 10)
        self.done, self.completed, self.status, self.start = done, done, "", time.perf_counter()
        self.printed, self.last = done, self.start

    def update(self, task: int, completed: int | None = None, status: str | None = None, **_) -> None:
        if completed is not None:
            self.completed = completed
        if status is not None:
            self.status = status
        due = time.perf_counter() - self.last >= self.SECONDS
        if self.completed // self.every > self.printed // self.every or self.completed >= self.total or due:
            self.line()

    def line(self) -> None:
        if self.printed == self.completed:
            return
        self.printed, self.last = self.completed, time.perf_counter()
        seconds = self.last - self.start
        rate = ""
        if seconds > 0 and self.completed > self.done:
            per_second = (self.completed - self.done) / seconds
            rate = f", {per_second:,.1f} {self.unit}/s"
            if self.completed < self.total:  # the rate so far, on what is left
                rate += f", eta {(self.total - self.completed) / per_second:.0f} s"
        print(f"{self.description}: {self.completed}/{self.total} {self.unit} ({seconds:.0f} s{rate}) {self.status}"
              .rstrip(), file=sys.stderr, flush=True)


@contextmanager
def progress_bar(description: str, total: int, unit: str = "it", plain_every: int = 0,
                 done: int = 0) -> Iterator[Progress]:
    """Yields a started rich Progress with one task (id 0) of ``total`` steps, ``done`` of them completed before
    (a resumed run; its rate counts the steps since), shown on stderr; where stderr is not a terminal, a
    PlainProgress printing a line every ``plain_every`` steps (0: every tenth)."""
    if not Console(stderr=True).is_terminal:
        plain = PlainProgress(description, total, unit, plain_every, done)
        yield plain  # type: ignore[misc]
        return
    bar = Progress(TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(),
                   TaskProgressColumn(), _RateColumn(unit), TimeElapsedColumn(), TextColumn("eta"),
                   TimeRemainingColumn(), TextColumn("{task.fields[status]}"),
                   console=Console(stderr=True), transient=False)
    with bar:
        bar.add_task(description, total=total, completed=done, status="")
        try:
            yield bar
        except BaseException:
            bar.live.transient = True  # on failure the bar clears, leaving the error message alone
            raise


def stderr_console() -> Console:
    """The console for a stage's messages: stderr, lines never wrapped (logs and pipes read them whole)."""
    return Console(stderr=True, soft_wrap=True)
