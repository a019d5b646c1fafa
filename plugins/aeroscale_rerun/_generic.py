"""Recording of simulations other than closed-loop runs: each one's ``series`` mapping (or the
attributes in :data:`FALLBACK_SERIES`) under ``simulations/<name>/`` on both timelines.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import rerun as rr
import rerun.blueprint as rrb
from numpy.typing import NDArray

from aeroscale.results import Results
from aeroscale_rerun._common import (
    T_BAR,
    TIME_S,
    Layout,
    colours,
    duration_index,
    grid,
    send_scalars,
    slug,
    unique_slugs,
)

FloatArray = NDArray[np.float64]

#: Attributes read as time histories when a simulation has ``time`` but no ``series`` mapping.
FALLBACK_SERIES = (
    "plunge",
    "pitch",
    "flap",
    "flap_rate",
    "hinge_moment",
    "power",
    "hinge_power",
    "power_coefficient",
)


def _histories(sim: Any) -> tuple[FloatArray, Mapping[str, Any]] | None:
    """(t̄, name → array) of a simulation: its ``series`` mapping, else the known attributes."""
    time = getattr(sim, "time", None)
    if time is None:
        return None
    t_bar = np.asarray(time, dtype=float)
    if t_bar.ndim != 1 or t_bar.size == 0:
        return None
    series = getattr(sim, "series", None)
    if isinstance(series, Mapping):
        return t_bar, series
    found: dict[str, Any] = {}
    for name in FALLBACK_SERIES:
        try:
            value = getattr(sim, name, None)
        except (IndexError, TypeError, ValueError):  # e.g. ``flap`` of a section without one
            continue
        if value is not None:
            found[name] = value
    return (t_bar, found) if found else None


def log_generic(
    rec: rr.RecordingStream,
    sims: Sequence[Any],
    results: Results,
    layout: Layout,
    name: str = "Time histories",
) -> rrb.Grid | None:
    """Each simulation's named series under ``simulations/<name>/`` on ``t_bar`` and ``time_s``.

    One view per series name, holding that series of every simulation. Simulations without a
    ``time`` array and a ``series`` mapping (or known attributes) are noted, not recorded.
    """
    found = [(sim, _histories(sim)) for sim in sims]
    present = [(sim, h) for sim, h in found if h is not None]
    if len(present) < len(found):
        layout.notes.append(
            f"{len(found) - len(present)} simulation(s) carry no time histories "
            "(`time` and `series`); not recorded."
        )
    if not present:
        return None
    omega = float(results.scales.pitch_frequency)
    labels = [_label(sim, i) for i, (sim, _) in enumerate(present)]
    slugs = unique_slugs(
        [getattr(sim, "name", None) or f"simulation_{i}" for i, (sim, _) in enumerate(present)]
    )
    by_series: dict[str, list[str]] = {}
    for number, ((_, histories), entity, label) in enumerate(
        zip(present, slugs, labels, strict=True)
    ):
        assert histories is not None
        t_bar, series = histories
        index = [duration_index(T_BAR, t_bar), duration_index(TIME_S, t_bar / omega)]
        for key, values in series.items():
            try:
                data = np.asarray(values, dtype=float)
            except (TypeError, ValueError):
                data = np.empty(0)
            if data.ndim not in (1, 2) or data.shape[0] != t_bar.size:
                layout.notes.append(
                    f"simulation {label!r}: series {key!r} is not an array over time; not recorded."
                )
                continue
            path = f"simulations/{entity}/{slug(key)}"
            send_scalars(rec, path, index, data)
            width = 1 if data.ndim == 1 else data.shape[1]
            series_names = [label] if width == 1 else [f"{label} [{c}]" for c in range(width)]
            palette = colours([number] if width == 1 else np.arange(width) + number)
            rec.log(path, rr.SeriesLines(names=series_names, colors=palette), static=True)
            by_series.setdefault(str(key), []).append(f"/{path}")
    if not by_series:
        return None
    views = [
        rrb.TimeSeriesView(origin="/", contents=paths, name=f"{key} (timeline t_bar or time_s)")
        for key, paths in by_series.items()
    ]
    return grid(views, 2 if len(views) > 1 else 1, name)


def _label(sim: Any, number: int) -> str:
    label = str(getattr(sim, "name", None) or f"simulation {number}")
    speed: Any = getattr(sim, "speed", None)
    if isinstance(speed, int | float | np.integer | np.floating) and not isinstance(speed, bool):
        label += f" V̄ = {float(speed):.4g}"
    return label
