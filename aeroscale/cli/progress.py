"""Progress on stderr (rich), for a person at a terminal: a long ``aeroscale run``, and
``aeroscale sweep``'s count of variants (:class:`StudyProgress`).

A run's progress is shown when stderr is a terminal and the results are not going to stdout as
JSON, for a run that takes more than :data:`SHOW_AFTER` seconds: at once when the case's
estimate (:func:`aeroscale.resources.case_seconds`) says so, otherwise as soon as the run has
actually taken that long (a timer), since the estimate cannot know every provider's cost (a
``dlm`` grid of 2 000 frequencies, a p-k sweep of 100 000 speeds). The engine only calls a
callback; the drawing is here.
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


class StudyProgress:
    """The progress bar of ``aeroscale sweep`` on stderr: count, rate and time left.

    Called with each finished row (``progress(row, cached)``). Refreshed by hand
    (``auto_refresh=False``) at most ten times a second: no refresh thread, so worker processes
    can be forked safely while it is shown (unlike a run's bar above, which may start from a
    timer thread).
    """

    def __init__(self, total: int, enabled: bool):
        import time

        from rich.console import Console
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            TextColumn,
            TimeRemainingColumn,
        )

        self._clock = time.perf_counter
        self._progress = Progress(
            TextColumn("sweep"),
            BarColumn(),
            MofNCompleteColumn(),
            TextColumn("{task.fields[rate]}"),
            TextColumn("ETA"),
            TimeRemainingColumn(),
            console=Console(stderr=True),
            auto_refresh=False,
            disable=not enabled,
        )
        self._task = self._progress.add_task("sweep", total=total, rate="")
        self._started = self._clock()
        self._shown = 0.0
        self._done = 0
        self._stopped = False
        self._progress.start()

    def __call__(self, row: Any, cached: bool) -> None:
        self._done += 1
        now = self._clock()
        rate = self._done / max(now - self._started, 1e-9)
        self._progress.update(self._task, advance=1, rate=f"{rate:.1f} variants/s")
        if now - self._shown > 0.1:
            self._shown = now
            self._progress.refresh()

    def stop(self) -> None:
        """Draw the last state and stop (once; later calls do nothing)."""
        if self._stopped:
            return
        self._stopped = True
        self._progress.refresh()
        self._progress.stop()


@contextlib.contextmanager
def study_progress(total: int, enabled: bool) -> Iterator[StudyProgress]:
    """A :class:`StudyProgress` of ``total`` variants, stopped on leaving the block."""
    bar = StudyProgress(total, enabled)
    try:
        yield bar
    finally:
        bar.stop()
