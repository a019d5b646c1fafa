"""Shared timing helper for the benchmark scripts: repeat, report the median."""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable


def median_seconds(
    work: Callable[[], object],
    repeats: int = 7,
    warmup: int = 1,
    clock: Callable[[], float] = time.perf_counter,
) -> float:
    """Median time of ``work()`` over ``repeats`` runs after ``warmup`` runs: wall time, or
    with ``clock=time.process_time`` the CPU time (on a shared machine the wall time counts
    the waiting for a core too; the CPU time much less so)."""
    for _ in range(warmup):
        work()
    samples = []
    for _ in range(repeats):
        start = clock()
        work()
        samples.append(clock() - start)
    return statistics.median(samples)


def report(label: str, seconds: float, target: float | None = None) -> None:
    verdict = "" if target is None else ("  ok" if seconds <= target else "  OVER TARGET")
    goal = "" if target is None else f"  (target ≤ {target * 1e3:.0f} ms)"
    print(f"{label:58s} {seconds * 1e3:9.2f} ms{goal}{verdict}")
