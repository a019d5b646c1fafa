"""A generic matplotlib back-end for :class:`aeroscale.report.plot.Plot` figures: the PNG and
SVG files of ``aeroscale run --figures`` (docs/report.md). The page uses
:mod:`aeroscale.report.svg`; both draw the same model, with the same ranges
(:func:`aeroscale.report.plot.limits`) and primary tick positions
(:func:`aeroscale.report.plot.ticks`); the tick labels and secondary axes here are matplotlib's.

matplotlib is imported inside :func:`figure` (it costs about half a second).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from aeroscale.report import plot as pl

LINESTYLES = {"solid": "-", "dash": "--", "dot": ":", "dashdot": "-."}
CORNERS = {
    "upper left": "upper left",
    "upper right": "upper right",
    "lower left": "lower left",
    "lower right": "lower right",
}


def _handle(entry: pl.LegendEntry) -> Any:
    from matplotlib.lines import Line2D

    return Line2D(
        [], [], color=entry.colour, lw=entry.width if entry.line else 0,
        ls=LINESTYLES[entry.dash] if entry.line else "none", marker=entry.marker or "",
        ms=min(entry.size, 10.0), mfc="white" if entry.hollow else entry.colour,
    )  # fmt: skip


def _panel(ax: Any, panel: pl.Panel) -> None:
    (x0, x1), (y0, y1) = pl.limits(panel)
    for span in panel.spans:
        ax.axvspan(span.x0, span.x1, ymin=span.y0, ymax=span.y1, color=span.colour,
                   alpha=span.opacity, lw=0)  # fmt: skip
    for rule in panel.rules:
        line = ax.axhline if rule.axis == "y" else ax.axvline
        line(rule.value, color=rule.colour, lw=rule.width, ls=LINESTYLES[rule.dash])
    for s in panel.series:
        ax.plot(
            s.x, s.y, color=s.colour, lw=s.width if s.line else 0,
            ls=LINESTYLES[s.dash] if s.line else "none", marker=s.marker or "",
            ms=s.size, mfc="white" if s.hollow else s.colour, mec=s.colour, alpha=s.opacity,
            clip_on=s.clip, zorder=3 if s.marker else 2,
        )  # fmt: skip
    for arrow in panel.arrows:
        ax.annotate("", xy=arrow.end, xytext=arrow.start,
                    arrowprops={"arrowstyle": "-|>", "color": arrow.colour, "lw": 1.2,
                                "mutation_scale": 2 * arrow.size})  # fmt: skip
    for note in panel.notes:
        kwargs: dict[str, Any] = {
            "fontsize": note.size, "color": note.colour, "ha": {"start": "left",
            "middle": "center", "end": "right"}[note.anchor], "va": note.valign,
        }  # fmt: skip
        if note.box:
            kwargs["bbox"] = {"boxstyle": "round", "fc": "white", "ec": note.colour, "alpha": 0.9}
        if note.arrow_to is not None:
            kwargs["arrowprops"] = {"arrowstyle": "->", "color": note.colour, "lw": 0.8}
        xytext = (note.x, note.y)
        textcoords = "axes fraction" if note.coords == "axes" else "data"
        if note.offset != (0.0, 0.0):
            ax.annotate(note.text, (note.x, note.y), xytext=note.offset,
                        textcoords="offset points",
                        xycoords="axes fraction" if note.coords == "axes" else "data",
                        **kwargs)  # fmt: skip
        else:
            ax.annotate(note.text, note.arrow_to or xytext, xytext=xytext,
                        textcoords=textcoords, **kwargs)  # fmt: skip
    ax.set_xscale(panel.x.scale)
    ax.set_yscale(panel.y.scale)
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_xticks([t for t, _ in pl.ticks(x0, x1, panel.x.scale)])
    ax.set_yticks([t for t, _ in pl.ticks(y0, y1, panel.y.scale)])
    if not panel.x.ticks:
        ax.tick_params(labelbottom=False)
    if not panel.y.ticks:
        ax.tick_params(labelleft=False)
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    if panel.equal:
        ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel(panel.x.label)
    ax.set_ylabel(panel.y.label)
    if panel.title:
        ax.set_title(panel.title, fontsize=panel.title_size)
    ax.grid(panel.grid, alpha=0.3)
    if panel.x.secondary:
        f = panel.x.factor
        ax.secondary_xaxis(
            "top", functions=(lambda v, f=f: v * f, lambda v, f=f: v / f)
        ).set_xlabel(panel.x.secondary)
    if panel.y.secondary:
        f = panel.y.factor
        ax.secondary_yaxis(
            "right", functions=(lambda v, f=f: v * f, lambda v, f=f: v / f)
        ).set_ylabel(panel.y.secondary)
    if panel.legend is not None:
        entries = pl.legend_entries(panel, panel.legend)
        if entries:
            where: dict[str, Any] = (
                {"loc": "upper left", "bbox_to_anchor": (1.12 if panel.y.secondary else 1.02, 1.0)}
                if panel.legend.place == "outside right"
                else {"loc": CORNERS[panel.legend.place]}
            )
            ax.legend([_handle(e) for e in entries], [e.label for e in entries],
                      title=panel.legend.title, fontsize=panel.legend.size,
                      ncol=panel.legend.columns, **where)  # fmt: skip


def figure(plot: pl.Plot) -> Any:
    """A matplotlib Figure of the plot (laid out with ``tight_layout``)."""
    from aeroscale.report.figure_base import _pyplot

    plt = _pyplot()
    fig, axes = plt.subplots(
        plot.rows, plot.cols, figsize=(plot.width / 72.0, plot.height / 72.0), squeeze=False
    )
    for ax, panel in zip(np.ravel(axes), plot.panels, strict=True):
        _panel(ax, panel)
    top = 1.0
    if plot.title:
        fig.suptitle(plot.title, fontsize=plot.title_size)
        top = 0.96
    if plot.legend is not None and plot.legend.entries:
        rows = -(-len(plot.legend.entries) // max(plot.legend.columns, 1))
        top -= 0.03 * rows
        fig.legend([_handle(e) for e in plot.legend.entries],
                   [e.label for e in plot.legend.entries], loc="upper center",
                   ncol=plot.legend.columns, fontsize=plot.legend.size,
                   bbox_to_anchor=(0.5, 0.965))  # fmt: skip
    fig.tight_layout(rect=(0, 0, 1, top))
    return fig


__all__ = ["figure"]
