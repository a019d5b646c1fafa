"""The pages of a study folder (``aeroscale sweep``) and a similarity folder
(``aeroscale similarity``), from their documented files (docs/studies.md, docs/similarity.md)."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

from aeroscale.report import figures as fg
from aeroscale.report.html import _environment, _figures_markup
from aeroscale.report.load_folder import load_similarity, load_study

#: The first output column of study.csv; the varied keys come before it.
FIRST_OUTPUT = "flutter_speed"
#: Columns shown in the study table (the simulation columns stay in the CSV).
SHOWN = re.compile(r"^(flutter_|divergence_|closed_loop@.*\.stable$|notes$|status$|error$)")


def _version() -> str:
    from aeroscale.version import __version__

    return __version__


def study_about(folder: Path) -> dict[str, Any]:
    """The base case's name and the varied keys' units from ``study.parquet``'s metadata
    (``{}`` when the folder has none: an interrupted or older sweep). Only the schema is
    read; anything unreadable or not of this shape is ignored, the page then names no case."""
    path = folder / "study.parquet"
    if not path.is_file():
        return {}
    import json

    import pyarrow.parquet as pq  # lazy: only the study page reads it

    try:
        raw = (pq.read_schema(path).metadata or {}).get(b"aeroscale")
        about = json.loads(raw.decode("utf-8")) if raw else {}
    except (OSError, ValueError, UnicodeDecodeError):  # pyarrow's errors are ValueErrors
        return {}
    if not isinstance(about, dict):
        return {}
    units = about.get("units")
    return {
        "case": about["case"] if isinstance(about.get("case"), str) else None,
        "units": {str(k): str(v) for k, v in units.items() if isinstance(v, str)}
        if isinstance(units, dict)
        else {},
    }


def render_study(folder: Path) -> str:
    """The HTML page of a study folder."""
    header, rows = load_study(folder)
    keys = header[: header.index(FIRST_OUTPUT)] if FIRST_OUTPUT in header else []
    about = study_about(folder)
    missing = []
    if FIRST_OUTPUT not in header:
        missing.append(f"study.csv has no {FIRST_OUTPUT} column: no flutter boundary")
    figure = (
        fg.study_boundary(keys, rows, about.get("units") or {}, about.get("case"))
        if keys and FIRST_OUTPUT in header
        else None
    )
    columns = keys + [c for c in header[len(keys) :] if SHOWN.match(c)]
    failed = [r for r in rows if r.get("status") not in (None, "", "ok")]
    return str(
        _environment()
        .get_template("study.html.j2")
        .render(
            name=folder.name,
            case=about.get("case"),
            folder=str(folder),
            keys=keys,
            columns=columns,
            rows=rows,
            hidden=len(header) - len(columns),
            failed=failed,
            figures=_figures_markup([figure] if figure is not None else []),
            missing=missing,
            version=_version(),
        )
    )


def render_similarity(folder: Path) -> str:
    """The HTML page of a similarity folder."""
    doc = load_similarity(folder)
    missing = []
    for key, why in (
        ("groups", "no ledger (groups)"),
        ("outputs", "no outputs"),
        ("attribution", "no attribution (run without --no-attribution to have it)"),
    ):
        if not doc.get(key):
            missing.append(why)
    recordings = sorted(folder.glob("*.rrd"))
    histories: Any = {}
    if recordings:
        from aeroscale.folder_files import FolderFileError, check_folder_file
        from aeroscale.report.recording import similarity_histories
        from aeroscale.resources import MAX_RECORDING_BYTES

        try:
            histories = similarity_histories(check_folder_file(recordings[0], MAX_RECORDING_BYTES))
        except FolderFileError as exc:
            missing.append(f"{recordings[0].name} {exc.reason}: no time histories")
        except (OSError, ValueError, RuntimeError) as exc:
            missing.append(f"{recordings[0].name} could not be read ({exc}): no time histories")
        else:
            if not histories:
                missing.append(f"{recordings[0].name} holds no overlaid time histories")
    else:
        missing.append(
            "no overlaid time histories: similarity.json does not hold them and the folder "
            "has no recording (it was written with --no-record)"
        )
    order = {"broken": 0, "not-modelled": 1, "kept": 2}
    groups = sorted(doc.get("groups") or [], key=lambda g: order.get(str(g.get("status")), 3))
    built = [
        fg.similarity_outputs(doc.get("outputs") or []),
        fg.similarity_attribution(doc.get("attribution") or []),
    ]
    figures = _figures_markup([f for f in built if f is not None])
    history_figures = _figures_markup(fg.similarity_histories(histories), len(figures))
    return str(
        _environment()
        .get_template("similarity.html.j2")
        .render(
            doc=doc,
            groups=groups,
            folder=str(folder),
            figures=figures,
            histories=history_figures,
            missing=missing,
            markdown=(folder / "similarity.md").is_file(),
            version=_version(),
        )
    )
