"""Progress of a long ``aeroscale run`` on stderr (rich), for a person at a terminal.

Shown only when the run is expected to take more than :data:`SHOW_AFTER` seconds (estimated
from the case by :func:`aeroscale.resources.case_seconds`), stderr is a terminal, and the
results are not going to stdout as JSON. The engine only calls a callback; drawing is here.
"""

from __future__ import annotations

import contextlib
import sys
from collections.abc import Iterator
from typing import Any

#: A run expected to take longer than this (s) shows its progress.
SHOW_AFTER = 2.0


@contextlib.contextmanager
def run_progress(case: Any, enabled: bool) -> Iterator[Any]:
    """Yield ``progress(stage, done, total)`` for :func:`aeroscale.engine.run`, or ``None``."""
    from aeroscale.resources import case_seconds

    if not enabled or not sys.stderr.isatty() or case_seconds(case) <= SHOW_AFTER:
        yield None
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

    console = Console(stderr=True)
    with Progress(
        SpinnerColumn(),
        TextColumn("{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        console=console,
        transient=True,
    ) as bar:
        task = bar.add_task("starting", total=None)

        def progress(stage: str, done: int, total: int) -> None:
            bar.update(task, description=stage, completed=done, total=total)

        yield progress
