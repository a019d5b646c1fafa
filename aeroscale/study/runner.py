"""Run a planned study: load each variant, reuse cached rows, evaluate the rest.

Variants are loaded (validated and resolved) here, in the calling process: loading is about a
millisecond (docs/performance.md), and a resolved variant is what the cache key hashes. A
variant that is not a valid case becomes an ``invalid`` row at once. The rest are evaluated
by the executor; each result is cached as it arrives, and :attr:`StudyRun.rows` holds every
finished row, so an interrupted study keeps them (the caller writes the table).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

from aeroscale.errors import CaseError
from aeroscale.study.cache import ResultCache, variant_hash
from aeroscale.study.evaluate import error_outcome
from aeroscale.study.executors import Executor, Task
from aeroscale.study.plan import StudyPlan
from aeroscale.study.table import Row, StudyTable
from aeroscale.study.variant import VariantLoader

#: Called after each finished row with (row, from_cache).
OnRow = Callable[[Row, bool], None]


@dataclass
class StudyRun:
    """One run of a study.

    Attributes
    ----------
    plan : StudyPlan
    loader : VariantLoader
    cache : ResultCache or None
    rows : dict
        Variant index → finished row.
    evaluated : int
        Variants the engine was run for.
    from_cache : int
        Rows taken from the cache.
    """

    plan: StudyPlan
    loader: VariantLoader
    cache: ResultCache | None = None
    rows: dict[int, Row] = field(default_factory=dict)
    evaluated: int = 0
    from_cache: int = 0

    def table(self) -> StudyTable:
        return StudyTable.of(self.plan.names, self.rows, len(self.plan.points))

    def run(self, executor: Executor, on_row: OnRow | None = None) -> StudyTable:
        """Evaluate every variant not finished yet; return the whole table."""
        notify = on_row or (lambda row, cached: None)
        tasks: list[Task] = []
        hashes: dict[int, str] = {}
        #: Variant hash → the other indices that resolve to the same case (e.g. "35 in" and
        #: "0.889 m"): evaluated once.
        same: dict[str, list[int]] = {}
        origins = {axis.key: axis.origin for axis in self.plan.axes}
        for index, point in enumerate(self.plan.points):
            if index in self.rows:
                continue
            try:
                case = self.loader.load(self.plan.values(point), origins)
            except CaseError as error:
                self._finish(Row(index, point, error_outcome(error)), notify, cached=False)
                continue
            key = variant_hash(case)
            cached = self.cache.get(key) if self.cache is not None else None
            if cached is not None:
                self.from_cache += 1
                self._finish(Row(index, point, cached), notify, cached=True)
            elif key in same:
                same[key].append(index)
            else:
                same[key] = []
                hashes[index] = key
                tasks.append((index, case))
        try:
            for index, outcome in executor.run(tasks):
                self.evaluated += 1
                key = hashes[index]
                if self.cache is not None:
                    self.cache.put(key, outcome)
                for twin in (index, *same[key]):
                    self._finish(Row(twin, self.plan.points[twin], outcome), notify, cached=False)
        finally:
            executor.close()
        return self.table()

    def _finish(self, row: Row, notify: OnRow, cached: bool) -> None:
        self.rows[row.index] = row
        notify(row, cached)
