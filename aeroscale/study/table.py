"""The study table: one row per variant, in variant order, and its CSV and Parquet files.

Columns: the varied dotted keys (numbers in each key's documented unit), the open-loop
outputs (always), the closed-loop and simulation outputs that any row has (in the order they
first appear), then ``notes``, ``status`` and ``error``. An output a row does not have (not
found, or the variant failed) is empty in the CSV and null in Parquet and JSON.

Files are written to a temporary sibling and renamed into place, so a reader never sees a
half-written table. pyarrow (installed with rerun-sdk) is imported only to write Parquet.
"""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from aeroscale.output_folder import write_atomically
from aeroscale.study.evaluate import OPEN_LOOP_COLUMNS, Outcome

#: The last columns, text.
TEXT_COLUMNS = ("notes", "status", "error")


@dataclass(frozen=True)
class Row:
    """One variant: its index, its varied values and what it produced."""

    index: int
    values: tuple[float, ...]
    outcome: Outcome


@dataclass(frozen=True)
class StudyTable:
    """The finished rows of a study.

    Attributes
    ----------
    keys : tuple of str
        The varied dotted keys.
    rows : tuple of Row
        In variant order (a row per finished variant).
    total : int
        Number of variants of the study (more than ``len(rows)`` after an interrupt).
    """

    keys: tuple[str, ...]
    rows: tuple[Row, ...]
    total: int

    @classmethod
    def of(cls, keys: Sequence[str], rows: dict[int, Row], total: int) -> StudyTable:
        return cls(tuple(keys), tuple(rows[i] for i in sorted(rows)), total)

    def output_names(self) -> list[str]:
        names = list(OPEN_LOOP_COLUMNS)
        seen = set(names)
        for row in self.rows:
            for name in row.outcome.outputs:
                if name not in seen:
                    seen.add(name)
                    names.append(name)
        return names

    def columns(self) -> list[str]:
        return [*self.keys, *self.output_names(), *TEXT_COLUMNS]

    def records(self) -> list[dict[str, Any]]:
        """One dict per row, every column present (``None`` for an empty cell)."""
        outputs = self.output_names()
        out = []
        for row in self.rows:
            record: dict[str, Any] = dict(zip(self.keys, row.values, strict=True))
            for name in outputs:
                record[name] = _finite(row.outcome.outputs.get(name))
            record["notes"] = "; ".join(row.outcome.notes) or None
            record["status"] = row.outcome.status
            record["error"] = row.outcome.error
            out.append(record)
        return out

    def column_data(self) -> dict[str, list[Any]]:
        """Column name → values, in row order (what recorders draw from)."""
        records = self.records()
        return {name: [r[name] for r in records] for name in self.columns()}

    def exit_code(self) -> int:
        """0 when any variant succeeded (or there were none); otherwise 2 when every variant is
        an invalid case (the study itself is wrong), else 1 (the analyses failed)."""
        from aeroscale.errors import EXIT_ANALYSIS, EXIT_INVALID_CASE, EXIT_OK
        from aeroscale.study.evaluate import INVALID, OK

        if not self.rows or any(row.outcome.status == OK for row in self.rows):
            return EXIT_OK
        if all(row.outcome.status == INVALID for row in self.rows):
            return EXIT_INVALID_CASE
        return EXIT_ANALYSIS

    def failures(self) -> list[Row]:
        from aeroscale.study.evaluate import OK

        return [row for row in self.rows if row.outcome.status != OK]

    def counts(self) -> dict[str, int]:
        counts: dict[str, int] = {}
        for row in self.rows:
            counts[row.outcome.status] = counts.get(row.outcome.status, 0) + 1
        return counts


def _finite(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def write_csv(table: StudyTable, path: Path) -> None:
    """``study.csv``: a header row of column names, then one line per row."""
    columns = table.columns()

    def write(temporary: Path) -> None:
        with temporary.open("w", newline="") as stream:
            # "\n", not the csv module's "\r\n" default: the line ending of every other text
            # file aeroscale writes, and what Unix tools (wc, diff, awk) expect.
            writer = csv.DictWriter(stream, fieldnames=columns, lineterminator="\n")
            writer.writeheader()
            for record in table.records():
                writer.writerow({k: _cell(v) for k, v in record.items()})

    write_atomically(path, write)


def _cell(value: Any) -> Any:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    return value


def write_parquet(table: StudyTable, path: Path, about: dict[str, Any] | None = None) -> None:
    """``study.parquet``: the same columns; numbers as float64, flags as bool, text as str;
    ``about`` (the base case's ``case`` name and the varied keys' ``units``) is kept as JSON
    in the file's metadata under ``aeroscale`` (docs/studies.md)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    data = table.column_data()
    arrays = {}
    for name, values in data.items():
        if name in TEXT_COLUMNS:
            arrays[name] = pa.array(values, type=pa.string())
        elif (
            values
            and all(v is None or isinstance(v, bool) for v in values)
            and any(isinstance(v, bool) for v in values)
        ):
            arrays[name] = pa.array(values, type=pa.bool_())
        else:
            arrays[name] = pa.array(
                [None if v is None else float(v) for v in values], type=pa.float64()
            )
    arrow = pa.table(arrays) if arrays else pa.table({})
    if about:
        arrow = arrow.replace_schema_metadata({b"aeroscale": json.dumps(about).encode()})
    write_atomically(path, lambda temporary: pq.write_table(arrow, temporary))
