"""The report's figure model and SVG writer (docs/report.md, "The figure model"), and the
lean read of ``arrays.parquet`` the report makes."""

from __future__ import annotations

import json
import math
import sys
import warnings
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from aeroscale.report import plot as pl
from aeroscale.report import svg

SVG = "{http://www.w3.org/2000/svg}"


@pytest.mark.parametrize(
    ("value", "rounded", "ceiling"),
    [
        (1.0, 1.0, 1.0),
        (1.4, 1.0, 2.0),
        (1.6, 2.0, 2.0),
        (2.9, 2.0, 5.0),
        (3.1, 5.0, 5.0),
        (6.9, 5.0, 10.0),
        (7.1, 10.0, 10.0),
        (0.042, 0.05, 0.05),
        (420.0, 500.0, 500.0),
    ],
)
def test_nice_number_is_heckberts(value, rounded, ceiling):
    """1, 2, 5 × 10ⁿ: nearest (thresholds 1.5, 3, 7 on the mantissa) or not below."""
    assert pl.nice_number(value, True) == pytest.approx(rounded, rel=1e-12)
    assert pl.nice_number(value, False) == pytest.approx(ceiling, rel=1e-12)


@pytest.mark.parametrize(
    ("low", "high"),
    [(0.0, 1.0), (-0.0534, 0.0891), (-3.3e3, 3.3e3), (2.28, 2.43), (1e-7, 3e-7), (-1.05, 0.27)],
)
def test_nice_ticks_lie_in_the_range_at_a_nice_step(low, high):
    """Every tick inside the range, equally spaced at 1, 2 or 5 × 10ⁿ, 3 to 11 of them (the
    count asked is 6: the rounded step of range/5 is within a factor 2.5 of it), zero
    exactly zero, and the labels distinct (enough decimals)."""
    ticks, decimals = pl.nice_ticks(low, high)
    assert 3 <= len(ticks) <= 11
    assert all(low <= t <= high for t in ticks)
    steps = np.diff(ticks)
    step = steps[0]
    assert np.allclose(steps, step, rtol=1e-9)
    mantissa = step / 10.0 ** math.floor(math.log10(step))
    assert min(abs(mantissa - m) for m in (1.0, 2.0, 5.0)) < 1e-9
    labels = [pl.tick_label(t, decimals) for t in ticks]
    assert len(set(labels)) == len(labels)
    if low < 0 < high:
        assert 0.0 in ticks and "0" in labels[ticks.index(0.0)]


def test_tick_labels_use_a_true_minus_and_fixed_decimals():
    assert pl.tick_label(-0.5, 1) == "−0.5"
    assert pl.tick_label(2.0, 2) == "2.00"
    assert pl.tick_label(2.5e-6, 0) == "2.5e−06"


def test_secondary_ticks_are_nice_in_the_secondary_unit():
    """V in m/s on top of V̄: nice values of V placed at V/factor."""
    factor = 97.8
    for position, label in pl.secondary_ticks(0.0, 5.0, factor):
        value = float(label.replace("−", "-"))
        assert position * factor == pytest.approx(value)
        assert value % 100 == 0


def test_path_data_breaks_at_non_finite_points_and_keeps_every_other():
    x = np.array([0.0, 1.0, 2.0, np.nan, 4.0, 5.0, np.inf, 7.0])
    d = svg.path_data(x, x)
    parts = [p.split() for p in d.split("M")[1:]]
    assert [len(p) // 2 for p in parts] == [3, 2, 1]
    assert parts[1][:2] == ["4", "4"]
    assert svg.path_data(np.array([np.nan]), np.array([1.0])) == ""


def _plot(long_label: str = "") -> pl.Plot:
    t = np.linspace(0.0, 10.0, 50)
    left = pl.Panel(
        (pl.Series(t, 1e4 * np.sin(t), "#1f77b4", label="a & <b>"),),
        pl.Axis("t̄", secondary="t, s", factor=0.1),
        pl.Axis(long_label or "y, N·m/m"),
        title="left",
        rules=(pl.Rule(1.2e4, colour="#555555", dash="dash"),),
        spans=(pl.Span(2.0, 3.0, 0.0, 0.05, "#ff7f0e"),),
        notes=(pl.Note(0.5, 0.9, "two\nlines", coords="axes", box=True, arrow_to=(5.0, 0.0)),),
        legend=pl.Legend(),
    )
    right = pl.Panel(
        (pl.Series(t, np.cos(t), "#2ca02c", marker="o", line=False, label="markers"),),
        pl.Axis("t̄"),
        pl.Axis("y", secondary="f, Hz", factor=3.0),
        legend=pl.Legend("outside right", title="legend"),
    )
    return pl.Plot((left, right), rows=1, cols=2, width=720.0, height=300.0, title="a plot")


def test_the_svg_is_well_formed_deterministic_and_clipped_per_panel():
    plot = _plot()
    text = svg.render(plot, "fig-x")
    assert text == svg.render(_plot(), "fig-x")  # the same bytes for the same figure
    root = ET.fromstring(text)  # well-formed XML (the legend's "&" and "<" escaped)
    assert root.tag == f"{SVG}svg" and root.get("viewBox") == "0 0 720 300"
    clips = [c.get("id") for c in root.iter(f"{SVG}clipPath")]
    assert clips == ["fig-x-p0", "fig-x-p1"]  # one per panel, ids prefixed by the figure
    used = {g.get("clip-path") for g in root.iter(f"{SVG}g")}
    assert used == {"url(#fig-x-p0)", "url(#fig-x-p1)"}
    texts = ["".join(t.itertext()) for t in root.iter(f"{SVG}text")]
    assert "a & <b>" in texts and "t, s" in texts and "f, Hz" in texts and "twolines" in texts
    assert any(t.startswith("−1") for t in texts)  # a negative tick with a true minus


def test_figures_of_one_page_have_unique_deterministic_ids():
    """Simulations ``case I`` and ``case-I`` give the same slug: the page's index keeps
    their ``clipPath`` ids apart, the same on every rendering."""
    from aeroscale.report.figure_base import Figure, _slug
    from aeroscale.report.html import _figures_markup

    assert _slug("case I") == _slug("case-I")
    figures = [Figure(f"simulation-{_slug(n)}", n, "", plot=_plot()) for n in ("case I", "case-I")]
    page = "".join(entry["svg"] for entry in _figures_markup(figures, 3))
    ids = [c.get("id") for f in page.split("</svg>")[:-1] for c in
           ET.fromstring(f + "</svg>").iter(f"{SVG}clipPath")]  # fmt: skip
    assert (
        len(ids) == 4
        and len(set(ids)) == 4
        and ids[0].startswith("f3-")
        and ids[2].startswith("f4-")
    )
    assert page == "".join(entry["svg"] for entry in _figures_markup(figures, 3))


def test_margins_make_room_for_the_longest_tick_label_and_every_label():
    """The left margin grows with the tick labels' characters and the label's lines; the
    axes of a row share their top and bottom; every box stays inside the canvas."""
    plot = _plot()
    boxes, head = svg.layout(plot)
    (x0, y0, x1, y1), (u0, v0, u1, v1) = boxes
    assert y0 == v0 and y1 == v1 and head < y0
    assert 0 < x0 < x1 < u0 < u1 < plot.width and y1 < plot.height
    # "−10000" is 6 characters at 0.9 × 9 pt, a label line 1.25 em, ticks and gaps
    assert x0 >= 6 * svg.CHAR_WIDTH * 8.1 + 1.25 * 9.0
    two_lines = svg.layout(_plot("gain margin, dB\n(upper above 0, lower below)"))[0][0]
    assert two_lines[0] == pytest.approx(x0 + 1.25 * 9.0)


def test_equal_aspect_widens_a_range_not_the_box():
    panel = pl.Panel(
        (pl.Series(np.array([-1.0, 1.0]), np.array([-1.0, 1.0]), "#000000"),),
        pl.Axis("x", -3.0, 2.0),
        pl.Axis("y", -2.5, 2.5),
        equal=True,
    )
    plot = pl.Plot((panel,), width=648.0, height=432.0)
    ((x0, y0, x1, y1),), _ = svg.layout(plot)
    text = svg.render(plot, "eq")
    assert "eq-p0" in text
    xr, yr = svg._equal((x0, y0, x1, y1), (-3.0, 2.0), (-2.5, 2.5))
    assert (xr[1] - xr[0]) / (x1 - x0) == pytest.approx((yr[1] - yr[0]) / (y1 - y0))
    assert xr[0] <= -3.0 and xr[1] >= 2.0 and yr[0] <= -2.5 and yr[1] >= 2.5


def test_the_matplotlib_back_end_draws_the_same_model(tmp_path):
    """``run --figures`` files: the same plot through matplotlib, PNG and SVG."""
    from aeroscale.report.figure_base import Figure

    figure = Figure("x", "X", "caption", plot=_plot())
    png, svg_file = figure.save(tmp_path / "x")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and svg_file.stat().st_size > 5000
    figure.close()


@pytest.mark.parametrize(
    ("y", "scale"),
    [([1e300, 1.7e308], "linear"), ([-1.7e308, 1.7e308], "linear"), ([1e-320, 1.7e308], "log")],
)
def test_data_near_the_largest_float_gives_finite_limits_and_a_figure(tmp_path, y, scale):
    """A diverged run near the float limit: finite limits, no ticks for a span past the
    largest float, and an SVG (both back-ends) without ``nan`` or ``inf``."""
    from aeroscale.report.figure_base import Figure

    panel = pl.Panel(
        (pl.Series(np.array([0.0, 1.0]), np.array(y), "#000000"),),
        y=pl.Axis("y", scale=scale),
        rules=(pl.Rule(y[1]),),
        notes=(pl.Note(0.5, y[1], "peak", arrow_to=(0.5, y[0])),),
    )
    plot = pl.Plot((panel,))
    _, (low, high) = pl.limits(panel)
    assert math.isfinite(low) and math.isfinite(high) and low <= y[0] and high >= y[1]
    assert pl.nice_ticks(-sys.float_info.max, sys.float_info.max) == ([], 0)
    text = svg.render(plot, "big")
    ET.fromstring(text)
    assert "nan" not in text and "inf" not in text
    figure = Figure("big", "Big", "caption", plot=plot)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # matplotlib's own overflow
        _, svg_file = figure.save(tmp_path / "big")
    figure.close()
    text = svg_file.read_text().lower()
    assert "nan" not in text and "inf" not in text


def test_the_envelope_of_a_history_with_nan_picks_as_argmin_does():
    from aeroscale.report.history_figures import envelope

    t = np.linspace(0.0, 1.0, 3000)
    y = np.sin(40 * t)
    y[1500] = np.nan  # a diverged run's overflow
    td, yd = envelope(t, y)
    assert np.isnan(yd).sum() == 1 and td.size <= 2 * 600 + 2
    assert np.nanmax(yd) == np.nanmax(y) and np.nanmin(yd) == np.nanmin(y)


def test_the_lean_read_gives_the_same_rows(tmp_path, monkeypatch):
    """A file whose histories start a row group (``history_from``): the report's lean read
    finds the same groups and the same history values as the full read, its other columns
    are as long as the rows before the histories; a row of another family after
    ``history_from`` is refused. Batches smaller than either part make the lean read merge
    each batch's string labels into the column's."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    from aeroscale import arrays
    from aeroscale.cli import main
    from tests.conftest import CASES

    run = tmp_path / "run"
    with pytest.raises(SystemExit) as exit_info:
        main(["run", str(CASES / "presente2001" / "incompressible.toml"), "-o", str(run),
              "--no-record", "--arrays"])  # fmt: skip
    assert exit_info.value.code == 0
    head = pq.read_table(run / "arrays.parquet")
    n = 2000
    extra = {name: pa.nulls(n, head.schema.field(name).type) for name in arrays.COLUMNS}

    def strings(value: str) -> pa.Array:
        return pa.array([value] * n).dictionary_encode()

    extra.update(
        table=strings("history"),
        series=strings("sim"),
        quantity=strings("state"),
        run=pa.array(np.zeros(n, np.int32)),
        row=pa.array(np.repeat([0, 1], n // 2).astype(np.int32)),
        time=pa.array(np.tile(np.linspace(0, 1, n // 2), 2)),
        value=pa.array(np.arange(n, dtype=float)),
    )

    def write(path: Path, tail: pa.Table) -> None:
        meta = json.loads(head.schema.metadata[arrays.METADATA_KEY])
        meta["history_from"] = head.num_rows
        schema = head.schema.with_metadata({arrays.METADATA_KEY: json.dumps(meta).encode()})
        with pq.ParquetWriter(path, schema) as writer:
            writer.write_table(head.cast(schema))
            writer.write_table(tail.cast(schema))

    tail = pa.table([extra[name] for name in arrays.COLUMNS], names=list(arrays.COLUMNS))
    write(tmp_path / "a.parquet", tail)
    full = arrays.read_arrays(tmp_path / "a.parquet")
    monkeypatch.setattr(arrays, "BATCH_ROWS", 300)
    assert n > 2 * arrays.BATCH_ROWS and head.num_rows > 2 * arrays.BATCH_ROWS
    lean = arrays.read_arrays(tmp_path / "a.parquet", lean=True)
    assert full.groups.keys() == lean.groups.keys()
    for key, rows in full.groups.items():
        assert np.array_equal(rows, lean.groups[key])
    for name in ("run", "row", "time", "value"):
        assert np.array_equal(full.columns[name], lean.columns[name], equal_nan=True)
    assert lean.columns["speed"].size == head.num_rows < full.columns["speed"].size
    index = lean.rows("history", "sim", 0, "state")
    assert np.array_equal(lean.columns["value"][index], np.arange(n, dtype=float))
    assert [lean.text("table", i) for i in (0, head.num_rows)] == ["locus", "history"]
    # a locus row among the histories: refused, not read past
    bad = pa.concat_tables([tail, head.slice(0, 1).cast(tail.schema)])
    write(tmp_path / "b.parquet", bad)
    with pytest.raises(arrays.ArraysError, match="history_from"):
        arrays.read_arrays(tmp_path / "b.parquet", lean=True)
