"""The time-history figures of a run's simulations: states, flap rate, hinge moment and power
against time with the actuator limits, and the Kalman estimates against the simulated states.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable
from typing import Any

import numpy as np

from aeroscale.report import plot as pl
from aeroscale.report.figure_base import DEG, LIMIT_COLOUR, RUN_COLOURS, Figure, _slug
from aeroscale.results import DOF_NAMES, DisplayLimits, Results

#: Buckets of the min/max envelope drawn for long time histories (see :func:`envelope`).
ENVELOPE_BUCKETS = 600
#: Height (axes fraction) of each run's saturation strip in the time histories.
SATURATION_STRIP = 0.035

# Saturation bits of TimeResponse.saturation (aeroscale.model.timeloop).
SAT_HINGE, SAT_DEFLECTION, SAT_RATE = 1, 2, 4


def _intervals(mask: Any, time: Any) -> list[tuple[float, float]]:
    """Contiguous [t_start, t_end) spans where ``mask`` is true (step-held samples)."""
    out = []
    padded = np.concatenate([[False], np.asarray(mask, dtype=bool), [False]])
    edges = np.flatnonzero(np.diff(padded.astype(int)))
    for start, stop in zip(edges[::2], edges[1::2], strict=True):
        out.append((float(time[start]), float(time[min(stop, len(time) - 1)])))
    return out


def envelope(time: Any, values: Any, buckets: int = ENVELOPE_BUCKETS) -> tuple[Any, Any]:
    """The samples to draw: each bucket's minimum and maximum in time order (peaks kept).

    A 5000-sample history drawn at figure width shows no more than this; the SVG is four
    times smaller and renders faster. Short histories are returned whole. The first
    minimum and first maximum of each bucket are kept (as ``np.argmin``/``np.argmax``
    choose), found for all buckets at once with ``reduceat``.
    """
    time, values = np.asarray(time), np.asarray(values)
    if time.size <= 2 * buckets:
        return time, values
    edges = np.linspace(0, time.size, buckets + 1).astype(int)
    starts = edges[:-1]
    if not np.isfinite(values).all():  # argmin's choice of a NaN, bucket by bucket
        keep = []
        for start, stop in itertools.pairwise(edges):
            chunk = values[start:stop]
            keep += [start + int(np.argmin(chunk)), start + int(np.argmax(chunk))]
        index = np.unique(np.asarray([0, *keep, time.size - 1]))
        return time[index], values[index]
    bucket = np.repeat(np.arange(buckets), np.diff(edges))
    position = np.arange(time.size)
    past = time.size  # larger than every index: not a candidate
    low = np.minimum.reduceat(values, starts)[bucket]
    high = np.maximum.reduceat(values, starts)[bucket]
    first_low = np.minimum.reduceat(np.where(values == low, position, past), starts)
    first_high = np.minimum.reduceat(np.where(values == high, position, past), starts)
    index = np.unique(np.concatenate([[0, time.size - 1], first_low, first_high]))
    return time[index], values[index]


def _simulation_groups(results: Results) -> dict[str, list[Any]]:
    groups: dict[str, list[Any]] = {}
    for sim in results.simulations:
        if hasattr(sim, "response"):
            groups.setdefault(sim.name, []).append(sim)
    return groups


def time_histories(results: Results) -> list[Figure]:
    """One figure per simulation: plunge, pitch, flap, flap rate, hinge moment and power
    against t̄ (t in s on top), one colour per speed ratio, limits dashed, saturated
    intervals shaded."""
    s = results.scales
    figures = []
    rate, moment, power = DEG * s.pitch_frequency, s.moment_per_span, s.power_per_span
    for name, runs in _simulation_groups(results).items():
        figures.append(_time_history(name, runs, DisplayLimits.of(runs[0]), s, rate, moment, power))
    return figures


def _limit_lines(limit: float | None) -> dict[str, Any]:
    """The dashed ±limit rules of a panel and their label."""
    if limit is None:
        return {}
    rules = tuple(pl.Rule(sign * limit, colour=LIMIT_COLOUR, width=0.9, dash="dash")
                  for sign in (1, -1))  # fmt: skip
    note = pl.Note(0.99, 0.97, f"limit ±{limit:.4g}", coords="axes", colour=LIMIT_COLOUR,
                   size=7.0, anchor="end", valign="top")  # fmt: skip
    return {"rules": rules, "notes": (note,)}


def _time_history(
    name: str,
    runs: list[Any],
    limits: DisplayLimits,
    s: Any,
    rate: float,
    moment: float,
    power: float,
) -> Figure:
    """The time-history figure of one simulation's runs."""
    panels: list[tuple[str, Callable[[Any], Any], float | None, int]] = [
        ("plunge h, mm", lambda r: r.plunge * s.semichord * 1000.0, None, 0),
        ("pitch α, deg", lambda r: r.pitch * DEG, None, 0),
        ("flap β, deg", lambda r: r.flap * DEG, limits.deflection, SAT_DEFLECTION),
        ("flap rate β̇, deg/s", lambda r: r.flap_rate * rate, limits.rate, SAT_RATE),
        (
            "hinge moment H, N·m/m",
            lambda r: r.hinge_moment * moment,
            limits.hinge_moment,
            SAT_HINGE,
        ),
        ("power P, W/m", lambda r: r.power * power, None, 0),
    ]
    built = []
    for index, (ylabel, series, limit, bit) in enumerate(panels):
        lines, spans = [], []
        for r, run in enumerate(runs):
            colour = RUN_COLOURS[r % len(RUN_COLOURS)]
            lines.append(pl.Series(*envelope(run.time, series(run)), colour, width=0.9))
            if bit:
                # a strip per run along the bottom: where this limit acted
                low = SATURATION_STRIP * r
                spans += [pl.Span(a, b, low, low + SATURATION_STRIP, colour)
                          for a, b in _intervals(run.saturation & bit, run.time)]  # fmt: skip
        bottom, top = index % 3 == 2, index % 3 == 0
        x = pl.Axis(
            "t̄ = ω_α t" if bottom else "", ticks=bottom,
            secondary="t, s" if top else None, factor=1.0 / s.pitch_frequency,
        )  # fmt: skip
        built.append(pl.Panel(tuple(lines), x, pl.Axis(ylabel), spans=tuple(spans),
                              **_limit_lines(limit)))  # fmt: skip
    entries = tuple(
        pl.LegendEntry(f"{_run_label(run)}: {run.outcome}", RUN_COLOURS[r % len(RUN_COLOURS)], 0.9)
        for r, run in enumerate(runs)
    )
    order = (0, 3, 1, 4, 2, 5)  # the panels of each column top to bottom, row by row
    plot = pl.Plot(
        tuple(built[i] for i in order), rows=3, cols=2, width=720.0, height=612.0,
        title=f"simulation {name}", legend=pl.Legend(entries=entries, columns=3, size=9.0),
    )  # fmt: skip
    return Figure(
        f"simulation-{_slug(name)}",
        f"Simulation {name}",
        "Time histories at each speed ratio; dashed grey lines are the actuator "
        "limits; the coloured strips along the bottom of the flap, flap-rate and "
        "hinge-moment panels mark where that limit acted (one strip per run, in its "
        "colour).",
        plot=plot,
    )


def kalman_estimates(results: Results) -> list[Figure]:
    """True states (solid) against the Kalman estimates (dashed), per observer simulation."""
    s = results.scales
    figures = []
    for name, runs in _simulation_groups(results).items():
        runs = [r for r in runs if r.response.estimates is not None]
        if not runs:
            continue
        dof = runs[0].dof
        surface = runs[0].surface_index
        if surface is None:
            surface = DOF_NAMES.index("flap")
        states = [
            ("plunge h, mm", 0, s.semichord * 1000.0),
            ("pitch α, deg", 1, DEG),
            ("flap β, deg", surface, DEG),
            ("flap rate β̇, deg/s", dof + surface, DEG * s.pitch_frequency),
        ]
        panels = []
        for p, (ylabel, index, factor) in enumerate(states):
            lines = []
            for r, run in enumerate(runs):
                colour = RUN_COLOURS[r % len(RUN_COLOURS)]
                true = run.response.states[:, index] * factor
                estimate = run.response.estimates[:, index] * factor
                lines.append(
                    pl.Series(*envelope(run.time, true), colour, label=f"{_run_label(run)} true")
                )
                lines.append(pl.Series(*envelope(run.time, estimate), colour, dash="dash",
                                       label="estimate"))  # fmt: skip
            bottom = p >= 2
            legend = pl.Legend(columns=2) if p == 0 else None
            x = pl.Axis("t̄ = ω_α t" if bottom else "", ticks=bottom)
            panels.append(pl.Panel(tuple(lines), x, pl.Axis(ylabel), legend=legend))
        plot = pl.Plot(
            tuple(panels), rows=2, cols=2, width=720.0, height=432.0,
            title=f"Kalman estimates (dashed) against the true states (solid): {name}",
        )  # fmt: skip
        figures.append(
            Figure(
                f"kalman-{_slug(name)}",
                f"Kalman estimates, {name}",
                "The observer's state estimates fed back to the controller, against the "
                "simulated states.",
                plot=plot,
            )
        )
    return figures


def _run_label(run: Any) -> str:
    if run.speed_ratio is not None:
        return f"V̄ = {run.speed:.4f} ({run.speed_ratio:g} V̄_F)"
    return f"V̄ = {run.speed:.4f}"
