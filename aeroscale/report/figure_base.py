"""What every figure shares: the :class:`Figure` object, colours, the critical-point
annotation text, and the matplotlib set-up of the figures still drawn with it (studies,
similarity checks, designs, and the ``run --figures`` files).

matplotlib is imported inside the functions (it costs about half a second).
"""

from __future__ import annotations

import io
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from aeroscale.model import modes as md
from aeroscale.report.plot import Marker
from aeroscale.results import DOF_NAMES, CriticalPoint, Results

#: Matplotlib's tab10: plunge, pitch, flap, then further modes.
MODE_COLOURS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2")
LAG_COLOUR = "#b0b0b0"
FLUTTER_COLOUR, DIVERGENCE_COLOUR, LIMIT_COLOUR = "#d62728", "#1f4e99", "#555555"
#: Colours of the runs at the speed ratios of one simulation.
RUN_COLOURS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b")
#: Sea-level ISA density, kg/m³ (equivalent airspeed V_EAS = V √(ρ/ρ₀)).
SEA_LEVEL_DENSITY = 1.225
KNOT = 1852.0 / 3600.0
DEG = 180.0 / math.pi
#: V-g axis: g below this is clipped (heavily damped lag-like roots squash the useful range).
G_FLOOR = -1.0
#: … and the top of the V-g axis at most this (beyond flutter g grows without bound).
G_CEILING = 1.0


#: No date in the SVG: the same run gives the same bytes.
SVG_METADATA = {"Date": None}


@dataclass
class Figure:
    """A built figure: ``name`` is a file stem; ``plot`` the figure as data
    (:class:`aeroscale.report.plot.Plot`, drawn by :mod:`aeroscale.report.svg` on the page
    and by :mod:`aeroscale.report.mpl` for files), or ``figure`` a matplotlib Figure (the
    study, similarity and design figures)."""

    name: str
    title: str
    caption: str
    figure: Any = None
    #: Fit a matplotlib figure's saved canvas to what is drawn (``bbox_inches="tight"``).
    crop: bool = True
    plot: Any = None

    def svg(self, ident: str | None = None) -> str:
        """The figure as an inline ``<svg>`` element (no XML prolog); ``ident`` (default the
        name) prefixes the ids of a :attr:`plot` figure: a page gives each figure its own."""
        if self.plot is not None:
            from aeroscale.report import svg

            return svg.render(self.plot, self.name if ident is None else ident)
        buffer = io.StringIO()
        bbox = "tight" if self.crop else None
        self.figure.savefig(buffer, format="svg", bbox_inches=bbox, metadata=SVG_METADATA)
        text = buffer.getvalue()
        return text[text.index("<svg") :]

    def save(self, stem: Path) -> list[Path]:
        """Write ``stem.png`` and ``stem.svg`` (matplotlib); returns both paths."""
        paths = [stem.with_suffix(".png"), stem.with_suffix(".svg")]
        figure = self.figure
        if figure is None:
            from aeroscale.report import mpl

            figure = self.figure = mpl.figure(self.plot)
        figure.savefig(paths[0], dpi=110, bbox_inches="tight")
        figure.savefig(paths[1], bbox_inches="tight", metadata=SVG_METADATA)
        return paths

    def close(self) -> None:
        if self.figure is None:
            return
        import matplotlib.pyplot as plt

        plt.close(self.figure)


def _pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.rcParams.update(
        {
            "font.size": 9,
            "axes.titlesize": 10,
            "legend.fontsize": 9,  # legible where the page scales a figure to its width
            "svg.fonttype": "none",
            "svg.hashsalt": "aeroscale",  # reproducible SVG ids
            "axes.grid": True,
            "grid.alpha": 0.3,
        }
    )
    return plt


def mode_colour(name: str, structural: Sequence[str]) -> str:
    """The colour of a mode in every figure (grey for lag and real roots)."""
    if name in structural:
        base = name.split(" ")[0]
        index = DOF_NAMES.index(base) if base in DOF_NAMES else len(DOF_NAMES)
        if name != base:
            index = len(DOF_NAMES) + structural.index(name)
        return MODE_COLOURS[index % len(MODE_COLOURS)]
    return LAG_COLOUR


def open_loop_names(results: Results) -> md.ModeNames:
    """Names of the open-loop locus columns (all "aerodynamic lag" without a section)."""
    eig = results.open_loop.locus.eigenvalues
    if results.section is None:
        return md.ModeNames((md.LAG,) * eig.shape[1], ())
    return md.name_columns(eig, results.section)


def speed_label(results: Results) -> str:
    return "V̄ = V/(b ω_α)"


def _mach_text(results: Results) -> str:
    """The aerodynamic Mach number of the figures, or that it plays no part."""
    ol = results.open_loop
    if not _mach_dependent(results):
        return "Mach-independent aerodynamics"
    return f"aerodynamics at M = {ol.locus_mach:.3f}"


def _mach_dependent(results: Results) -> bool:
    for point in (results.open_loop.flutter, results.open_loop.divergence):
        if point is not None:
            return point.mach_dependent
    return results.open_loop.locus_mach > 0.0


def point_text(results: Results, point: CriticalPoint, label: str) -> str:
    """``flutter: V̄ = 2.455, V = 240.0 m/s = 466.6 kn TAS (466.6 kn EAS), M = 0.705, 9.93 Hz``."""
    s = results.scales
    tas = s.speed(point.speed)
    eas = tas * math.sqrt(s.density / SEA_LEVEL_DENSITY)
    text = (
        f"{label}: V̄ = {point.speed:.4f}\nV = {tas:.1f} m/s, {tas / KNOT:.0f} kn TAS, "
        f"{eas / KNOT:.0f} kn EAS\nM = {s.mach(point.speed):.3f}"
    )
    if point.flutter is not None:
        hz = point.flutter.frequency_ratio * s.pitch_frequency / (2 * math.pi)
        text += f", f = {hz:.2f} Hz (ω/ω_α = {point.flutter.frequency_ratio:.3f})"
    return text


def _critical_points(results: Results) -> list[tuple[CriticalPoint, str, str, Marker]]:
    ol = results.open_loop
    out: list[tuple[CriticalPoint, str, str, Marker]] = []
    if ol.flutter is not None:
        out.append((ol.flutter, "flutter", FLUTTER_COLOUR, "*"))
    if ol.divergence is not None:
        out.append((ol.divergence, "divergence", DIVERGENCE_COLOUR, "D"))
    return out


def _slug(name: str) -> str:
    return "".join(c if c.isalnum() or c in "-_" else "-" for c in name).strip("-") or "run"
