"""A study's output folder: the table files, the recorders' plots and the cache.

```
DIR/.aeroscale-study   marker: aeroscale wrote this folder (only such folders are reused)
DIR/study.csv          the table (see aeroscale.study.table)
DIR/study.parquet      the same table
DIR/study.rrd          plots in a Rerun recording (unless --no-record)
DIR/study.png          plots as a static figure (with --figures)
DIR/.cache/            one JSON file per computed variant (aeroscale.study.cache)
```

Unlike a run's folder, a study folder is not replaced as a whole (its cache must survive):
each file is written to a temporary sibling and renamed into place.
"""

from __future__ import annotations

from functools import partial
from pathlib import Path
from typing import Any

from aeroscale.errors import PluginError, UsageError
from aeroscale.providers import RecorderProvider
from aeroscale.study.plan import StudyPlan
from aeroscale.study.table import StudyTable, atomic_write, write_csv, write_parquet

MARKER = ".aeroscale-study"
CACHE = ".cache"
STEM = "study"


def check_study_folder(folder: Path) -> None:
    """Refuse a path that is neither new, empty, nor an earlier study folder.

    Raises
    ------
    UsageError
    """
    if not folder.name or folder.name in (".", ".."):
        raise UsageError(f"{folder}: name the study folder itself (e.g. -o studies/mass-ratio)")
    if folder.exists() and not folder.is_dir():
        raise UsageError(f"{folder}: exists and is not a folder; choose another -o")
    if folder.is_dir() and any(folder.iterdir()) and not (folder / MARKER).exists():
        raise UsageError(
            f"{folder}: exists and is not an aeroscale study folder, so nothing is written "
            "there (choose another -o, or remove it)"
        )
    for parent in folder.parents:
        if parent.exists() and not parent.is_dir():
            raise UsageError(f"{parent}: is a file, so {folder} cannot be created")


def open_study_folder(folder: Path) -> None:
    """Create the folder and its marker."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
        marker = folder / MARKER
        if not marker.exists():
            marker.write_text("written by aeroscale sweep; the cache in .cache/ may be removed\n")
    except OSError as exc:
        raise UsageError(f"{folder}: cannot create the study folder: {exc.strerror}") from exc


def study_data(name: str, plan: StudyPlan, table: StudyTable) -> dict[str, Any]:
    """The plain data a recorder's ``record_study`` gets (documented in docs/plugins.md)."""
    return {
        "name": name,
        "keys": list(plan.names),
        "units": {k.key: k.unit for k in plan.keys},
        "grid": plan.is_grid,
        "axes": {a.key: list(a.values) for a in plan.axes},
        "outputs": table.output_names(),
        "columns": table.column_data(),
    }


def write_tables(table: StudyTable, folder: Path) -> dict[str, Path]:
    """Write study.csv and study.parquet atomically; return their paths."""
    paths = {"csv": folder / f"{STEM}.csv", "parquet": folder / f"{STEM}.parquet"}
    try:
        write_csv(table, paths["csv"])
        write_parquet(table, paths["parquet"])
    except OSError as exc:
        raise UsageError(f"{folder}: cannot write the study table: {exc.strerror}") from exc
    return paths


def write_plots(
    data: dict[str, Any], folder: Path, recorders: list[RecorderProvider]
) -> dict[str, Path]:
    """Each recorder draws the study into ``DIR/study<suffix>``, atomically."""
    written = {}
    for recorder in recorders:
        path = folder / f"{STEM}{recorder.suffix}"
        try:
            atomic_write(path, partial(recorder.record_study, data))
        except Exception as exc:
            raise PluginError(
                f"recorder '{recorder.kind}' failed to draw the study: "
                f"{type(exc).__name__}: {exc} (run with --no-record to skip the recording)"
            ) from exc
        written[recorder.kind] = path
    return written
