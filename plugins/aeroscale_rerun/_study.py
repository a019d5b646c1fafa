"""Write a parameter study (``aeroscale sweep``) to a Rerun ``.rrd`` file.

Called with the plain study data of :meth:`RecorderProvider.record_study` (docs/plugins.md).
Entities, for each numeric output column OUT (``flutter_speed``, ``flutter_mach``, …):

* one varied key K: ``study/OUT`` — scalars on the timeline ``K`` (a duration timeline holding
  K's value, like ``speed`` in a run's recording), the line of OUT against K;
* every key K: ``study/OUT/vs/K`` — points (K, OUT) in a 2-D view (a scatter for a sample);
* exactly two keys: ``study/OUT/map`` — the grid as a tensor (a heat map; rows the first key,
  columns the second) when the study is a full grid, and ``study/OUT/points`` — points at
  (K₁, K₂) coloured by OUT for either kind of study;
* the document ``study/table``: the varied keys, the counts by status and the first rows.
"""

from __future__ import annotations

import math
import uuid
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import rerun as rr
import rerun.blueprint as rrb
from numpy.typing import NDArray

from aeroscale_rerun._common import colours, duration_index, send_scalars, slug

APPLICATION_ID = "aeroscale"
NAMESPACE = uuid.uuid5(uuid.NAMESPACE_URL, "https://aeroscale/study")
#: Rows shown in the ``study/table`` document.
TABLE_ROWS = 20


def numeric_outputs(study: dict[str, Any]) -> list[str]:
    """Output columns holding at least one finite number (flags are left out)."""
    out = []
    for name in study["outputs"]:
        values = study["columns"][name]
        if any(isinstance(v, float | int) and not isinstance(v, bool) for v in values):
            out.append(name)
    return out


def _floats(values: Sequence[Any]) -> NDArray[np.float64]:
    return np.array(
        [
            float(v) if isinstance(v, float | int) and not isinstance(v, bool) else math.nan
            for v in values
        ]
    )


def _heat_colours(values: NDArray[np.float64]) -> NDArray[np.uint8]:
    """Viridis-like colours of ``values`` (grey where not a number)."""
    anchors = np.array(
        [(68, 1, 84), (59, 82, 139), (33, 145, 140), (94, 201, 98), (253, 231, 37)], dtype=float
    )
    finite = np.isfinite(values)
    out = np.full((values.size, 3), 160, dtype=np.uint8)
    if finite.any():
        low, high = float(values[finite].min()), float(values[finite].max())
        t = (values[finite] - low) / (high - low) if high > low else np.zeros(finite.sum())
        position = t * (len(anchors) - 1)
        below = np.minimum(np.floor(position).astype(int), len(anchors) - 2)
        frac = (position - below)[:, None]
        out[finite] = np.round(anchors[below] * (1 - frac) + anchors[below + 1] * frac).astype(
            np.uint8
        )
    return out


def write_study_recording(study: dict[str, Any], path: Path) -> None:
    """Log the study's outputs against its varied keys and save the recording to ``path``."""
    name = f"study {study['name']}"
    rec = rr.RecordingStream(APPLICATION_ID, recording_id=str(uuid.uuid5(NAMESPACE, name)))
    try:
        rec.send_recording_name(name)
        keys: list[str] = study["keys"]
        columns = study["columns"]
        axes = {key: _floats(columns[key]) for key in keys}
        tabs: list[rrb.Container | rrb.View] = []
        for output in numeric_outputs(study):
            values = _floats(columns[output])
            tabs.append(_log_output(rec, study, output, values, axes))
        rec.log("study/table", rr.TextDocument(_table_text(study), media_type="text/markdown"))
        tabs.append(rrb.TextDocumentView(origin="study/table", name="Table"))
        timeline = keys[0] if len(keys) == 1 else None
        parts: list[Any] = [rrb.Tabs(*tabs, active_tab=0)]
        if timeline is not None:
            parts.append(rrb.TimePanel(timeline=timeline, state="expanded"))
        rec.save(path, default_blueprint=rrb.Blueprint(*parts))
        rec.flush()
    finally:
        rec.disconnect()


def _log_output(
    rec: rr.RecordingStream,
    study: dict[str, Any],
    output: str,
    values: NDArray[np.float64],
    axes: dict[str, NDArray[np.float64]],
) -> rrb.Container | rrb.View:
    keys = list(axes)
    base = f"study/{slug(output)}"
    views: list[rrb.Container | rrb.View] = []
    finite = np.isfinite(values)
    if len(keys) == 1:
        key = keys[0]
        order = np.argsort(axes[key], kind="stable")
        keep = order[finite[order]]
        if keep.size:
            send_scalars(rec, base, [duration_index(key, axes[key][keep])], values[keep])
        rec.log(base, rr.SeriesLines(names=[output], widths=[2.0]), static=True)
        views.append(rrb.TimeSeriesView(origin=base, name=f"{output} against {key}"))
    for index, key in enumerate(keys):
        shown = finite & np.isfinite(axes[key])
        points = np.column_stack([axes[key][shown], values[shown]])
        rec.log(
            f"{base}/vs/{slug(key)}",
            rr.Points2D(points, colors=colours([index] * len(points)), radii=-3.0),
            static=True,
        )
        if len(keys) != 1:
            views.append(
                rrb.Spatial2DView(origin=f"{base}/vs/{slug(key)}", name=f"{output} against {key}")
            )
    if len(keys) == 2:
        first, second = keys
        rows, cols = study["axes"][first], study["axes"][second]
        if study["grid"] and len(values) == len(rows) * len(cols):
            grid = values.reshape(len(rows), len(cols))
            rec.log(f"{base}/map", rr.Tensor(grid, dim_names=[first, second]), static=True)
            views.append(rrb.TensorView(origin=f"{base}/map", name=f"{output}: map"))
        both = np.column_stack([axes[first], axes[second]])
        rec.log(
            f"{base}/points",
            rr.Points2D(both, colors=_heat_colours(values), radii=-4.0),
            static=True,
        )
        views.append(
            rrb.Spatial2DView(origin=f"{base}/points", name=f"{output} over ({first}, {second})")
        )
    return views[0] if len(views) == 1 else rrb.Grid(*views, name=output)


def _table_text(study: dict[str, Any]) -> str:
    columns = study["columns"]
    names = [*study["keys"], *numeric_outputs(study)[:4], "status"]
    count = len(columns["status"])
    statuses: dict[str, int] = {}
    for status in columns["status"]:
        statuses[status] = statuses.get(status, 0) + 1
    lines = [
        f"# Study of {study['name']}",
        "",
        f"{count} variants: " + ", ".join(f"{n} {s}" for s, n in sorted(statuses.items())),
        "",
        "| " + " | ".join(names) + " |",
        "|" + "---|" * len(names),
    ]
    for i in range(min(count, TABLE_ROWS)):
        cells = []
        for name in names:
            value = columns[name][i]
            cells.append(f"{value:.6g}" if isinstance(value, float) else str(value))
        lines.append("| " + " | ".join(cells) + " |")
    if count > TABLE_ROWS:
        lines.append(f"\n… {count - TABLE_ROWS} more rows in study.csv")
    return "\n".join(lines) + "\n"
