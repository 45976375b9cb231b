"""A progress display for long benchmark runs: a rich bar on a terminal, plain lines
otherwise (CI logs, pipes), so logs stay readable.

    with progress_bar(total=30, description="level 1") as bar:
        for ...:
            bar.update("water_bottle trial 2: delivered")
            bar.advance()
"""

from __future__ import annotations

import sys
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any, Protocol, TextIO


class ProgressHandle(Protocol):
    """What :func:`progress_bar` yields."""

    total: int
    completed: int

    def advance(self, step: int = 1, *, status: str | None = None) -> None:
        """Count ``step`` more done; ``status`` replaces the status text."""

    def update(self, status: str) -> None:
        """Set the status text shown with the next step (no count change)."""


class _SilentProgress:
    def __init__(self, total: int) -> None:
        self.total = total
        self.completed = 0

    def advance(self, step: int = 1, *, status: str | None = None) -> None:
        self.completed += step

    def update(self, status: str) -> None:
        pass


class _PlainProgress:
    """One line per step: ``level 1: 3/30 (10%) water_bottle trial 2: delivered``."""

    def __init__(self, total: int, description: str, stream: TextIO) -> None:
        self.total = total
        self.completed = 0
        self._description = description
        self._stream = stream
        self._status = ""

    def update(self, status: str) -> None:
        self._status = status

    def advance(self, step: int = 1, *, status: str | None = None) -> None:
        self.completed += step
        if status is not None:
            self._status = status
        percent = f" ({100 * self.completed // self.total}%)" if self.total else ""
        suffix = f" {self._status}" if self._status else ""
        self._status = ""
        print(
            f"{self._description}: {self.completed}/{self.total}{percent}{suffix}",
            file=self._stream,
            flush=True,
        )


class _RichProgress:
    def __init__(self, progress: Any, task_id: Any, total: int) -> None:
        self._progress = progress
        self._task_id = task_id
        self.total = total
        self.completed = 0

    def update(self, status: str) -> None:
        self._progress.update(self._task_id, status=status)

    def advance(self, step: int = 1, *, status: str | None = None) -> None:
        self.completed += step
        if status is None:
            self._progress.update(self._task_id, advance=step)
        else:
            self._progress.update(self._task_id, advance=step, status=status)


@contextmanager
def progress_bar(
    total: int, description: str, *, stream: TextIO | None = None, enabled: bool = True
) -> Iterator[ProgressHandle]:
    """Yield a :class:`ProgressHandle` (``advance``, ``update``, ``completed``, ``total``).

    A rich bar (count, elapsed, remaining time, status text) when ``stream`` (default
    stdout) is a terminal; otherwise one plain line per ``advance``, showing the status
    set by ``update`` or ``advance(status=...)`` since the last line. ``enabled=False``
    shows nothing.
    """
    if not enabled:
        yield _SilentProgress(total)
        return
    stream = sys.stdout if stream is None else stream
    isatty = getattr(stream, "isatty", None)
    if not (callable(isatty) and isatty()):
        yield _PlainProgress(total, description, stream)
        return
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    progress = Progress(
        TextColumn("[bold]{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        TimeRemainingColumn(),
        TextColumn("{task.fields[status]}"),
        console=Console(file=stream),
    )
    with progress:
        task_id = progress.add_task(description, total=total, status="")
        yield _RichProgress(progress, task_id, total)
