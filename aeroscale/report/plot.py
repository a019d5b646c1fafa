"""Figures as data: a small declarative plot model (docs/report.md, "The figure model").

A figure builder (``aeroscale/report/*_figures.py``) returns a :class:`Plot`: panels on a
grid, each with its axes, series, limit lines, shaded spans, annotations and legend. Two
back-ends draw it: :mod:`aeroscale.report.svg` (the page: a fixed, computed layout, no
matplotlib) and :mod:`aeroscale.report.mpl` (``aeroscale run --figures``: PNG and SVG files
through matplotlib). Everything here is plain data; the axis ranges and ticks both back-ends
draw are computed once, here (:func:`limits`, :func:`nice_ticks`).

Sizes are in points (1/72 in): a figure 576 wide is 8 in, as matplotlib's were.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

Dash = Literal["solid", "dash", "dot", "dashdot"]
Marker = Literal["o", "s", "*", "D", "^", "v", ".", "+"]
Scale = Literal["linear", "log"]
#: Where a panel's legend goes: a corner inside the axes, or outside to the right.
LegendPlace = Literal["upper left", "upper right", "lower left", "lower right", "outside right"]

#: Fraction of the data range added on each side of an automatic axis range.
MARGIN = 0.05
#: The largest float: an automatic range stops there (data near it, a diverged run, still
#: gives finite limits); a log range stops at 10^±LOG_BOUND or the data, whichever is wider.
BIGGEST = sys.float_info.max
LOG_BOUND = 308


@dataclass(frozen=True)
class Series:
    """A line, markers, or both, through ``(x[i], y[i])``; a non-finite value breaks the line.

    ``width`` is the line width and ``size`` the marker size, in points; ``clip=False`` lets
    markers at the axes' edge show whole (a point on the axis itself).
    """

    x: np.ndarray
    y: np.ndarray
    colour: str
    width: float = 1.0
    dash: Dash = "solid"
    marker: Marker | None = None
    size: float = 4.0
    hollow: bool = False
    line: bool = True
    label: str | None = None
    opacity: float = 1.0
    clip: bool = True


@dataclass(frozen=True)
class Rule:
    """A horizontal (``axis="y"``: y = value) or vertical (``axis="x"``) line across a panel."""

    value: float
    axis: Literal["x", "y"] = "y"
    colour: str = "#000000"
    width: float = 0.8
    dash: Dash = "solid"
    label: str | None = None


@dataclass(frozen=True)
class Span:
    """A shaded band ``x0 ≤ x ≤ x1`` between the axes fractions ``y0`` and ``y1`` of a panel."""

    x0: float
    x1: float
    y0: float = 0.0
    y1: float = 1.0
    colour: str = "#000000"
    opacity: float = 1.0


@dataclass(frozen=True)
class Note:
    """Text at a point: ``coords="data"`` (x, y in data units) or ``"axes"`` (fractions).

    ``offset`` moves the text by points (x right, y up); ``box`` draws a rounded white box
    in the text's colour around it; ``arrow_to`` (data units) draws an arrow from the text to
    that point. ``anchor`` is the horizontal alignment, ``valign`` the vertical one. Lines
    are separated by ``\\n``.
    """

    x: float
    y: float
    text: str
    coords: Literal["data", "axes"] = "data"
    colour: str = "#000000"
    size: float = 8.0
    anchor: Literal["start", "middle", "end"] = "start"
    valign: Literal["top", "middle", "baseline"] = "baseline"
    offset: tuple[float, float] = (0.0, 0.0)
    box: bool = False
    arrow_to: tuple[float, float] | None = None


@dataclass(frozen=True)
class Arrow:
    """An arrow head along a curve, from ``start`` to ``end`` (data units)."""

    start: tuple[float, float]
    end: tuple[float, float]
    colour: str
    size: float = 7.0


@dataclass(frozen=True)
class Axis:
    """One axis of a panel: label, range (``None``: from the data with a 5 % margin; either
    end may be fixed alone), scale, and a secondary axis of the same range times ``factor``
    (``secondary`` its label; V in m/s on top of V̄, f in Hz on the right of ω/ω_α)."""

    label: str = ""
    low: float | None = None
    high: float | None = None
    scale: Scale = "linear"
    secondary: str | None = None
    factor: float = 1.0
    ticks: bool = True


@dataclass(frozen=True)
class LegendEntry:
    """A legend line: the look of a series (line, marker or both) and its text."""

    label: str
    colour: str
    width: float = 1.0
    dash: Dash = "solid"
    marker: Marker | None = None
    size: float = 4.0
    hollow: bool = False
    line: bool = True


@dataclass(frozen=True)
class Legend:
    """A legend: ``entries`` (``None``: the panel's labelled series and rules, in order)."""

    place: LegendPlace = "upper left"
    title: str | None = None
    entries: tuple[LegendEntry, ...] | None = None
    columns: int = 1
    size: float = 8.0


@dataclass(frozen=True)
class Panel:
    """One axes of a figure."""

    series: tuple[Series, ...] = ()
    x: Axis = field(default_factory=Axis)
    y: Axis = field(default_factory=Axis)
    title: str = ""
    title_size: float = 9.0
    rules: tuple[Rule, ...] = ()
    spans: tuple[Span, ...] = ()
    notes: tuple[Note, ...] = ()
    arrows: tuple[Arrow, ...] = ()
    legend: Legend | None = None
    equal: bool = False
    grid: bool = True


@dataclass(frozen=True)
class Plot:
    """A figure: ``panels`` row by row on a ``rows`` × ``cols`` grid, ``width`` × ``height``
    points, a title and an optional legend of the whole figure under it (``legend`` entries
    laid out in ``legend.columns``)."""

    panels: tuple[Panel, ...]
    rows: int = 1
    cols: int = 1
    width: float = 576.0
    height: float = 432.0
    title: str = ""
    title_size: float = 10.0
    legend: Legend | None = None
    font_size: float = 9.0

    def __post_init__(self) -> None:
        if len(self.panels) != self.rows * self.cols:
            raise ValueError(f"{len(self.panels)} panels on a {self.rows} × {self.cols} grid")


def entry_of(item: Series | Rule) -> LegendEntry | None:
    """The legend entry of a labelled series or rule (``None`` without a label)."""
    if item.label is None:
        return None
    if isinstance(item, Rule):
        return LegendEntry(item.label, item.colour, item.width, item.dash)
    return LegendEntry(
        item.label, item.colour, item.width, item.dash, item.marker, item.size, item.hollow,
        item.line,
    )  # fmt: skip


def legend_entries(panel: Panel, legend: Legend) -> tuple[LegendEntry, ...]:
    if legend.entries is not None:
        return legend.entries
    items: list[Series | Rule] = [*panel.series, *panel.rules]
    found = (entry_of(item) for item in items)
    return tuple(e for e in found if e is not None)


def _finite_range(arrays: Sequence[np.ndarray], log: bool) -> tuple[float, float] | None:
    low, high = math.inf, -math.inf
    for a in arrays:
        a = np.asarray(a, dtype=float)
        a = a[np.isfinite(a) & (a > 0)] if log else a[np.isfinite(a)]
        if a.size:
            low, high = min(low, float(a.min())), max(high, float(a.max()))
    return (low, high) if low <= high else None


def _axis_range(axis: Axis, data: tuple[float, float] | None) -> tuple[float, float]:
    log = axis.scale == "log"
    if data is None:
        data = (1.0, 10.0) if log else (0.0, 1.0)
    low, high = data
    if log:
        a, b = math.log10(low), math.log10(high)
        if a == b:
            a, b = a - 0.5, b + 0.5
        pad = MARGIN * (b - a)
        bottom, top = a - pad, b + pad
        low = 10**bottom if bottom > -LOG_BOUND else min(10.0**-LOG_BOUND, low)
        high = 10**top if top < LOG_BOUND else max(10.0**LOG_BOUND, high)
    else:
        if low == high:
            delta = abs(low) * 0.05 or 0.05
            low, high = low - delta, high + delta
        pad = MARGIN * (high - low)
        if not math.isfinite(pad):  # the span itself overflows
            pad = MARGIN * high - MARGIN * low
        low, high = max(low - pad, -BIGGEST), min(high + pad, BIGGEST)
    low = axis.low if axis.low is not None else low
    high = axis.high if axis.high is not None else high
    if not low < high:  # one end fixed beyond the data's other end
        high = low + (1.0 if not log else 10 * low)
    return low, high


def auto_range(arrays: Sequence[np.ndarray], scale: Scale = "linear") -> tuple[float, float]:
    """The automatic range of an axis over the finite values of ``arrays`` (5 % margin)."""
    return _axis_range(Axis(scale=scale), _finite_range(arrays, scale == "log"))


def limits(panel: Panel) -> tuple[tuple[float, float], tuple[float, float]]:
    """The drawn x and y ranges of a panel: each axis's fixed ends, the others from the
    finite data (series and rules) with a 5 % margin, as matplotlib's autoscaling."""
    xs = [s.x for s in panel.series] + [np.array([r.value]) for r in panel.rules if r.axis == "x"]
    ys = [s.y for s in panel.series] + [np.array([r.value]) for r in panel.rules if r.axis == "y"]
    xs += [np.array([s.x0, s.x1]) for s in panel.spans]
    x = _axis_range(panel.x, _finite_range(xs, panel.x.scale == "log"))
    y = _axis_range(panel.y, _finite_range(ys, panel.y.scale == "log"))
    return x, y


def nice_number(value: float, round_: bool) -> float:
    """Heckbert's nice number (docs/report.md, "The figure model and the SVG writer"): 1, 2,
    5 or 10 times a power of ten, nearest to ``value`` (``round_``) or not below it."""
    if value <= 0 or not math.isfinite(value):
        raise ValueError(f"nice_number of {value}")
    exponent = math.floor(math.log10(value))
    fraction = value / 10.0**exponent
    if round_:
        nice = 1.0 if fraction < 1.5 else 2.0 if fraction < 3.0 else 5.0 if fraction < 7.0 else 10.0
    else:
        nice = (
            1.0 if fraction <= 1.0 else 2.0 if fraction <= 2.0 else 5.0 if fraction <= 5.0 else 10.0
        )
    return nice * 10.0**exponent


def nice_ticks(low: float, high: float, count: int = 6) -> tuple[list[float], int]:
    """Ticks at a nice step inside ``[low, high]`` (about ``count`` of them: Heckbert's
    rounded step of the range over ``count − 1``, the multiples of it inside the range),
    and the decimals their labels need."""
    if not math.isfinite(high - low) or high <= low:  # also a span past the largest float
        return [], 0
    step = nice_number((high - low) / max(count - 1, 1), True)
    first = math.ceil(low / step - 1e-9) * step
    ticks = []
    i = 0
    while True:
        t = first + i * step
        if t > high + 1e-9 * step:
            break
        ticks.append(0.0 if abs(t) < 1e-12 * step else t)
        i += 1
    decimals = max(-math.floor(math.log10(step)), 0)
    return ticks, decimals


def log_ticks(low: float, high: float) -> list[float]:
    """The powers of ten inside ``[low, high]`` (every other one, or fewer, past eight)."""
    a, b = math.ceil(math.log10(low) - 1e-9), math.floor(math.log10(high) + 1e-9)
    step = max(1, math.ceil((b - a + 1) / 8))
    return [10.0**e for e in range(a, b + 1, step)]


def tick_label(value: float, decimals: int) -> str:
    """A tick label with a true minus sign (``−0.5``), fixed decimals, or ``1e-06`` style
    beyond 10⁵ and below 10⁻⁴."""
    if value != 0.0 and (abs(value) >= 1e5 or abs(value) < 1e-4):
        text = f"{value:.3g}"
    else:
        text = f"{value:.{decimals}f}"
    return text.replace("-", "−")


def ticks(low: float, high: float, scale: Scale = "linear") -> list[tuple[float, str]]:
    """The (value, label) ticks of an axis over ``[low, high]``."""
    if scale == "log":
        return [
            (t, tick_label(t, max(-math.floor(math.log10(t)), 0))) for t in log_ticks(low, high)
        ]
    values, decimals = nice_ticks(low, high)
    return [(t, tick_label(t, decimals)) for t in values]


def secondary_ticks(low: float, high: float, factor: float) -> list[tuple[float, str]]:
    """Ticks of a secondary axis (value × ``factor``), placed at the primary value."""
    a, b = sorted((low * factor, high * factor))
    values, decimals = nice_ticks(a, b)
    return [(t / factor, tick_label(t, decimals)) for t in values]


__all__ = [
    "Arrow",
    "Axis",
    "Legend",
    "LegendEntry",
    "Note",
    "Panel",
    "Plot",
    "Rule",
    "Series",
    "Span",
    "legend_entries",
    "limits",
    "nice_number",
    "nice_ticks",
    "secondary_ticks",
    "tick_label",
    "ticks",
]
