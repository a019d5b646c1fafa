"""The stability-margin figures of a run: margins against speed and the Nyquist plot of each
loop (docs/theory.md §10). Functions of the typed results (``closed_loop`` rows and
``loop_responses``), returned as data (:mod:`aeroscale.report.plot`)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from aeroscale.report import plot as pl
from aeroscale.report.figure_base import LIMIT_COLOUR, RUN_COLOURS, Figure
from aeroscale.results import Results

#: Line style of each law.
LAW_STYLES = {"full-state": "solid", "observer": "dash"}


def _requirement(results: Results) -> tuple[float, float]:
    table = results.settings.get("margins", {})
    return float(table.get("gain_db", 6.0)), float(table.get("phase_deg", 45.0))


def margins_vs_speed(results: Results) -> Figure | None:
    """Gain (lower, upper), phase and disk margins of each loop against V̄/V̄_F, with the
    requirement."""
    rows = [r for r in results.closed_loop if r.margins]
    if not rows:
        return None
    gain_db, phase_deg = _requirement(results)
    keys = sorted({(m["loop"], m["law"]) for r in rows for m in r.margins})
    gain, phase, disk, entries = [], [], [], []
    for i, (loop, law) in enumerate(keys):
        colour = RUN_COLOURS[i % len(RUN_COLOURS)]
        entries_ = [(r.speed_ratio, m) for r in rows for m in r.margins
                    if (m["loop"], m["law"]) == (loop, law)]  # fmt: skip
        x = np.array([ratio for ratio, _ in entries_], dtype=float)
        dash: pl.Dash = LAW_STYLES.get(law, "solid")  # type: ignore[assignment]

        def value(m: dict[str, Any], key: str, index: int | None = None) -> float:
            v = m[key] if index is None else (m[key] or [None, None])[index]
            return math.nan if v is None else float(v)

        def line(values: list[float]) -> pl.Series:
            return pl.Series(x, np.array(values), colour, 1.0, dash, "o", 4.0)  # noqa: B023

        classical = loop != "all"
        gain_key = "gain_margin_db" if classical else "disk_gain_margin_db"
        gain.append(line([value(m, gain_key, 1) for _, m in entries_]))
        gain.append(line([value(m, gain_key, 0) for _, m in entries_]))
        phase_key = "phase_margin_deg" if classical else "disk_phase_margin_deg"
        phase.append(line([value(m, phase_key) for _, m in entries_]))
        disk.append(line([value(m, "disk_margin") for _, m in entries_]))
        entries.append(pl.LegendEntry(f"{loop} ({law})", colour, 1.0, dash, "o", 4.0))
    requirement = pl.LegendEntry("requirement", LIMIT_COLOUR, 1.0, "dot")
    x_axis = pl.Axis("V̄ / V̄_F")
    panels = (
        pl.Panel(
            tuple(gain), x_axis,
            pl.Axis("gain margin, dB\n(upper above 0, lower below; ∞ not drawn)"),
            rules=(pl.Rule(gain_db, colour=LIMIT_COLOUR, width=1.0, dash="dot"),
                   pl.Rule(-gain_db, colour=LIMIT_COLOUR, width=1.0, dash="dot"),
                   pl.Rule(0.0, colour="#999999", width=0.6)),
        ),
        pl.Panel(tuple(phase), x_axis, pl.Axis("phase margin, deg"),
                 rules=(pl.Rule(phase_deg, colour=LIMIT_COLOUR, width=1.0, dash="dot"),)),
        pl.Panel(tuple(disk), x_axis, pl.Axis("disk margin α (balanced)")),
    )  # fmt: skip
    plot = pl.Plot(
        panels, rows=1, cols=3, width=864.0, height=300.0,
        title="stability margins against speed, loop broken at the actuator command",
        legend=pl.Legend(entries=(*entries, requirement), columns=min(len(entries) + 1, 5)),
    )  # fmt: skip
    return Figure(
        "margins",
        "Stability margins against speed",
        f"Gain, phase and disk margins of each loop (one input at a time, the others closed; "
        f"solid: full-state law, dashed: observer in the loop) at each closed-loop speed; "
        f"dotted: the requirement (±{gain_db:g} dB, {phase_deg:g}°, [margins]).",
        plot=plot,
    )


def nyquist(results: Results) -> Figure | None:
    """L(jω̄) of each loop at each closed-loop speed around the critical point −1."""
    responses = results.loop_responses
    if not responses:
        return None
    ratios = sorted({r.speed_ratio for r in responses})
    series = []
    for r in responses:
        colour = RUN_COLOURS[ratios.index(r.speed_ratio) % len(RUN_COLOURS)]
        z = np.asarray(r.response)
        dash: pl.Dash = LAW_STYLES.get(r.law, "solid")  # type: ignore[assignment]
        label = f"{r.speed_ratio:g} V̄_F, {r.loop} ({r.law})"
        series.append(pl.Series(z.real, z.imag, colour, 1.2, dash, label=label))
        series.append(pl.Series(z.real, -z.imag, colour, 1.2, dash, opacity=0.3))
    theta = np.linspace(0.0, 2.0 * math.pi, 200)
    series.append(pl.Series(np.cos(theta), np.sin(theta), "#999999", 0.6))
    series.append(pl.Series(-1.0 + np.cos(theta), np.sin(theta), "#cccccc", 0.6, "dot"))
    series.append(pl.Series(np.array([-1.0]), np.zeros(1), LIMIT_COLOUR, 2.0, marker="+",
                            size=12.0, line=False))  # fmt: skip
    panel = pl.Panel(
        tuple(series),
        pl.Axis("Re L(jω)", -3.0, 2.0),
        pl.Axis("Im L(jω)", -2.5, 2.5),
        title="Nyquist plot of each loop (ω > 0 bold, ω < 0 faint)",
        equal=True,
        legend=pl.Legend("outside right", size=7.5),
    )
    return Figure(
        "nyquist",
        "Nyquist plot of the loops",
        "L(jω) broken at each actuator command (negative feedback: the closed loop is stable "
        "when the encirclements of −1 match the open loop's unstable poles); the grey circle "
        "is |L| = 1, the dotted one |1 + L| = 1, which an LQR full-state loop never enters.",
        plot=pl.Plot((panel,), width=648.0, height=432.0),
    )


__all__ = ["margins_vs_speed", "nyquist"]
