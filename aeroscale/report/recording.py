"""Read the overlaid time histories of a similarity folder back from its Rerun recording.

``similarity.json`` holds no time histories; the recording ``aeroscale similarity`` writes
does, as ``/similarity/<SIM@RATIO>/<variable>/{full,model}`` scalars on the ``t_bar``
timeline (nondimensional t̄, stored as a duration: docs/recording.md). Only pyarrow and
``rerun.chunk`` are used (no viewer); rerun is imported here, lazily, and only when the folder
has a recording.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from numpy.typing import NDArray

#: ``{SIM@RATIO: {variable: {"full" | "model": (t̄, values)}}}``
Histories = dict[str, dict[str, dict[str, tuple[NDArray[np.float64], NDArray[np.float64]]]]]
PREFIX = "/similarity/"


def similarity_histories(path: Path) -> Histories:
    """The overlaid histories of the recording at ``path`` (empty if it has none).

    Raises
    ------
    OSError, ValueError
        If the file cannot be read as a recording (the caller reports it on the page).
    """
    from rerun.chunk import RrdReader

    out: Histories = {}
    for chunk in RrdReader(str(path)).stream().to_chunks():
        entity = str(chunk.entity_path)
        parts = entity[len(PREFIX) :].split("/") if entity.startswith(PREFIX) else []
        if len(parts) != 3 or parts[2] not in ("full", "model"):
            continue
        batch = chunk.to_record_batch()
        if "t_bar" not in batch.schema.names or "Scalars:scalars" not in batch.schema.names:
            continue
        nanoseconds = batch.column("t_bar").cast("int64").to_numpy()
        values = batch.column("Scalars:scalars").flatten().to_numpy()
        if values.size != nanoseconds.size:
            continue
        run, variable, side = parts
        previous = out.setdefault(run, {}).setdefault(variable, {}).get(side)
        t, y = nanoseconds * 1e-9, np.asarray(values, dtype=float)
        if previous is not None:  # a history split over several chunks
            t, y = np.concatenate([previous[0], t]), np.concatenate([previous[1], y])
        out[run][variable][side] = (t, y)
    return out
