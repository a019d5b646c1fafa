"""The similarity recording: both cases' nondimensional time histories overlaid on the t̄
timeline, the ledger and the outputs table.

Imports ``rerun``: imported only from :meth:`RerunRecorder.record_similarity`. Takes plain
data (numbers, strings, numpy arrays), never aeroscale's result objects.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from aeroscale_rerun._common import PALETTE, T_BAR, duration_index, grid, slug, unique_slugs
from aeroscale_rerun._writer import APPLICATION_ID, recording_id

#: Labels of the history names (plain names are the entity paths).
LABELS = {"plunge": "ξ", "pitch": "α", "flap": "β", "flap_rate": "β'", "hinge_moment": "H̄"}
#: Colours of the two cases in every overlaid view.
FULL_COLOUR, MODEL_COLOUR = PALETTE[0], PALETTE[1]


def write_similarity(
    title: str,
    histories: Mapping[str, Mapping[str, Mapping[str, Any]]],
    documents: Mapping[str, str],
    path: Path,
) -> None:
    """Log the overlaid histories and the Markdown documents, and save to ``path``.

    Parameters
    ----------
    title : str
        Recording name (e.g. ``"similarity: model vs full"``).
    histories : mapping
        ``{"full": {SIM@RATIO: {"t_bar": array, "pitch": array, ...}}, "model": {...}}``.
    documents : mapping
        Entity name → Markdown text (the ledger, the outputs, the attribution).
    path : Path
        The ``.rrd`` file to write.
    """
    rec = rr.RecordingStream(APPLICATION_ID, recording_id=recording_id(title))
    try:
        rec.send_recording_name(title)
        tabs: list[rrb.Container | rrb.View] = []
        full, model = histories.get("full", {}), histories.get("model", {})
        labels = [label for label in full if label in model]
        for label, base in zip(labels, unique_slugs(labels), strict=True):
            views = []
            variables = [k for k in full[label] if k != "t_bar" and k in model[label]]
            for variable, name in zip(variables, unique_slugs(variables), strict=True):
                entity = f"similarity/{base}/{name}"
                for case, data, colour in (
                    ("full", full[label], FULL_COLOUR),
                    ("model", model[label], MODEL_COLOUR),
                ):
                    rec.log(
                        f"{entity}/{case}",
                        rr.SeriesLines(names=case, colors=[colour]),
                        static=True,
                    )
                    rec.send_columns(
                        f"{entity}/{case}",
                        indexes=[duration_index(T_BAR, data["t_bar"])],
                        columns=rr.Scalars.columns(scalars=np.asarray(data[variable], dtype=float)),
                    )
                views.append(
                    rrb.TimeSeriesView(
                        origin=entity, name=f"{label}: {LABELS.get(variable, variable)} against t̄"
                    )
                )
            tabs.append(grid(views, 2, label))
        doc_views = []
        for name, text in documents.items():
            entity = f"documents/{slug(name)}"
            rec.log(entity, rr.TextDocument(text, media_type=rr.MediaType.MARKDOWN), static=True)
            doc_views.append(rrb.TextDocumentView(origin=entity, name=name))
        if doc_views:
            tabs.insert(0, rrb.Tabs(*doc_views, name="Ledger and outputs"))
        blueprint = rrb.Blueprint(
            rrb.Tabs(*tabs, active_tab=0),
            rrb.TimePanel(timeline=T_BAR, state="expanded"),
            rrb.SelectionPanel(state="collapsed"),
        )
        rec.save(path, default_blueprint=blueprint)
        rec.flush()
    finally:
        rec.disconnect()
