"""Read an output folder for a report: validate at the edge, hand plain data to the renderer.

A run folder (``aeroscale run``) holds ``results.json``, ``case.resolved.toml`` and (unless the
run was made with ``--no-record``) ``arrays.parquet``: the tables come from ``results.json``,
the figures from the arrays (:func:`aeroscale.arrays.read_arrays`, checked as untrusted
input; nothing is recomputed). A folder without the arrays file (an older aeroscale, or
``--no-record``) is **recomputed** from the resolved case (a self-contained case file) and
the page says so; a recomputed flutter speed that differs from the document's is reported.

A study folder holds ``study.csv``; a similarity folder ``similarity.json``.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from aeroscale.errors import AeroscaleError, UsageError
from aeroscale.results import Results

RESULTS, RESOLVED, ARRAYS = "results.json", "case.resolved.toml", "arrays.parquet"
STUDY_CSV, SIMILARITY_JSON = "study.csv", "similarity.json"
#: The sections of a results document a report shows, with what their absence means.
SECTIONS = {
    "open_loop": "no open-loop results",
    "closed_loop": "no closed loop (the case has no [controller] and [actuator])",
    "simulations": "no simulations (the case has no [[simulation]])",
    "scales": "no reference scales (dimensional values cannot be shown)",
}


@dataclass
class RunInput:
    """What a run report is made from.

    Attributes
    ----------
    folder : Path or None
    document : dict
        The results document (docs/architecture.md §5).
    resolved_text : str or None
        The resolved case file.
    results : Results or None
        The run's data in memory (figures); ``None`` when the resolved case could not be run.
    missing : list of str
        What the report cannot show, and why (shown at the top of the page).
    command : str or None
        The command that produced the run, when known.
    fits : dict or None
        Roger and minimum-state side by side for the case
        (:meth:`aeroscale.analysis.fits.FitComparison.to_json`), when computed.
    """

    folder: Path | None
    document: dict[str, Any]
    resolved_text: str | None
    results: Results | None
    missing: list[str] = field(default_factory=list)
    command: str | None = None
    fits: dict[str, Any] | None = None


def folder_kind(folder: Path) -> str:
    """``"run"``, ``"study"`` or ``"similarity"``.

    Raises
    ------
    UsageError
        If ``folder`` is not a folder, or holds none of the files a report reads.
    """
    if not folder.exists():
        raise UsageError(f"{folder}: no such folder (give an aeroscale output folder)")
    if not folder.is_dir():
        raise UsageError(
            f"{folder}: is a file; give the output folder that holds it (e.g. runs/my-case)"
        )
    if (folder / RESULTS).is_file():
        return "run"
    if (folder / STUDY_CSV).is_file():
        return "study"
    if (folder / SIMILARITY_JSON).is_file():
        return "similarity"
    raise UsageError(
        f"{folder}: not an aeroscale run, study or similarity folder (it has no {RESULTS}, "
        f"{STUDY_CSV} or {SIMILARITY_JSON}); run 'aeroscale run CASE -o {folder}' first"
    )


def read_json(path: Path, schema: Any = None) -> Any:
    """A JSON file of the folder, validated as untrusted input (:mod:`aeroscale.folder_files`:
    size, depth, then ``schema``); a :class:`~aeroscale.folder_files.FolderFileError` (exit 4)
    names the file and the key."""
    from aeroscale.folder_files import ANY, read_folder_json

    return read_folder_json(path, ANY if schema is None else schema)


def load_run(folder: Path, recompute: bool = True) -> RunInput:
    """Read a run folder (see the module docstring).

    Raises
    ------
    FolderFileError
        If ``results.json`` is too large, too deep, not JSON or not a results document
        (exit 4).
    """
    from aeroscale.folder_files import RESULTS_SCHEMA, FolderFileError

    path = folder / RESULTS
    document = read_json(path, RESULTS_SCHEMA)
    if not any(k in document for k in ("case", *SECTIONS)):
        raise FolderFileError(
            path,
            "not an aeroscale results document (no 'case' or 'open_loop')",
            hint="rerun the case with this version of aeroscale",
        )
    missing = [why for key, why in SECTIONS.items() if not document.get(key)]
    if "software" not in document:
        missing.append(
            "the results document records no software version (written by aeroscale 0.1 "
            "before reports existed); values are shown as written"
        )
    resolved = folder / RESOLVED
    text: str | None = None
    results: Results | None = None
    stored = stored_results(folder, document)
    if resolved.is_file():
        text = _resolved_text(resolved)
    if stored is not None:
        results = stored
        if not resolved.is_file():
            missing.append(f"no {RESOLVED}: the case table cannot be shown")
    elif not resolved.is_file():
        missing.append(f"no {RESOLVED}: the case table and the figures cannot be shown")
    elif recompute:
        missing.append(
            f"no {ARRAYS} in the folder (written by an older aeroscale, or a run with "
            f"--no-record): the figures were recomputed from {RESOLVED}; 'aeroscale run "
            "CASE' (or --arrays) stores them"
        )
        results = _recompute(resolved, document, missing)
    return RunInput(folder, document, text, results, missing)


def stored_results(folder: Path, document: dict[str, Any]) -> Results | None:
    """The run the figures draw, rebuilt from the folder's ``arrays.parquet`` and its results
    document; ``None`` when the folder has no arrays file.

    Raises
    ------
    UsageError
        If the arrays file is damaged or of another layout (exit 4, naming the file).
    """
    path = folder / ARRAYS
    if not path.is_file():
        return None
    from aeroscale.arrays import read_arrays, results_from_arrays

    results: Results = results_from_arrays(document, read_arrays(path, lean=True))
    return results


def _resolved_text(path: Path) -> str:
    """The resolved case's text, read as a case file is (size cap, UTF-8)."""
    from aeroscale.case.chain import MAX_CASE_BYTES
    from aeroscale.folder_files import FolderFileError, read_folder_bytes

    try:
        return read_folder_bytes(path, MAX_CASE_BYTES).decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise FolderFileError(path, f"not UTF-8 text ({exc.reason})") from None


def _recompute(resolved: Path, document: dict[str, Any], missing: list[str]) -> Results | None:
    from aeroscale.case.load import load_case
    from aeroscale.engine import run

    try:
        results = run(load_case(resolved))
    except AeroscaleError as exc:
        first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        missing.append(f"the figures need the resolved case to run again, and it failed: {first}")
        return None
    written = (document.get("open_loop") or {}).get("flutter") or {}
    again = results.open_loop.flutter
    if isinstance(written.get("speed"), int | float) and again is not None:
        if not math.isclose(written["speed"], again.speed, rel_tol=1e-6):
            missing.append(
                f"the figures were recomputed from {RESOLVED} and give V̄_F = {again.speed:.6g}, "
                f"not the document's {written['speed']:.6g} (written by another version?)"
            )
    return results


def load_study(folder: Path) -> tuple[list[str], list[dict[str, str]]]:
    """The header and rows of ``study.csv`` (read as untrusted input: a size cap first).

    Raises
    ------
    FolderFileError
        Exit 4, naming the file.
    """
    import io

    from aeroscale.folder_files import MAX_TABLE_BYTES, FolderFileError, read_folder_bytes

    path = folder / STUDY_CSV
    data = read_folder_bytes(path, MAX_TABLE_BYTES)
    try:
        reader = csv.DictReader(io.StringIO(data.decode("utf-8-sig"), newline=""))
        rows = list(reader)
        header = list(reader.fieldnames or [])
    except (UnicodeDecodeError, csv.Error) as exc:
        raise FolderFileError(
            path, f"cannot be read as CSV: {exc}", hint="rerun the sweep"
        ) from None
    if not header:
        raise FolderFileError(path, "empty: no header row", hint="rerun the sweep")
    return header, rows


def load_similarity(folder: Path) -> dict[str, Any]:
    """The similarity document (docs/architecture.md §5)."""
    from aeroscale.folder_files import SIMILARITY_SCHEMA, FolderFileError

    path = folder / SIMILARITY_JSON
    document = read_json(path, SIMILARITY_SCHEMA)
    if not ({"groups", "outputs"} & document.keys()):
        raise FolderFileError(
            path,
            "not a similarity document (no 'groups' or 'outputs')",
            hint="write it with 'aeroscale similarity --json'",
        )
    return document
