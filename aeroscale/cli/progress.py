"""Progress of a long ``aeroscale run`` on stderr (rich), for a person at a terminal.

Shown when stderr is a terminal and the results are not going to stdout as JSON, for a run
that takes more than :data:`SHOW_AFTER` seconds: at once when the case's estimate
(:func:`aeroscale.resources.case_seconds`) says so, otherwise as soon as the run has actually
taken that long (a timer), since the estimate cannot know every provider's cost (a ``dlm`` grid
of 2 000 frequencies, a p-k sweep of 100 000 speeds). The engine only calls a callback; the
drawing is here.
"""

from __future__ import annotations

import contextlib
import sys
import threading
from collections.abc import Iterator
from typing import Any

#: A run expected to take, or taking, longer than this (s) shows its progress.
SHOW_AFTER = 2.0


class _Display:
    """A rich progress bar started on demand (from the timer thread or the first call)."""

    def __init__(self) -> None:
        self.lock = threading.Lock()
        self.bar: Any = None
        self.task: Any = None
        self.state: tuple[str, int, int | None] = ("starting", 0, None)
        self.closed = False

    def start(self) -> None:
        with self.lock:
            if self.bar is not None or self.closed:
                return
            from rich.console import Console
            from rich.progress import (
                BarColumn,
                MofNCompleteColumn,
                Progress,
                SpinnerColumn,
                TextColumn,
                TimeElapsedColumn,
            )

            self.bar = Progress(
                SpinnerColumn(),
                TextColumn("{task.description}"),
                BarColumn(),
                MofNCompleteColumn(),
                TimeElapsedColumn(),
                console=Console(stderr=True),
                transient=True,
            )
            stage, done, total = self.state
            self.task = self.bar.add_task(stage, completed=done, total=total)
            self.bar.start()

    def update(self, stage: str, done: int, total: int) -> None:
        with self.lock:
            self.state = (stage, done, total)
            if self.bar is not None:
                self.bar.update(self.task, description=stage, completed=done, total=total)

    def stop(self) -> None:
        with self.lock:
            self.closed = True
            if self.bar is not None:
                self.bar.stop()


@contextlib.contextmanager
def run_progress(case: Any, enabled: bool) -> Iterator[Any]:
    """Yield ``progress(stage, done, total)`` for :func:`aeroscale.engine.run`, or ``None``."""
    if not enabled or not sys.stderr.isatty():
        yield None
        return
    from aeroscale.resources import case_seconds

    display = _Display()
    timer = threading.Timer(SHOW_AFTER, display.start)
    timer.daemon = True
    if case_seconds(case) > SHOW_AFTER:
        display.start()
    else:
        timer.start()
    try:
        yield display.update
    finally:
        timer.cancel()
        display.stop()
