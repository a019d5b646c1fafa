"""``aeroscale similarity``: a full-scale case and its model (or a series) as similarity
solutions; a terminal table, ``similarity.md``, ``similarity.json`` and a Rerun recording."""

from __future__ import annotations

import json
import math
import sys
from contextlib import AbstractContextManager, nullcontext
from pathlib import Path
from typing import Any

from aeroscale.errors import UsageError


def _progress(message: str) -> None:
    print(f"aeroscale: {message}", file=sys.stderr)


def similarity_command(
    full: Path,
    model: Path | None,
    *,
    json_only: bool,
    output: Path | None,
    rtol: float | None,
    attribution: bool,
    record: bool,
    series: bool,
    length: str | None,
    preset: str | None,
) -> None:
    from aeroscale.scaling.similarity import HELD_RTOL

    tolerance = HELD_RTOL if rtol is None else rtol
    if not (math.isfinite(tolerance) and tolerance > 0.0):
        raise UsageError(f"--rtol {rtol}: give a positive relative tolerance (e.g. 1e-6)")
    progress = (lambda _: None) if json_only else _progress
    if series:
        if model is not None:
            raise UsageError(
                f"{model}: --series scales FULL itself; give no MODEL (or leave out --series)"
            )
        if length is None:
            raise UsageError("--series needs --length, e.g. --length 1,1:2,1:4,1:6,1:10")
        from aeroscale.scaling.solutions import parse_lengths, run_series

        lengths = [item.strip() for item in length.split(",")]
        parse_lengths(lengths)  # before anything runs
        folder = output if output is not None else Path("runs") / f"similarity-{full.stem}-series"
        with _lock(folder, json_only):  # refused before the runs, and held until written
            result: Any = run_series(full, lengths, preset or "mach", progress=progress)
            _finish(folder, result, json_only, record and not series, series)
        return
    else:
        if model is None:
            raise UsageError("give FULL and MODEL case files (or --series with --length)")
        if length is not None or preset is not None:
            raise UsageError("--length and --preset go with --series")
        from aeroscale.scaling.solutions import compare_files

        folder = (
            output if output is not None else Path("runs") / f"similarity-{full.stem}-{model.stem}"
        )
        with _lock(folder, json_only):  # refused before the runs, and held until written
            result = compare_files(
                full, model, rtol=tolerance, attribution=attribution, progress=progress
            )
            _finish(folder, result, json_only, record, series)


def _lock(folder: Path, json_only: bool) -> AbstractContextManager[None]:
    """The output folder's lock (:mod:`aeroscale.folder`); ``--json`` writes no folder."""
    from aeroscale.folder import output_lock

    return nullcontext() if json_only else output_lock(folder)


def _finish(folder: Path, result: Any, json_only: bool, record: bool, series: bool) -> None:
    document = result.to_json()
    if json_only:
        print(json.dumps(document, indent=2))
        return
    written = _write(folder, result, document, record)
    _print_tables(result, series)
    print("written: " + ", ".join(str(p) for p in written.values()))


def _write(folder: Path, result: Any, document: Any, record: bool) -> dict[str, Path]:
    from aeroscale.output import write_folder
    from aeroscale.scaling.report import markdown, series_markdown
    from aeroscale.scaling.series import Series

    text = series_markdown(result) if isinstance(result, Series) else markdown(result)
    writers: dict[str, Any] = {
        "report": ("similarity.md", lambda p: p.write_text(text, encoding="utf-8")),
        "results": (
            "similarity.json",
            lambda p: p.write_text(json.dumps(document, indent=2) + "\n", encoding="utf-8"),
        ),
    }
    if record:
        recorder = _rerun_recorder()
        if recorder is not None:
            writers["rerun"] = (f"{folder.name}.rrd", _recording(recorder, result))
    return write_folder(folder, writers)


def _rerun_recorder() -> Any:
    from aeroscale.errors import AeroscaleError
    from aeroscale.plugins import default_registry

    try:
        provider = default_registry().get("recorder", "rerun").provider
    except (KeyError, AeroscaleError):
        return None
    from aeroscale.output import recorder_call

    with recorder_call(provider):
        recorder = provider()
    return recorder if hasattr(recorder, "record_similarity") else None


def _recording(recorder: Any, sim: Any) -> Any:
    from aeroscale.output import recorder_call
    from aeroscale.scaling.report import group_rows, markdown, table

    documents = {
        "Ledger": table(
            ["group", "expression", "full scale", "model", "ratio", "status"],
            group_rows(sim.groups),
        ),
        "Report": markdown(sim),
    }

    def write(path: Path) -> None:
        with recorder_call(recorder):
            recorder.record_similarity(
                f"similarity: {sim.model} vs {sim.full}", sim.histories, documents, path
            )

    return write


def _print_tables(result: Any, series: bool) -> None:
    from rich.console import Console
    from rich.table import Table

    from aeroscale.scaling.report import headline, number

    console = Console(file=sys.stdout, highlight=False, soft_wrap=False)
    if series:
        table = Table(title=f"series of {result.full} ({result.preset}): log-log slopes vs n_b")
        for column in ("output", "fitted", "predicted", ""):
            table.add_column(column)
        for row in result.slopes:
            if row.dimensional:
                table.add_row(
                    row.name,
                    number(row.fitted, ".4f"),
                    number(row.predicted, ".4f"),
                    "departs" if row.departs else "",
                )
        console.print(table)
        for requirement in result.requirements:
            console.print(f"refined requirement: {requirement.text}")
        return
    table = Table(title=f"{result.model} against {result.full} (held: relative {result.rtol:g})")
    for column in ("output", "full scale", "model at full scale", "rel. error", ""):
        table.add_column(column)
    for row in result.outputs:
        table.add_row(
            row.name,
            number(row.full),
            number(row.model_at_full_scale),
            number(row.relative_error, ".2e"),
            "held" if row.held else "NOT HELD",
        )
    console.print(table)
    kept = sum(g.status == "kept" for g in result.groups)
    groups = Table(title=f"similarity ledger: {kept} groups kept (all in similarity.md), and")
    for column in ("group", "full scale", "model", "ratio", "status"):
        groups.add_column(column)
    for g in result.groups:
        if g.status != "kept":
            groups.add_row(g.name, number(g.full), number(g.model), number(g.ratio), g.status)
    console.print(groups)
    for line in headline(result):
        console.print(line.replace("`", ""))
