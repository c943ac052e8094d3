"""Progress of a sweep: a rich progress bar over runs (done, failed, running, ETA)."""

from __future__ import annotations

from rich.console import Console
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TaskID,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)


class SweepProgress:
    """Receives the driver's events; this base class shows nothing (``--quiet``)."""

    def start(self, name: str, total: int, skipped: int) -> None:
        """``total`` runs to do now; ``skipped`` already finished earlier."""

    def update(self, done: int, failed: int, running: int) -> None:
        """Counts so far: finished (ok or failed), failed, and in flight."""

    def stop(self) -> None:
        """The sweep ended (or was interrupted)."""


class RichSweepProgress(SweepProgress):
    """A progress bar on stderr: ``name ━━━━ 12/40 · 1 failed · 2 running · 0:00:31 · 0:01:10``."""

    def __init__(self, console: Console | None = None) -> None:
        self.console = console or Console(stderr=True)
        self._bar: Progress | None = None
        self._task: TaskID | None = None

    def start(self, name: str, total: int, skipped: int) -> None:
        columns = (
            TextColumn("[bold]{task.description}"),
            BarColumn(),
            MofNCompleteColumn(),
            TextColumn("[red]{task.fields[failed]} failed"),
            TextColumn("{task.fields[running]} running"),
            TimeElapsedColumn(),
            TextColumn("ETA"),
            TimeRemainingColumn(),
        )
        if skipped:
            self.console.print(f"{skipped} run(s) already finished, skipped")
        # twice a second (rich's default is 10): the driver shares the cores with the workers
        self._bar = Progress(*columns, console=self.console, transient=False, refresh_per_second=2)
        self._bar.start()
        self._task = self._bar.add_task(name, total=total, failed=0, running=0)

    def update(self, done: int, failed: int, running: int) -> None:
        if self._bar is not None and self._task is not None:
            self._bar.update(self._task, completed=done, failed=failed, running=running)

    def stop(self) -> None:
        if self._bar is not None:
            self._bar.stop()
            self._bar = None
