"""A direct SVG writer for :class:`aeroscale.report.plot.Plot` figures (the report page).

Not delegated to matplotlib, for a measured reason (docs/report.md, "Cost"; docs/performance.md,
"The report from a stored folder"): drawing a stored run's ten figures with matplotlib cost
4–7 s of CPU, more than the run itself, and its floor (one draw per figure, no layout pass)
about 2.5 s, while the page's budget is 0.3× the run (about 1.5 s, imports and reading
included). matplotlib's cost is per artist (each tick three lines and a text, each text laid
out with font metrics, ``tight_layout`` drawing the figure once more); here the layout is
fixed and computed from character counts, and the text is left to the browser.

The layout: each panel's margins are sized from its longest tick label by character count
(:data:`CHAR_WIDTH` em a character) and its labels' line counts; the panels of a grid column
share their left and right margins and those of a row their top and bottom ones, so the axes
line up. Ticks are nice numbers (:func:`aeroscale.report.plot.nice_ticks`); each panel is
clipped to its axes (``clipPath``); lines are formatted with NumPy in one pass per series.
The bytes are deterministic: no date, ids from the ``ident`` the page gives the figure (its
index on the page and its name) and the panel's index.
"""

from __future__ import annotations

import itertools
import math
import unicodedata
from collections.abc import Sequence
from dataclasses import dataclass
from xml.sax.saxutils import escape

import numpy as np

from aeroscale.report import plot as pl

#: Mean advance of a character, in em, of the sans-serif faces a browser picks (DejaVu Sans
#: digits 0.64, Helvetica/Arial 0.56; a label of mixed text is narrower): a margin sized
#: with it fits the tick labels of any of them.
CHAR_WIDTH = 0.62
#: Tick length and the gaps around labels, points.
TICK, GAP = 3.5, 3.0
LINE = 1.25  # line height, em
FONT = '"DejaVu Sans", Helvetica, Arial, sans-serif'
GRID_COLOUR = "#dcdcdc"
DASHES = {"solid": None, "dash": (3.7, 1.6), "dot": (1.0, 1.65), "dashdot": (6.4, 1.6, 1.0, 1.6)}


def text_width(text: str, size: float) -> float:
    """Estimated width of a single line of ``text`` at ``size`` points (combining marks,
    such as the bar of V̄, take no room)."""
    n = sum(1 for c in text if not unicodedata.combining(c))
    return n * CHAR_WIDTH * size


def block_width(text: str, size: float) -> float:
    return max((text_width(line, size) for line in text.split("\n")), default=0.0)


def _lines(text: str) -> int:
    return text.count("\n") + 1 if text else 0


def colour(value: str) -> str:
    """A colour for SVG: ``#rrggbb`` as it is; a grey level ``"0.6"`` (matplotlib's
    notation) as ``#999999``."""
    if value.startswith("#"):
        return value
    level = round(float(value) * 255)
    return f"#{level:02x}{level:02x}{level:02x}"


def _num(v: float) -> str:
    text = f"{v:.2f}".rstrip("0").rstrip(".")
    return "0" if text == "-0" else text


def _dash(dash: pl.Dash, width: float) -> str:
    pattern = DASHES[dash]
    if pattern is None:
        return ""
    scale = max(width, 0.8)
    return f' stroke-dasharray="{",".join(_num(p * scale) for p in pattern)}"'


def _text(
    x: float,
    y: float,
    text: str,
    size: float,
    fill: str = "#000000",
    anchor: str = "start",
    valign: str = "baseline",
    rotate: bool = False,
    weight: str = "",
) -> str:
    """A ``<text>`` element; several lines as ``<tspan>``s. ``valign`` shifts by em
    fractions (no ``dominant-baseline``, which renderers treat differently)."""
    lines = text.split("\n")
    n = len(lines)
    shift = {"baseline": 0.0, "top": 0.8, "middle": 0.35 - 0.5 * LINE * (n - 1)}[valign]
    if valign == "baseline":
        # the last line on the baseline; a rotated label places its lines itself
        shift = 0.0 if rotate else -LINE * (n - 1)
    attrs = f'font-size="{_num(size)}"'
    if fill != "#000000":
        attrs += f' fill="{colour(fill)}"'
    if anchor != "start":
        attrs += f' text-anchor="{anchor}"'
    if weight:
        attrs += f' font-weight="{weight}"'
    if rotate:
        attrs += f' transform="rotate(-90 {_num(x)} {_num(y)})"'
    y0 = y + shift * size
    if n == 1:
        return f'<text x="{_num(x)}" y="{_num(y0)}" {attrs}>{escape(text)}</text>'
    spans = "".join(
        f'<tspan x="{_num(x)}" y="{_num(y0 + i * LINE * size)}">{escape(line)}</tspan>'
        for i, line in enumerate(lines)
    )
    return f"<text {attrs}>{spans}</text>"


@dataclass
class _Frame:
    """A panel's axes box (points, y down) and its data ranges."""

    x0: float
    y0: float
    x1: float
    y1: float
    xr: tuple[float, float]
    yr: tuple[float, float]
    xlog: bool
    ylog: bool

    def px(self, x: np.ndarray) -> np.ndarray:
        a, b = self.xr
        if self.xlog:
            with np.errstate(divide="ignore", invalid="ignore"):
                x = np.where(x > 0, np.log10(np.where(x > 0, x, 1.0)), np.nan)
            a, b = math.log10(a), math.log10(b)
        return self.x0 + _along(x, a, b, self.x1 - self.x0)

    def py(self, y: np.ndarray) -> np.ndarray:
        a, b = self.yr
        if self.ylog:
            with np.errstate(divide="ignore", invalid="ignore"):
                y = np.where(y > 0, np.log10(np.where(y > 0, y, 1.0)), np.nan)
            a, b = math.log10(a), math.log10(b)
        return self.y1 - _along(y, a, b, self.y1 - self.y0)

    def point(self, x: float, y: float) -> tuple[float, float]:
        return float(self.px(np.array([x]))[0]), float(self.py(np.array([y]))[0])


def _along(v: np.ndarray, a: float, b: float, length: float) -> np.ndarray:
    """Where ``v`` lies along a side ``length`` long spanning ``[a, b]``; a span past the
    largest float (a range near it, :func:`aeroscale.report.plot.limits`) is halved first."""
    if math.isfinite(b - a):
        return (v - a) * (length / (b - a))
    return (0.5 * v - 0.5 * a) * (length / (0.5 * b - 0.5 * a))


#: Beyond this many points outside the figure a coordinate is clamped (an unbounded value
#: would print as a long number; the clip path hides it anyway).
FAR = 1e5


def path_data(px: np.ndarray, py: np.ndarray) -> str:
    """SVG path data through the points, a new subpath after each non-finite one, formatted
    in one pass (``%`` on a repeated pattern) per subpath."""
    ok = np.isfinite(px) & np.isfinite(py)
    if not ok.any():
        return ""
    xy = np.column_stack([np.clip(px, -FAR, FAR), np.clip(py, -FAR, FAR)])
    starts = np.flatnonzero(ok & ~np.concatenate([[False], ok[:-1]]))
    stops = np.flatnonzero(ok & ~np.concatenate([ok[1:], [False]])) + 1
    parts = []
    for a, b in zip(starts.tolist(), stops.tolist(), strict=True):
        flat = np.round(xy[a:b], 2).ravel().tolist()
        parts.append("M" + ("%.2f %.2f " * (b - a)) % tuple(flat))
    return "".join(parts).replace(".00 ", " ").rstrip()


def _marker_shape(marker: pl.Marker, r: float) -> str:
    """A marker's path after ``M x y`` at its centre (relative commands)."""
    if marker in ("o", "."):
        r = r if marker == "o" else 0.5 * r
        arc = f"a{_num(r)} {_num(r)} 0 1 0"
        return f"m{_num(-r)} 0{arc} {_num(2 * r)} 0{arc} {_num(-2 * r)} 0z"
    if marker == "s":
        r *= 0.9
        return f"m{_num(-r)} {_num(-r)}h{_num(2 * r)}v{_num(2 * r)}h{_num(-2 * r)}z"
    if marker == "D":
        return f"m0 {_num(-r)}l{_num(r)} {_num(r)}l{_num(-r)} {_num(r)}l{_num(-r)} {_num(-r)}z"
    if marker in ("^", "v"):
        s = -1.0 if marker == "^" else 1.0
        return f"m0 {_num(s * r)}l{_num(0.866 * r)} {_num(-s * 1.5 * r)}h{_num(-1.732 * r)}z"
    if marker == "+":
        return f"m{_num(-r)} 0h{_num(2 * r)}m{_num(-r)} {_num(-r)}v{_num(2 * r)}"
    # "*": a five-pointed star, inner radius 0.38 r
    points = []
    for i in range(10):
        rad = r if i % 2 == 0 else 0.38 * r
        angle = math.pi / 2 + i * math.pi / 5
        points.append((rad * math.cos(angle), -rad * math.sin(angle)))
    rel = [points[0]] + [(b[0] - a[0], b[1] - a[1]) for a, b in itertools.pairwise(points)]
    return (
        f"m{_num(rel[0][0])} {_num(rel[0][1])}"
        + "".join(f"l{_num(dx)} {_num(dy)}" for dx, dy in rel[1:])
        + "z"
    )


def marker_data(px: np.ndarray, py: np.ndarray, marker: pl.Marker, size: float) -> str:
    ok = np.isfinite(px) & np.isfinite(py)
    if not ok.any():
        return ""
    shape = _marker_shape(marker, 0.5 * size).replace("%", "%%")
    flat = np.round(np.column_stack([px[ok], py[ok]]), 2).ravel().tolist()
    return (("M%.2f %.2f" + shape) * int(ok.sum())) % tuple(flat)


def _stroke(colour_: str, width: float, dash: pl.Dash, opacity: float = 1.0) -> str:
    text = f'fill="none" stroke="{colour(colour_)}" stroke-width="{_num(width)}"'
    text += _dash(dash, width)
    if opacity < 1.0:
        text += f' stroke-opacity="{_num(opacity)}"'
    return text


def _series(frame: _Frame, s: pl.Series) -> list[str]:
    px, py = frame.px(np.asarray(s.x, dtype=float)), frame.py(np.asarray(s.y, dtype=float))
    out = []
    if s.line and px.size > 1:
        d = path_data(px, py)
        if d:
            out.append(f'<path d="{d}" {_stroke(s.colour, s.width, s.dash, s.opacity)} '
                       'stroke-linejoin="round"/>')  # fmt: skip
    if s.marker is not None:
        d = marker_data(px, py, s.marker, s.size)
        if d:
            c = colour(s.colour)
            if s.marker == "+":
                paint = f'fill="none" stroke="{c}" stroke-width="{_num(max(s.width, 1.5))}"'
            elif s.hollow:
                paint = f'fill="#ffffff" stroke="{c}" stroke-width="1"'
            else:
                paint = f'fill="{c}" stroke="{c}" stroke-width="0.5"'
            if s.opacity < 1.0:
                paint += f' opacity="{_num(s.opacity)}"'
            out.append(f'<path d="{d}" {paint}/>')
    return out


def _arrow_head(x: float, y: float, dx: float, dy: float, size: float, fill: str) -> str:
    """A filled head with its tip at (x, y), pointing along (dx, dy)."""
    norm = math.hypot(dx, dy) or 1.0
    ux, uy = dx / norm, dy / norm
    bx, by = x - ux * size, y - uy * size
    w = 0.38 * size
    pts = [(x, y), (bx - uy * w, by + ux * w), (bx + uy * w, by - ux * w)]
    d = "M" + " ".join(f"{_num(a)} {_num(b)}" for a, b in pts) + "z"
    return f'<path d="{d}" fill="{colour(fill)}"/>'


# ---- layout ---------------------------------------------------------------------------


@dataclass
class _Margins:
    left: float
    right: float
    top: float
    bottom: float


def _tick_chars(values: Sequence[tuple[float, str]]) -> float:
    return max((len(label) for _, label in values), default=0)


def _panel_ticks(panel: pl.Panel) -> dict[str, list[tuple[float, str]]]:
    (x0, x1), (y0, y1) = pl.limits(panel)
    out: dict[str, list[tuple[float, str]]] = {
        "x": pl.ticks(x0, x1, panel.x.scale),
        "y": pl.ticks(y0, y1, panel.y.scale),
    }
    out["top"] = pl.secondary_ticks(x0, x1, panel.x.factor) if panel.x.secondary else []
    out["right"] = pl.secondary_ticks(y0, y1, panel.y.factor) if panel.y.secondary else []
    return out


def _legend_size(entries: Sequence[pl.LegendEntry], legend: pl.Legend) -> tuple[float, float]:
    size = legend.size
    columns = max(1, min(legend.columns, len(entries)))
    rows = math.ceil(len(entries) / columns)
    text = max((text_width(e.label, size) for e in entries), default=0.0)
    width = columns * (22.0 + text + 8.0) + 6.0
    if legend.title:
        width = max(width, text_width(legend.title, size) + 12.0)
    height = (rows + (1 if legend.title else 0)) * LINE * size + 6.0
    return width, height


def _right_axis(panel: pl.Panel, ticks: list[tuple[float, str]], font: float) -> float:
    """The width the secondary y axis takes right of the axes (ticks, labels, its label)."""
    if not panel.y.secondary:
        return 0.0
    return TICK + GAP + _tick_chars(ticks) * CHAR_WIDTH * 0.9 * font + GAP + LINE * font


def _margins(panel: pl.Panel, ticks: dict[str, list[tuple[float, str]]], font: float) -> _Margins:
    tick_font = 0.9 * font
    left = GAP + TICK + GAP
    if panel.y.ticks:
        left += _tick_chars(ticks["y"]) * CHAR_WIDTH * tick_font
    left += _lines(panel.y.label) * LINE * font + GAP
    bottom = TICK + GAP
    if panel.x.ticks:
        bottom += LINE * tick_font
    bottom += _lines(panel.x.label) * LINE * font + GAP
    top = GAP + (_lines(panel.title) * LINE * panel.title_size + GAP if panel.title else 0.0)
    if panel.x.secondary:
        top += TICK + GAP + LINE * tick_font + LINE * font + GAP
    right = _right_axis(panel, ticks["right"], font)
    if panel.legend is not None and panel.legend.place == "outside right":
        entries = pl.legend_entries(panel, panel.legend)
        right += 2 * GAP + _legend_size(entries, panel.legend)[0]
    right = max(right + GAP, 0.8 * font)
    return _Margins(left, right, top, bottom)


def layout(plot: pl.Plot) -> tuple[list[tuple[float, float, float, float]], float]:
    """Each panel's axes box ``(x0, y0, x1, y1)`` in points (y down), and the height of the
    band above the grid (title and figure legend)."""
    font = plot.font_size
    head = GAP
    if plot.title:
        head += _lines(plot.title) * LINE * plot.title_size + GAP
    if plot.legend is not None and plot.legend.entries:
        head += _legend_size(plot.legend.entries, plot.legend)[1] + GAP
    margins = [_margins(p, _panel_ticks(p), font) for p in plot.panels]
    cell_w = plot.width / plot.cols
    cell_h = (plot.height - head) / plot.rows
    boxes = []
    for index in range(len(plot.panels)):
        row, col = divmod(index, plot.cols)
        column = [margins[r * plot.cols + col] for r in range(plot.rows)]
        line = [margins[row * plot.cols + c] for c in range(plot.cols)]
        left = max(m.left for m in column)
        right = max(m.right for m in column)
        top = max(m.top for m in line)
        bottom = max(m.bottom for m in line)
        x0 = col * cell_w + left
        y0 = head + row * cell_h + top
        boxes.append((x0, y0, (col + 1) * cell_w - right, head + (row + 1) * cell_h - bottom))
    return boxes, head


def _equal(
    box: tuple[float, float, float, float], xr: tuple[float, float], yr: tuple[float, float]
) -> tuple[tuple[float, float], tuple[float, float]]:
    """Widen one range so that a unit is as long on both axes (the box keeps its size)."""
    w, h = box[2] - box[0], box[3] - box[1]
    sx, sy = (xr[1] - xr[0]) / w, (yr[1] - yr[0]) / h
    if sx > sy:
        mid, half = 0.5 * (yr[0] + yr[1]), 0.5 * sx * h
        return xr, (mid - half, mid + half)
    mid, half = 0.5 * (xr[0] + xr[1]), 0.5 * sy * w
    return (mid - half, mid + half), yr


# ---- drawing --------------------------------------------------------------------------


def _legend(
    x: float,
    y: float,
    entries: Sequence[pl.LegendEntry],
    legend: pl.Legend,
    box: bool = True,
) -> list[str]:
    """A legend with its top-left corner at (x, y)."""
    size = legend.size
    width, height = _legend_size(entries, legend)
    out = []
    if box:
        out.append(
            f'<rect x="{_num(x)}" y="{_num(y)}" width="{_num(width)}" height="{_num(height)}" '
            'rx="2" fill="#ffffff" fill-opacity="0.85" stroke="#cccccc" stroke-width="0.6"/>'
        )
    cy = y + 3.0 + 0.5 * LINE * size
    if legend.title:
        out.append(_text(x + 0.5 * width, cy, legend.title, size, anchor="middle", valign="middle"))
        cy += LINE * size
    columns = max(1, min(legend.columns, len(entries)))
    column_width = (width - 6.0) / columns
    for i, e in enumerate(entries):
        row, col = divmod(i, columns)
        ex, ey = x + 5.0 + col * column_width, cy + row * LINE * size
        if e.line:
            out.append(
                f'<path d="M{_num(ex)} {_num(ey)}h18" '
                f"{_stroke(e.colour, min(e.width, 2.5), e.dash)}/>"
            )
        if e.marker is not None:
            d = marker_data(np.array([ex + 9.0]), np.array([ey]), e.marker, min(e.size, 10.0))
            c = colour(e.colour)
            paint = (f'fill="none" stroke="{c}" stroke-width="1.5"' if e.marker == "+" else
                     f'fill="#ffffff" stroke="{c}"' if e.hollow else f'fill="{c}"')  # fmt: skip
            out.append(f'<path d="{d}" {paint}/>')
        out.append(_text(ex + 22.0, ey, e.label, size, valign="middle"))
    return out


def _legend_corner(frame: _Frame, width: float, height: float, place: str) -> tuple[float, float]:
    inset = 4.0
    if place == "outside right":
        return frame.x1 + 2 * GAP, frame.y0
    x = frame.x0 + inset if "left" in place else frame.x1 - inset - width
    y = frame.y0 + inset if "upper" in place else frame.y1 - inset - height
    return x, y


def _note(frame: _Frame, note: pl.Note) -> list[str]:
    if note.coords == "axes":
        x = frame.x0 + note.x * (frame.x1 - frame.x0)
        y = frame.y1 - note.y * (frame.y1 - frame.y0)
    else:
        x, y = frame.point(note.x, note.y)
    x, y = x + note.offset[0], y - note.offset[1]
    out = []
    n = _lines(note.text)
    width, height = block_width(note.text, note.size), n * LINE * note.size
    left = {"start": x, "middle": x - 0.5 * width, "end": x - width}[note.anchor]
    top = {
        "top": y,
        "middle": y - 0.5 * height,
        "baseline": y - height + 0.3 * note.size,
    }[note.valign]
    pad = 3.0
    rect = (left - pad, top - pad, left + width + pad, top + height + pad)
    if note.arrow_to is not None:
        tx, ty = frame.point(*note.arrow_to)
        sx = min(max(tx, rect[0]), rect[2])
        sy = min(max(ty, rect[1]), rect[3])
        if math.isfinite(tx) and math.isfinite(ty) and math.hypot(tx - sx, ty - sy) > 6.0:
            out.append(
                f'<path d="M{_num(sx)} {_num(sy)}L{_num(tx)} {_num(ty)}" '
                f"{_stroke(note.colour, 0.8, 'solid')}/>"
            )
            out.append(_arrow_head(tx, ty, tx - sx, ty - sy, 6.0, note.colour))
    if note.box:
        out.append(
            f'<rect x="{_num(rect[0])}" y="{_num(rect[1])}" width="{_num(rect[2] - rect[0])}" '
            f'height="{_num(rect[3] - rect[1])}" rx="3" fill="#ffffff" fill-opacity="0.9" '
            f'stroke="{colour(note.colour)}" stroke-width="0.8"/>'
        )
    out.append(_text(x, y, note.text, note.size, note.colour, note.anchor, note.valign))
    return out


Ticks = dict[str, list[tuple[float, str]]]


def _panel(
    plot: pl.Plot, panel: pl.Panel, box: tuple[float, float, float, float], clip_id: str
) -> list[str]:
    """A panel: its axes' background and grid, the clipped data, the axes' frame, ticks and
    labels, then the notes and the legend."""
    xr, yr = pl.limits(panel)
    if panel.equal:
        xr, yr = _equal(box, xr, yr)
    frame = _Frame(*box, xr, yr, panel.x.scale == "log", panel.y.scale == "log")
    ticks = {
        "x": pl.ticks(*xr, panel.x.scale),
        "y": pl.ticks(*yr, panel.y.scale),
        "top": pl.secondary_ticks(*xr, panel.x.factor) if panel.x.secondary else [],
        "right": pl.secondary_ticks(*yr, panel.y.factor) if panel.y.secondary else [],
    }
    at = {
        key: [(float((frame.px if key in ("x", "top") else frame.py)(np.array([v]))[0]), label)
              for v, label in values]
        for key, values in ticks.items()
    }  # fmt: skip
    out = _panel_background(panel, box, clip_id, at)
    out += _panel_data(panel, frame, clip_id)
    out += _panel_axes(plot, panel, box, ticks, at)
    for note in panel.notes:
        out += _note(frame, note)
    if panel.legend is not None:
        entries = pl.legend_entries(panel, panel.legend)
        if entries:
            width, height = _legend_size(entries, panel.legend)
            lx, ly = _legend_corner(frame, width, height, panel.legend.place)
            if panel.legend.place == "outside right":
                lx += _right_axis(panel, ticks["right"], plot.font_size)
            out += _legend(lx, ly, entries, panel.legend)
    return out


def _panel_background(
    panel: pl.Panel, box: tuple[float, float, float, float], clip_id: str, at: Ticks
) -> list[str]:
    """The clip path of the axes, their white background and the grid at the ticks."""
    x0, y0, x1, y1 = box
    w, h = x1 - x0, y1 - y0
    out = [
        f'<clipPath id="{clip_id}"><rect x="{_num(x0)}" y="{_num(y0)}" width="{_num(w)}" '
        f'height="{_num(h)}"/></clipPath>',
        f'<rect x="{_num(x0)}" y="{_num(y0)}" width="{_num(w)}" height="{_num(h)}" '
        'fill="#ffffff"/>',
    ]
    if panel.grid:
        d = "".join(f"M{_num(px)} {_num(y0)}V{_num(y1)}" for px, _ in at["x"])
        d += "".join(f"M{_num(x0)} {_num(py)}H{_num(x1)}" for py, _ in at["y"])
        if d:
            out.append(f'<path d="{d}" fill="none" stroke="{GRID_COLOUR}" stroke-width="0.6"/>')
    return out


def _panel_data(panel: pl.Panel, frame: _Frame, clip_id: str) -> list[str]:
    """Spans, rules, series and arrows clipped to the axes, then the unclipped series."""
    x0, y0, x1, y1 = frame.x0, frame.y0, frame.x1, frame.y1
    h = y1 - y0
    body = [f'<g clip-path="url(#{clip_id})">']
    for span in panel.spans:
        a, b = frame.px(np.array([span.x0, span.x1]))
        top, bottom = y1 - span.y1 * h, y1 - span.y0 * h
        opacity = f' fill-opacity="{_num(span.opacity)}"' if span.opacity < 1 else ""
        body.append(
            f'<rect x="{_num(min(a, b))}" y="{_num(top)}" width="{_num(max(abs(b - a), 0.6))}" '
            f'height="{_num(bottom - top)}" fill="{colour(span.colour)}"{opacity}/>'
        )
    for rule in panel.rules:
        if rule.axis == "y":
            v = float(frame.py(np.array([rule.value]))[0])
            d = f"M{_num(x0)} {_num(v)}H{_num(x1)}"
        else:
            v = float(frame.px(np.array([rule.value]))[0])
            d = f"M{_num(v)} {_num(y0)}V{_num(y1)}"
        if math.isfinite(v):
            body.append(f'<path d="{d}" {_stroke(rule.colour, rule.width, rule.dash)}/>')
    unclipped: list[str] = []
    for s in panel.series:
        (body if s.clip else unclipped).extend(_series(frame, s))
    for arrow in panel.arrows:
        (ax, ay), (bx, by) = frame.point(*arrow.start), frame.point(*arrow.end)
        if all(map(math.isfinite, (ax, ay, bx, by))) and (ax, ay) != (bx, by):
            body.append(_arrow_head(bx, by, bx - ax, by - ay, arrow.size, arrow.colour))
    body.append("</g>")
    return body + unclipped


def _panel_axes(
    plot: pl.Plot,
    panel: pl.Panel,
    box: tuple[float, float, float, float],
    ticks: Ticks,
    at: Ticks,
) -> list[str]:
    """The axes' frame, tick marks and labels, the axis labels and the panel's title."""
    font = plot.font_size
    tick_font = 0.9 * font
    x0, y0, x1, y1 = box
    out = [
        f'<rect x="{_num(x0)}" y="{_num(y0)}" width="{_num(x1 - x0)}" height="{_num(y1 - y0)}" '
        'fill="none" stroke="#000000" stroke-width="0.8"/>'
    ]
    d = "".join(f"M{_num(px)} {_num(y1)}v{TICK}" for px, _ in at["x"])
    d += "".join(f"M{_num(x0)} {_num(py)}h{-TICK}" for py, _ in at["y"])
    d += "".join(f"M{_num(px)} {_num(y0)}v{-TICK}" for px, _ in at["top"])
    d += "".join(f"M{_num(x1)} {_num(py)}h{TICK}" for py, _ in at["right"])
    if d:
        out.append(f'<path d="{d}" fill="none" stroke="#000000" stroke-width="0.8"/>')
    if panel.x.ticks:
        for px, label in at["x"]:
            out.append(_text(px, y1 + TICK + GAP, label, tick_font, anchor="middle", valign="top"))
    left_text = x0 - TICK - GAP
    if panel.y.ticks:
        for py, label in at["y"]:
            out.append(_text(left_text, py, label, tick_font, anchor="end", valign="middle"))
    for px, label in at["top"]:
        out.append(_text(px, y0 - TICK - GAP, label, tick_font, anchor="middle"))
    for py, label in at["right"]:
        out.append(_text(x1 + TICK + GAP, py, label, tick_font, valign="middle"))
    if panel.x.label:
        y = y1 + TICK + GAP + (LINE * tick_font if panel.x.ticks else 0.0)
        out.append(_text(0.5 * (x0 + x1), y, panel.x.label, font, anchor="middle", valign="top"))
    if panel.y.label:
        chars = _tick_chars(ticks["y"]) if panel.y.ticks else 0
        x = left_text - chars * CHAR_WIDTH * tick_font - GAP - 0.2 * font
        x -= (_lines(panel.y.label) - 1) * LINE * font
        out.append(_text(x, 0.5 * (y0 + y1), panel.y.label, font, anchor="middle", rotate=True))
    top = y0 - GAP
    if panel.x.secondary:
        top = y0 - TICK - GAP - LINE * tick_font
        out.append(_text(0.5 * (x0 + x1), top, panel.x.secondary, font, anchor="middle"))
        top -= LINE * font + GAP
    if panel.title:
        out.append(_text(0.5 * (x0 + x1), top, panel.title, panel.title_size, anchor="middle"))
    if panel.y.secondary:
        # rotated a quarter turn as the left label: the glyphs lie left of the baseline
        x = x1 + _right_axis(panel, ticks["right"], font) - 0.2 * font
        out.append(_text(x, 0.5 * (y0 + y1), panel.y.secondary, font, anchor="middle", rotate=True))
    return out


def render(plot: pl.Plot, ident: str) -> str:
    """The figure as an inline ``<svg>`` element; ``ident`` prefixes its ids (unique on a
    page that holds several figures)."""
    boxes, _ = layout(plot)
    w, h = plot.width, plot.height
    out = [
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{_num(w)}pt" height="{_num(h)}pt" '
        f'viewBox="0 0 {_num(w)} {_num(h)}" font-family=\'{FONT}\' role="img">',
        f'<rect width="{_num(w)}" height="{_num(h)}" fill="#ffffff"/>',
    ]
    y = GAP
    if plot.title:
        out.append(_text(0.5 * w, y, plot.title, plot.title_size, anchor="middle", valign="top"))
        y += _lines(plot.title) * LINE * plot.title_size + GAP
    if plot.legend is not None and plot.legend.entries:
        width, _ = _legend_size(plot.legend.entries, plot.legend)
        out += _legend(0.5 * (w - width), y, plot.legend.entries, plot.legend)
    for index, (panel, box) in enumerate(zip(plot.panels, boxes, strict=True)):
        out += _panel(plot, panel, box, f"{ident}-p{index}")
    out.append("</svg>")
    return "\n".join(out)


__all__ = ["CHAR_WIDTH", "layout", "path_data", "render", "text_width"]
