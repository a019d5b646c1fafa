"""Refined scaling requirements from a series of scaled models (no I/O).

Each output y is fitted by least squares as ln y = c + s ln n_b over the models of a series
(the factors of every model follow from one preset, so n_V and n_ρ are functions of n_b). The
fitted slope s is set beside the slope the Π groups predict, p = d ln n_y / d ln n_b (fitted the
same way from the predicted factors, exact for the power-law presets): 2 for a hinge moment per
span at n_V = n_ρ = 1, 1 for a power per span, 1 for a time, −1 for a frequency or a rate,
0 for a nondimensional output. A departure |s − p| > :data:`SLOPE_TOLERANCE` is a refined
requirement: the classical laws do not hold for that output across the series.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from aeroscale.scaling.rules import Factors
from aeroscale.scaling.similarity import Output, factors_json

#: |fitted − predicted| slope above which an output departs from the classical laws. A truly
#: similar series reproduces the predicted slope to rounding (1e-12); 0.01 is one percent of
#: the smallest nonzero predicted slope, well above the matched-point noise (1e-6 in M).
SLOPE_TOLERANCE = 0.01


#: The actuator limits whose time at the limit the results document reports.
LIMITS = ("hinge_moment", "deflection", "rate")


@dataclass(frozen=True)
class SeriesPoint:
    """One model of a series.

    Attributes
    ----------
    label : str
        Its length scale as given (``1:6``).
    factors : Factors
    outputs : dict
        Its outputs by name.
    broken : tuple of (str, float)
        Groups broken in this model and their model/full ratio.
    """

    label: str
    factors: Factors
    outputs: Mapping[str, Output]
    broken: tuple[tuple[str, float], ...] = ()


@dataclass(frozen=True)
class SlopeRow:
    """The fitted and predicted log-log slope of one output over a series.

    Attributes
    ----------
    name : str
    dimensional : bool
    fitted, predicted : float or None
        ``None`` when fewer than two models have a value of one sign.
    misfit : float or None
        Largest |residual| of the fit in ln y: how far the output is from a power law.
    departs : bool
    values : tuple of float or None
        y of each model, in series order.
    """

    name: str
    dimensional: bool
    fitted: float | None
    predicted: float | None
    misfit: float | None
    departs: bool
    values: tuple[float | None, ...]

    def to_json(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "dimensional": self.dimensional,
            "fitted_slope": self.fitted,
            "predicted_slope": self.predicted,
            "misfit": self.misfit,
            "departs": self.departs,
            "values": list(self.values),
        }


def fit_log_slope(x: Sequence[float], y: Sequence[float]) -> tuple[float, float]:
    """Least-squares slope of ln|y| against ln x, and the largest |residual| in ln|y|."""
    lx, ly = np.log(np.asarray(x, dtype=float)), np.log(np.abs(np.asarray(y, dtype=float)))
    slope, intercept = np.polyfit(lx, ly, 1)
    residual = ly - (slope * lx + intercept)
    return float(slope), float(np.max(np.abs(residual)))


def slopes(points: Sequence[SeriesPoint], tolerance: float = SLOPE_TOLERANCE) -> list[SlopeRow]:
    """Fitted and predicted slope of every output present in the first model."""
    if len(points) < 2:
        raise ValueError("a series needs at least two models")
    x = [p.factors.length for p in points]
    rows = []
    for name, first in points[0].outputs.items():
        values = tuple(_value(p.outputs.get(name)) for p in points)
        usable = [(xi, v) for xi, v in zip(x, values, strict=True) if v is not None and v != 0.0]
        same_sign = len({math.copysign(1.0, v) for _, v in usable}) == 1
        if first.dimension is None:
            predicted_values = [1.0 for _ in usable]
        else:
            dim = first.dimension
            predicted_values = [p.factors.of(dim) for p, v in zip(points, values, strict=True) if v]
        if len(usable) < 2 or not same_sign or len({xi for xi, _ in usable}) < 2:
            rows.append(
                SlopeRow(name, first.dimension is not None, None, None, None, False, values)
            )
            continue
        xs = [xi for xi, _ in usable]
        fitted, misfit = fit_log_slope(xs, [v for _, v in usable])
        predicted, _ = fit_log_slope(xs, predicted_values)
        departs = abs(fitted - predicted) > tolerance
        rows.append(
            SlopeRow(name, first.dimension is not None, fitted, predicted, misfit, departs, values)
        )
    return rows


def _value(output: Output | None) -> float | None:
    return None if output is None else output.value


@dataclass(frozen=True)
class Requirement:
    """A refined requirement: an output that departs from the classical law over a series."""

    output: str
    text: str
    fitted: float
    predicted: float
    worst_ratio: float
    causes: tuple[str, ...] = field(default_factory=tuple)

    def to_json(self) -> dict[str, Any]:
        return {
            "output": self.output,
            "text": self.text,
            "fitted_slope": self.fitted,
            "predicted_slope": self.predicted,
            "worst_ratio": self.worst_ratio,
            "causes": list(self.causes),
        }


def requirements(points: Sequence[SeriesPoint], rows: Sequence[SlopeRow]) -> list[Requirement]:
    """Each departing dimensional output in words and numbers, with its likely causes: the
    groups broken in the series and the models in which a limit was reached (for how long)."""
    out = []
    base = points[0]
    for row in rows:
        if not (row.dimensional and row.departs):
            continue
        assert row.fitted is not None and row.predicted is not None
        first = base.outputs[row.name]
        assert first.dimension is not None
        # y_model / (n_y y_reference): 1 where the classical law holds.
        reference = next(
            (
                v / p.factors.of(first.dimension)
                for p, v in zip(points, row.values, strict=True)
                if v
            ),
            None,
        )
        worst, worst_label = 1.0, points[0].label
        for p, v in zip(points, row.values, strict=True):
            if v is None or reference is None:
                continue
            ratio = v / (p.factors.of(first.dimension) * reference)
            if abs(math.log(abs(ratio))) > abs(math.log(abs(worst))):
                worst, worst_label = ratio, p.label
        causes: list[str] = []
        prefix = row.name.rsplit(".", 1)[0]
        if "." in row.name:
            for limit in LIMITS:
                at = [
                    f"{p.label} ({value:.3g})"
                    for p in points
                    if (value := _value(p.outputs.get(f"{prefix}.time_at_{limit}_limit")))
                ]
                if at:
                    causes.append(
                        f"the {limit.replace('_', ' ')} limit is reached (t̄ at it) in "
                        + ", ".join(at)
                    )
        broken: dict[str, list[str]] = {}
        for p in points:
            for group, ratio in p.broken:
                broken.setdefault(group, []).append(f"{p.label}: ×{ratio:.4g}")
        causes += [f"{g} is broken ({'; '.join(r)})" for g, r in broken.items()]
        text = (
            f"{row.name} scales as n_b^{row.fitted:.3f}, not n_b^{row.predicted:.3f} as the Π "
            f"groups predict: at {worst_label} it is {worst:.4g} times the classically scaled "
            f"value"
        )
        if causes:
            text += "; " + "; ".join(causes)
        out.append(Requirement(row.name, text, row.fitted, row.predicted, worst, tuple(causes)))
    return out


@dataclass(frozen=True)
class Series:
    """A scaled series of one full-scale case (the ``similarity --series`` document)."""

    full: str
    preset: str
    points: list[SeriesPoint]
    slopes: list[SlopeRow]
    requirements: list[Requirement]
    notes: list[str] = field(default_factory=list)

    def to_json(self) -> dict[str, Any]:
        from aeroscale.results import _clean

        return _clean(
            {
                "full": self.full,
                "preset": self.preset,
                "models": [
                    {
                        "length": p.label,
                        "factors": factors_json(p.factors),
                        "broken": [{"group": g, "ratio": r} for g, r in p.broken],
                    }
                    for p in self.points
                ],
                "slopes": [r.to_json() for r in self.slopes],
                "requirements": [r.to_json() for r in self.requirements],
                "slope_tolerance": SLOPE_TOLERANCE,
                "notes": list(self.notes),
            }
        )
