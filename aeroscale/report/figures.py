"""The figures of a run, shared by the HTML report and ``aeroscale run --figures``.

Each builder takes a :class:`~aeroscale.results.Results` and returns a :class:`Figure` (or
``None`` when the run has nothing to draw). Conventions, the same in every figure:

* one colour per mode (:func:`mode_colour`), named by its dominant degree of freedom
  (:mod:`aeroscale.model.modes`), in the V-g, V-f and root-locus diagrams, open and closed
  loop; the aerodynamic lag and real roots are left out of V-g and V-f (they have no
  frequency) and drawn in light grey in the root locus;
* the flutter (red star) and divergence (blue diamond) points are marked and annotated with
  V̄, V in m/s and knots (EAS and TAS), Mach and, for flutter, the frequency in Hz;
* nondimensional axes at the bottom/left, dimensional ones at the top/right.

Each figure is data (:mod:`aeroscale.report.plot`), drawn by :mod:`aeroscale.report.svg` on
the page and by :mod:`aeroscale.report.mpl` into files (docs/report.md).

This module assembles a run's figures (:func:`all_figures`) and re-exports the builders, one
module per figure family: :mod:`~aeroscale.report.figure_base` (the :class:`Figure` object,
colours, annotation), :mod:`~aeroscale.report.stability_figures` (V-g/V-f, root loci, RFA fit),
:mod:`~aeroscale.report.history_figures` (time histories, Kalman estimates, actuator limits) and
:mod:`~aeroscale.report.study_figures` (studies and similarity checks).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from aeroscale.report.figure_base import (
    DEG,
    DIVERGENCE_COLOUR,
    FLUTTER_COLOUR,
    G_CEILING,
    G_FLOOR,
    KNOT,
    LAG_COLOUR,
    LIMIT_COLOUR,
    MODE_COLOURS,
    RUN_COLOURS,
    SEA_LEVEL_DENSITY,
    SVG_METADATA,
    Figure,
    mode_colour,
    open_loop_names,
    point_text,
    speed_label,
)
from aeroscale.report.history_figures import (
    ENVELOPE_BUCKETS,
    SAT_DEFLECTION,
    SAT_HINGE,
    SAT_RATE,
    SATURATION_STRIP,
    envelope,
    kalman_estimates,
    time_histories,
)
from aeroscale.report.lco_figures import lco_diagram
from aeroscale.report.margin_figures import margins_vs_speed, nyquist
from aeroscale.report.stability_figures import closed_loop_locus, rfa_fit, root_locus, vg_vf
from aeroscale.report.study_figures import (
    ATTRIBUTION_RANGE,
    SIMILARITY_PANELS,
    similarity_attribution,
    similarity_histories,
    similarity_outputs,
    study_boundary,
)
from aeroscale.results import Results

__all__ = [
    "ATTRIBUTION_RANGE",
    "DEG",
    "DIVERGENCE_COLOUR",
    "ENVELOPE_BUCKETS",
    "FLUTTER_COLOUR",
    "G_CEILING",
    "G_FLOOR",
    "KNOT",
    "LAG_COLOUR",
    "LIMIT_COLOUR",
    "MODE_COLOURS",
    "RUN_COLOURS",
    "SATURATION_STRIP",
    "SAT_DEFLECTION",
    "SAT_HINGE",
    "SAT_RATE",
    "SEA_LEVEL_DENSITY",
    "SIMILARITY_PANELS",
    "SVG_METADATA",
    "Figure",
    "all_figures",
    "closed_loop_locus",
    "envelope",
    "kalman_estimates",
    "lco_diagram",
    "margins_vs_speed",
    "mode_colour",
    "nyquist",
    "open_loop_names",
    "point_text",
    "rfa_fit",
    "root_locus",
    "similarity_attribution",
    "similarity_histories",
    "similarity_outputs",
    "speed_label",
    "study_boundary",
    "time_histories",
    "vg_vf",
]


def all_figures(results: Results, crossings: Sequence[Any] = ()) -> list[Figure]:
    """Every figure of a run, in report order."""
    figures = [vg_vf(results, crossings), root_locus(results), rfa_fit(results)]
    bifurcation = lco_diagram(results)
    if bifurcation is not None:
        figures.append(bifurcation)
    closed = closed_loop_locus(results)
    if closed is not None:
        figures.append(closed)
    figures += [f for f in (margins_vs_speed(results), nyquist(results)) if f is not None]
    figures += time_histories(results)
    figures += kalman_estimates(results)
    return figures
