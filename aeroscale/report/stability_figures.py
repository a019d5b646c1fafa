"""The open- and closed-loop stability figures: V-g and V-f, root loci and the RFA fit.

Conventions shared with the other figures are in :mod:`aeroscale.report.figure_base`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from aeroscale.model import modes as md
from aeroscale.report import plot as pl
from aeroscale.report.figure_base import (
    FLUTTER_COLOUR,
    G_CEILING,
    G_FLOOR,
    MODE_COLOURS,
    Figure,
    _critical_points,
    _mach_dependent,
    _mach_text,
    mode_colour,
    open_loop_names,
    point_text,
    speed_label,
)
from aeroscale.results import DOF_NAMES, Results


def _marker(
    x: float, y: float, marker: pl.Marker, colour: str, size: float, clip: bool = True
) -> pl.Series:
    return pl.Series(np.array([x]), np.array([y]), colour, marker=marker, size=size,
                     line=False, clip=clip)  # fmt: skip


def vg_vf(results: Results, crossings: Sequence[Any] = ()) -> Figure:
    """V-g and V-f diagrams of the open loop, one coloured line per structural mode.

    ``crossings`` are the results document's ``open_loop.crossings`` (when present): each
    crossing other than the flutter point is marked with an open circle on g = 0.
    """
    ol = results.open_loop
    locus, names = ol.locus, open_loop_names(results)
    g_lines, f_lines = [], []
    entries: dict[str, pl.LegendEntry] = {}
    for j, name in enumerate(names.names):
        if name in (md.LAG, md.CONJUGATE):
            continue
        colour = mode_colour(name, names.structural)
        entries.setdefault(name, pl.LegendEntry(f"{name} mode", colour, 1.6))
        g = locus.damping[:, j].copy()
        g[g < G_FLOOR] = np.nan  # off the axis, not drawn along its edge
        g_lines.append(pl.Series(locus.speeds, g, colour, width=1.6))
        f_lines.append(pl.Series(locus.speeds, locus.frequency[:, j], colour, width=1.6))
    hidden = len(names.columns(md.LAG))
    low, high = pl.auto_range([s.y for s in g_lines] + [np.zeros(1)])
    g_axis = pl.Axis("damping g = 2σ/ω", max(low, G_FLOOR - 0.05), min(max(0.25, high), G_CEILING))
    rules, g_marks, f_marks, notes = _vg_marks(results, crossings)
    order = sorted(entries, key=lambda name: _mode_order(f"{name} mode", names.structural))
    title = f"open loop, {ol.method} method, {_mach_text(results)}" + (
        f"; {hidden} lag/real roots not drawn" if hidden else ""
    )
    top = pl.Panel(
        (*g_lines, *g_marks),
        pl.Axis(ticks=False, secondary="V, m/s (TAS)", factor=results.scales.speed(1.0)),
        g_axis,
        title=title,
        rules=(pl.Rule(0.0, colour="#000000", width=0.7), *rules),
        notes=tuple(notes),
        legend=pl.Legend(title="modes (dominant DOF)", entries=tuple(entries[n] for n in order)),
    )
    hz = results.scales.pitch_frequency / (2 * math.pi)
    bottom = pl.Panel(
        (*f_lines, *f_marks),
        pl.Axis(speed_label(results)),
        pl.Axis("frequency ω/ω_α", low=0.0, secondary="f, Hz", factor=hz),
        rules=tuple(rules),
    )
    return Figure(
        "vg-vf",
        "V-g and V-f diagrams",
        "Damping and frequency of each mode against speed; modes named by the degree of "
        "freedom holding most of their kinetic energy at the lowest speed. The aerodynamic "
        "lag states' real roots have no frequency and are not drawn.",
        plot=pl.Plot((top, bottom), rows=2, cols=1, width=576.0, height=576.0),
    )


def _vg_marks(
    results: Results, crossings: Sequence[Any]
) -> tuple[list[pl.Rule], list[pl.Series], list[pl.Series], list[pl.Note]]:
    """The V-g and V-f marks: a dashed line, markers and a boxed note at each critical
    point, and an open circle on g = 0 at each crossing other than the flutter point."""
    ol = results.open_loop
    rules: list[pl.Rule] = []
    g_marks: list[pl.Series] = []
    f_marks: list[pl.Series] = []
    notes = []
    for point, label, colour, marker in _critical_points(results):
        rules.append(pl.Rule(point.speed, "x", colour, 0.9, "dash"))
        if point.flutter is not None:
            g_marks.append(_marker(point.speed, 0.0, marker, colour, 12.0))
            f_marks.append(
                _marker(point.speed, point.flutter.frequency_ratio, marker, colour, 12.0)
            )
        else:
            f_marks.append(_marker(point.speed, 0.0, marker, colour, 8.0, clip=False))
        notes.append(
            pl.Note(
                0.3,
                0.93 if label == "divergence" else 0.7,
                point_text(results, point, label),
                coords="axes",
                colour=colour,
                size=8.0,
                valign="top",
                box=True,
                arrow_to=(point.speed, 0.0),
            )
        )
    for crossing in crossings:
        speed = crossing.get("speed") if isinstance(crossing, dict) else None
        if isinstance(speed, int | float) and not (
            ol.flutter is not None and abs(speed - ol.flutter.speed) < 1e-9
        ):
            g_marks.append(pl.Series(np.array([float(speed)]), np.zeros(1), FLUTTER_COLOUR,
                                     marker="o", size=7.0, hollow=True, line=False))  # fmt: skip
    return rules, g_marks, f_marks, notes


def _mode_order(label: str, structural: Sequence[str]) -> int:
    for index, name in enumerate(structural):
        if label.startswith(name):
            return DOF_NAMES.index(name) if name in DOF_NAMES else len(DOF_NAMES) + index
    return 99


#: V̄ ticks along each structural branch of a root locus (about this many, at round values).
LOCUS_TICKS = 4


def _speed_marks(speeds: Any, roots: Any, keep: Any, colour: str) -> dict[str, list[Any]]:
    """An arrow along a branch in the direction of growing V̄, and dots labelled with V̄ at
    a few round speeds (the same speeds on every branch)."""
    speeds = np.asarray(speeds, dtype=float)
    index = np.flatnonzero(keep)
    if index.size < 3 or speeds.size != roots.size:
        return {}
    low, high = float(speeds[index[0]]), float(speeds[index[-1]])

    def at(speed: float) -> int:
        """The kept sample nearest to ``speed`` (the speeds are not evenly spaced)."""
        return int(index[int(np.argmin(np.abs(speeds[index] - speed)))])

    # mid-range, pointing to a speed 5 % of the range higher
    middle, after = at(0.5 * (low + high)), at(0.55 * high + 0.45 * low)
    if after == middle:
        return {}
    start, end = roots[middle], roots[after]
    arrows = [pl.Arrow((start.real, start.imag), (end.real, end.imag), colour, 8.0)]
    dots, notes = [], []
    ticks, _ = pl.nice_ticks(low, high, LOCUS_TICKS + 1)
    for tick in ticks:
        root = roots[at(tick)]
        dots.append(root)
        notes.append(pl.Note(root.real, root.imag, f"{tick:g}", colour=colour, size=7.5,
                             offset=(4.0, 3.0)))  # fmt: skip
    series = []
    if dots:
        z = np.asarray(dots)
        series.append(pl.Series(z.real, z.imag, colour, marker="o", size=3.5, line=False))
    return {"arrows": arrows, "series": series, "notes": notes}


def _locus_panel(
    eigenvalues: Any,
    names: md.ModeNames,
    width: float,
    dash: pl.Dash,
    label_suffix: str,
    speeds: Any = None,
) -> dict[str, list[Any]]:
    """The branches of a locus (and their V̄ marks), with legend entries, by kind."""
    out: dict[str, list[Any]] = {"series": [], "arrows": [], "notes": [], "entries": []}
    marks: list[Any] = []
    shown: set[str] = set()
    # legend order: plunge, pitch, flap, further modes, then the lag roots
    order = sorted(
        range(len(names.names)), key=lambda j: _mode_order(names.names[j], names.structural)
    )
    for j in order:
        name = names.names[j]
        roots = eigenvalues[:, j]
        keep = np.isfinite(roots) & (roots.imag >= -md.REAL_ROOT)
        if name == md.CONJUGATE or not np.any(keep):
            continue
        colour = mode_colour(name, names.structural)
        label = None
        if name not in shown and name != md.LAG:
            label = f"{name}{label_suffix}"
        elif name == md.LAG and md.LAG not in shown:
            label = f"lag / real roots{label_suffix}"
        shown.add(name)
        if label is not None:
            out["entries"].append(pl.LegendEntry(label, colour, width, dash))
        out["series"].append(pl.Series(roots.real[keep], roots.imag[keep], colour, width, dash))
        if speeds is not None and name != md.LAG:
            found = _speed_marks(speeds, roots, keep, colour)
            marks += found.get("series", [])
            out["arrows"] += found.get("arrows", [])
            out["notes"] += found.get("notes", [])
    out["series"] += marks  # the dots over every branch
    return out


def _locus_axes(results: Results, eigenvalues: Any) -> tuple[pl.Axis, pl.Axis]:
    """The axes of a locus, limited to the oscillatory roots (lag roots lie far to the
    left), with σ in 1/s on top and f in Hz on the right."""
    finite = eigenvalues[np.isfinite(eigenvalues)]
    osc = finite[np.abs(finite.imag) > md.REAL_ROOT]
    x_range: tuple[float | None, float | None] = (None, None)
    y_range: tuple[float | None, float | None] = (None, None)
    if osc.size:
        left = float(np.min(osc.real))
        right = max(float(np.max(osc.real)), 0.05)
        span = right - left
        x_range = (left - 0.1 * span, right + 0.1 * span)
        y_range = (0.0, 1.1 * float(np.max(osc.imag)))
    w = results.scales.pitch_frequency
    x = pl.Axis("Re λ / ω_α (growth rate)", *x_range, secondary="σ, 1/s", factor=w)
    y = pl.Axis("Im λ / ω_α", *y_range, secondary="f, Hz", factor=w / (2 * math.pi))
    return x, y


def _locus_plot(
    branches: list[dict[str, list[Any]]],
    axes: tuple[pl.Axis, pl.Axis],
    title: str,
    width: float,
    extra: Sequence[pl.Series] = (),
    entries: Sequence[pl.LegendEntry] = (),
    legend_title: str | None = None,
) -> pl.Plot:
    series = [s for b in branches for s in b["series"]]
    panel = pl.Panel(
        (*series, *extra),
        *axes,
        title=title,
        rules=(pl.Rule(0.0, "x", "#000000", 0.7),),
        notes=tuple(n for b in branches for n in b["notes"]),
        arrows=tuple(a for b in branches for a in b["arrows"]),
        legend=pl.Legend(
            "outside right",
            legend_title,
            (*(e for b in branches for e in b["entries"]), *entries),
        ),
    )
    return pl.Plot((panel,), width=width, height=360.0)


def root_locus(results: Results) -> Figure:
    """The open-loop root locus (upper half plane), coloured as in V-g and V-f."""
    ol = results.open_loop
    names = open_loop_names(results)
    branches = [_locus_panel(ol.locus.eigenvalues, names, 1.4, "solid", "", ol.locus.speeds)]
    extra, entries = [], []
    if ol.flutter is not None and ol.flutter.flutter is not None:
        root = ol.flutter.flutter.eigenvalue
        extra.append(_marker(root.real, abs(root.imag), "*", FLUTTER_COLOUR, 13.0))
        entries.append(pl.LegendEntry("flutter", FLUTTER_COLOUR, marker="*", size=10.0, line=False))
    speeds = ol.locus.speeds
    title = f"open-loop root locus, V̄ from {speeds[0]:g} to {speeds[-1]:g} ({_mach_text(results)})"
    plot = _locus_plot(
        branches, _locus_axes(results, ol.locus.eigenvalues), title, 720.0, extra, entries, "modes"
    )
    return Figure(
        "root-locus",
        "Root locus",
        "Eigenvalues of the aeroelastic system as V̄ grows (upper half plane): the arrows "
        "point the way V̄ grows, the labelled dots mark V̄ along each mode; the flutter root "
        "crosses Re λ = 0.",
        plot=plot,
    )


def closed_loop_locus(results: Results) -> Figure | None:
    """Root locus with control (solid) over the open loop's (faint), same mode colours."""
    if not results.closed_loop_loci:
        return None
    ol = results.open_loop
    names = open_loop_names(results)
    closed = results.closed_loop_loci[0]
    branches = [_locus_panel(ol.locus.eigenvalues, names, 1.2, "dot", " (no control)")]
    if closed.eigenvalues.shape == ol.locus.eigenvalues.shape:
        closed_names = md.match_columns(closed.eigenvalues, ol.locus.eigenvalues, names)
    else:
        closed_names = md.ModeNames((md.LAG,) * closed.eigenvalues.shape[1], names.structural)
    branches.append(
        _locus_panel(closed.eigenvalues, closed_names, 1.8, "solid", " (LQR)", closed.speeds)
    )
    both = np.concatenate([ol.locus.eigenvalues.ravel(), closed.eigenvalues.ravel()])
    plot = _locus_plot(
        branches,
        _locus_axes(results, both),
        "root locus with control (solid) and without (dotted)",
        792.0,
    )
    return Figure(
        "closed-loop-locus",
        "Root locus with and without control",
        "Eigenvalues of A − BK (solid; arrows the way V̄ grows, labelled dots mark V̄) and A "
        "(dotted) over the stability interval; the gain is designed at each speed (or at the "
        "controller's design speed).",
        plot=plot,
    )


def rfa_fit(results: Results) -> Figure:
    """Each element of Q(ik): the tabulated aerodynamics (markers) against the RFA (lines)."""
    rfa = results.open_loop.rfa
    k = np.asarray(rfa.reduced_frequencies)
    exact = np.asarray(rfa.exact)
    n = exact.shape[1]
    fine = np.linspace(0.0, float(k.max()), 200)
    fit = rfa.evaluate(1j * fine)
    rows = ("−C_l", "2C_m", "2C_h")
    cols = ("ξ", "α", "β")
    re, im = MODE_COLOURS[0], MODE_COLOURS[1]
    legend = (
        pl.LegendEntry("Re, table", re, marker="o", size=3.0, line=False),
        pl.LegendEntry("Im, table", im, marker="s", size=3.0, line=False),
        pl.LegendEntry("Re, RFA", re),
        pl.LegendEntry("Im, RFA", im),
    )
    panels = []
    for i in range(n):
        for j in range(n):
            error = float(rfa.fit_error[i, j])  # RMS relative: ‖fit − Q‖₂/‖Q‖₂
            series = (
                pl.Series(k, exact[:, i, j].real, re, marker="o", size=3.0, line=False,
                          label="Re, table"),
                pl.Series(k, exact[:, i, j].imag, im, marker="s", size=3.0, line=False,
                          label="Im, table"),
                pl.Series(fine, fit[:, i, j].real, re, label="Re, RFA"),
                pl.Series(fine, fit[:, i, j].imag, im, label="Im, RFA"),
            )  # fmt: skip
            bottom = i == n - 1
            panels.append(
                pl.Panel(
                    series,
                    pl.Axis("k = ωb/V" if bottom else "", ticks=bottom),
                    pl.Axis(f"Q {rows[i]}/{cols[j]}"),
                    title=f"Q[{rows[i]}, {cols[j]}]  (error {error:.1e})",
                    title_size=8.0,
                )
            )
    mach = results.open_loop.locus_mach
    title = (
        f"{rfa.kind} approximation ({len(rfa.lags)} lags, {rfa.n_lag_states} aerodynamic "
        "states) against the tabulated aerodynamics"
        + (f" (M = {mach:.3f})" if _mach_dependent(results) else "")
    )
    plot = pl.Plot(
        tuple(panels), rows=n, cols=n, width=648.0, height=72.0 * (2.3 * n + 0.6),
        title=title, font_size=8.0, legend=pl.Legend(entries=legend, columns=4),
    )  # fmt: skip
    return Figure(
        "rfa-fit",
        "RFA fit per element",
        "Generalised aerodynamic loads Q(ik) (rows −C_l, 2C_m, 2C_h; columns ξ, α, β): "
        "markers are the tabulated values the fit was made to, lines the rational "
        "approximation (the case's: Roger or minimum-state); the error is each element's "
        "relative RMS error ‖fit − Q‖₂/‖Q‖₂ on the fit grid.",
        plot=plot,
    )
