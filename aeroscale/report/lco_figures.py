"""The bifurcation diagram of a run's ``[lco]`` analysis (docs/lco.md): per DOF, the LCO's
peak amplitude over the freeplay band's width (in degrees or ξ without a band) against
V/V_F; the up and down sweeps, the runs from the configured start and the continued branch,
stable filled and unstable hollow. A function of the results' ``open_loop.lco*`` keys,
returned as data (:mod:`aeroscale.report.plot`)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from aeroscale.report import plot as pl
from aeroscale.report.figure_base import FLUTTER_COLOUR, RUN_COLOURS, Figure
from aeroscale.results import Results

#: DOF names in plant order, and how an amplitude without a band is shown.
DOFS = ("plunge", "pitch", "flap")
#: Marker and colour of each branch.
BRANCH_STYLES: dict[str, tuple[pl.Marker, str]] = {
    "up": ("^", RUN_COLOURS[0]),
    "down": ("v", RUN_COLOURS[1]),
    "start": (".", "#737373"),
    "continuation": ("o", RUN_COLOURS[2 % len(RUN_COLOURS)]),
}
LCO_KINDS = ("period-1", "multi-period", "aperiodic")


def lco_diagram(results: Results) -> Figure | None:
    """The bifurcation diagram, or ``None`` for a run without an ``[lco]`` analysis."""
    lco: dict[str, Any] | None = results.lco
    if not lco:
        return None
    rows = [*lco.get("lco", []), *lco.get("lco_from_start", []), *lco.get("lco_branch", [])]
    dofs = [d for d in DOFS if any(d in (r.get("amplitude") or {}) for r in rows)]
    if not rows or not dofs:
        return None
    band = lco.get("lco_band") or 0.0
    panels = []
    entries: dict[str, pl.LegendEntry] = {}  # every branch drawn, once, under the title
    for dof in dofs:
        series = []
        for branch, (marker, colour) in BRANCH_STYLES.items():
            points = [r for r in rows if r.get("branch") == branch]
            if not points:
                continue
            x = np.array([float(r["speed_ratio"]) for r in points])
            y = np.array([_shown(r, dof, band) for r in points])
            filled = np.array([r.get("stable") is not False for r in points])
            if branch == "continuation":
                series.append(pl.Series(x, y, colour, 1.2))
            series.append(pl.Series(x[filled], y[filled], colour, marker=marker, size=5.5,
                                    line=False, label=branch))  # fmt: skip
            if not filled.all():
                series.append(pl.Series(x[~filled], y[~filled], colour, marker=marker,
                                        size=5.5, hollow=True, line=False,
                                        label=f"{branch} (unstable)"))  # fmt: skip
        # Scaled to the periodic LCOs: a motion still growing at the end of its run (at the
        # flutter speed itself, neutral) would flatten them; it is drawn at the top edge.
        periodic = [_shown(r, dof, band) for r in rows if r.get("kind") in LCO_KINDS[:2]]
        periodic = [v for v in periodic if math.isfinite(v)]
        y_axis = pl.Axis(_axis_label(dof, band), low=0.0)
        if periodic and max(periodic) > 0.0:
            top = 1.3 * max(periodic)
            y_axis = pl.Axis(_axis_label(dof, band), 0.0, top)
            over = [r for r in rows if _shown(r, dof, band) > top]
            if over:
                series.append(pl.Series(np.array([float(r["speed_ratio"]) for r in over]),
                                        np.full(len(over), top), "#4d4d4d", marker="^",
                                        size=6.5, line=False, clip=False,
                                        label="beyond the axis"))  # fmt: skip
        rule = pl.Rule(1.0, "x", FLUTTER_COLOUR, 0.8, "dot", "linear flutter")
        panel = pl.Panel(tuple(series), pl.Axis("V / V_F"), y_axis, title=dof, rules=(rule,))
        panels.append(panel)
        for entry in pl.legend_entries(panel, pl.Legend()):
            entries.setdefault(entry.label, entry)
    onset, stable = lco.get("lco_onset_ratio"), lco.get("lco_stable_onset_ratio")
    title = (
        "LCO bifurcation diagram: onset from the start "
        + ("—" if onset is None else f"{onset:.3f} V_F")
        + ", lowest stable LCO "
        + ("—" if stable is None else f"{stable:.3f} V_F")
    )
    plot = pl.Plot(tuple(panels), rows=1, cols=len(dofs), width=288.0 * len(dofs),
                   height=300.0, title=title,
                   legend=pl.Legend(entries=tuple(entries.values()), columns=4))  # fmt: skip
    return Figure(
        "lco-bifurcation",
        "LCO bifurcation diagram",
        "Peak amplitude of each DOF over the settled cycles against V/V_F: the sweep up (▲) "
        "and down (▼), each speed from the last one's final state; the runs from the "
        "configured start (·); the branch continued by shooting (line). Filled: stable by "
        "its Floquet multipliers (or not shot); hollow: unstable. A decayed motion is drawn "
        "at 0; a divergent one is left out; one beyond the axis (still growing when its run ended) "
        "is drawn at its top edge."
        + (f" Amplitudes over the band width {math.degrees(band):.4g}°." if band else ""),
        plot=plot,
    )


def _shown(row: dict[str, Any], dof: int | str, band: float) -> float:
    kind = row.get("kind")
    if kind == "none":
        return 0.0
    if kind not in LCO_KINDS:
        return math.nan
    value = (row.get("amplitude") or {}).get(dof)
    if value is None:
        return math.nan
    if band:
        return float(value) / band
    return float(value) if dof == "plunge" else math.degrees(float(value))


def _axis_label(dof: str, band: float) -> str:
    if band:
        return f"peak {dof} / band width" + (" (ξ over rad)" if dof == "plunge" else "")
    return "peak ξ = h/b" if dof == "plunge" else f"peak {dof}, deg"
