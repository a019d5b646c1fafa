"""Result dataclasses (plain data) and the JSON results document (docs/architecture.md §5).

Numerics fill these; the terminal summary, ``results.json``, the Rerun recording and figures
consume them afterwards.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from aeroscale.model.section import Scales, TypicalSection
from aeroscale.model.stability import DivergencePoint, FlutterPoint, RootLocus
from aeroscale.providers import RationalApproximation

DOF_NAMES = ("plunge", "pitch", "flap")


@dataclass(frozen=True)
class MatchedIteration:
    """One step of the matched-point iteration: aerodynamics at ``mach`` gave ``speed``."""

    mach: float
    speed: float
    flight_mach: float


@dataclass(frozen=True)
class CriticalPoint:
    """A flutter or divergence point with the Mach number it was found at.

    Attributes
    ----------
    kind : str
        ``"flutter"`` or ``"divergence"``.
    flutter : FlutterPoint or None
    divergence : DivergencePoint or None
    aerodynamic_mach : float
        Mach number of the aerodynamics the point was found with.
    matched : bool
        True when the point satisfies M = V/a (converged matched point, or Mach-independent
        aerodynamics).
    iterations : tuple of MatchedIteration
    """

    kind: str
    flutter: FlutterPoint | None
    divergence: DivergencePoint | None
    aerodynamic_mach: float
    mach_dependent: bool
    matched: bool
    iterations: tuple[MatchedIteration, ...] = ()

    @property
    def speed(self) -> float:
        point = self.flutter if self.flutter is not None else self.divergence
        assert point is not None
        return point.speed

    def to_json(self, scales: Scales, method: str) -> dict[str, Any]:
        speed = self.speed
        flight_mach = scales.mach(speed)
        mach = self.aerodynamic_mach if self.mach_dependent else flight_mach
        out: dict[str, Any] = {
            "speed": speed,
            "mach": mach,
            "speed_si": scales.speed(speed),
            "flight_mach": flight_mach,
            "aerodynamic_mach": self.aerodynamic_mach if self.mach_dependent else None,
            "matched": self.matched,
            "method": method,
        }
        if self.flutter is not None:
            f = self.flutter
            out["frequency_ratio"] = f.frequency_ratio
            out["frequency_hz"] = f.frequency_ratio * scales.pitch_frequency / (2 * math.pi)
            out["reduced_frequency"] = f.reduced_frequency
            out["mode_shape"] = _mode_json(f.mode_shape)
        if self.divergence is not None:
            out["mode_shape"] = {
                name: float(v)
                for name, v in zip(DOF_NAMES, self.divergence.mode_shape, strict=False)
            }
        if self.iterations:
            out["matched_iterations"] = [
                {"mach": it.mach, "speed": it.speed, "flight_mach": it.flight_mach}
                for it in self.iterations
            ]
        return out


def _mode_json(shape: np.ndarray) -> dict[str, dict[str, float]]:
    return {
        name: {"magnitude": float(abs(v)), "phase_deg": float(np.degrees(np.angle(v)))}
        for name, v in zip(DOF_NAMES, shape, strict=False)
    }


@dataclass(frozen=True)
class OpenLoop:
    """Open-loop stability of a case.

    Attributes
    ----------
    method : str
        ``"p"`` or ``"pk"``.
    locus : RootLocus
        Root locus at the flutter point's aerodynamic Mach number.
    flutter, divergence : CriticalPoint or None
    rfa : RationalApproximation
        The approximation used for the locus.
    locus_mach : float
        Mach number of the aerodynamics of ``locus`` and ``rfa``.
    speeds : tuple of float
        The searched interval [V̄_min, V̄_max].
    notes : tuple of str
        What a user should know about how the results were found (e.g. where the p-k sweep
        started, or a flutter point beyond the RFA's fit range).
    crossings : tuple of FlutterPoint
        Every crossing of Re λ = 0 in the searched interval at ``locus_mach``, by speed; the
        first destabilising one is the flutter point.
    mach_dependent : bool
        Whether the aerodynamics depend on Mach number (else a crossing's ``mach`` is its
        flight Mach number).
    """

    method: str
    locus: RootLocus
    flutter: CriticalPoint | None
    divergence: CriticalPoint | None
    rfa: RationalApproximation
    locus_mach: float
    speeds: tuple[float, float]
    notes: tuple[str, ...] = ()
    crossings: tuple[FlutterPoint, ...] = ()
    mach_dependent: bool = False
    #: (k_max, per-element error) of the RFA measured over [0, k_max] covering the flutter
    #: point's k when that lies beyond the fit grid; ``None`` when the fit grid covers it.
    rfa_check: tuple[float, Any] | None = None

    def crossings_json(self, scales: Scales) -> list[dict[str, Any]]:
        """``open_loop.crossings``: every crossing with speed, frequency, Mach, mode and
        direction (docs/architecture.md §5)."""
        out = []
        for c in self.crossings:
            flight = scales.mach(c.speed)
            out.append(
                {
                    "speed": c.speed,
                    "frequency_ratio": c.frequency_ratio,
                    "frequency_hz": c.frequency_ratio * scales.pitch_frequency / (2 * math.pi),
                    "reduced_frequency": c.reduced_frequency,
                    "mach": self.locus_mach if self.mach_dependent else flight,
                    "flight_mach": flight,
                    "mode": c.mode,
                    "dominant_dof": DOF_NAMES[int(np.argmax(np.abs(c.mode_shape)))],
                    "direction": c.direction,
                    "method": self.method,
                }
            )
        return out


@dataclass(frozen=True)
class Results:
    """Everything a run produced.

    Attributes
    ----------
    case_name : str
    settings : dict
        The resolved case.
    scales : Scales
    open_loop : OpenLoop
    closed_loop : list of dict
        ``{"speed", "max_real_part", "stable", ...}`` per closed-loop speed.
    simulations : list
        Simulation results (objects with ``to_json()``).
    extras : dict
        Further plain data for recorders (e.g. aerodynamic comparisons).
    notes : list of str
        Every note of the run (the open loop's and the closed loop's).
    section : TypicalSection or None
    """

    case_name: str
    settings: dict[str, Any]
    scales: Scales
    open_loop: OpenLoop
    closed_loop: list[dict[str, Any]] = field(default_factory=list)
    closed_loop_loci: list[RootLocus] = field(default_factory=list)
    simulations: list[Any] = field(default_factory=list)
    extras: dict[str, Any] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)
    #: The nondimensional section (names the modes of the figures); ``None`` if unknown.
    section: TypicalSection | None = None

    def to_json(self) -> dict[str, Any]:
        """The results document of docs/architecture.md §5 (plain JSON types only)."""
        ol = self.open_loop
        return _clean(
            {
                "case": self.case_name,
                "software": {"name": "aeroscale", "version": _version()},
                "notes": list(self.notes),
                "open_loop": {
                    "flutter": ol.flutter.to_json(self.scales, ol.method) if ol.flutter else None,
                    "divergence": (
                        ol.divergence.to_json(self.scales, ol.method) if ol.divergence else None
                    ),
                    "crossings": ol.crossings_json(self.scales),
                    "searched_speeds": list(ol.speeds),
                    "notes": list(ol.notes),
                    "rfa_fit_error": _rfa_error(ol),
                },
                "closed_loop": self.closed_loop,
                "simulations": [
                    s.to_json() if hasattr(s, "to_json") else s for s in self.simulations
                ],
                "scales": {
                    "semichord": self.scales.semichord,
                    "pitch_frequency": self.scales.pitch_frequency,
                    "density": self.scales.density,
                    "speed_of_sound": self.scales.speed_of_sound,
                    "mass_per_span": self.scales.mass_per_span,
                    "mass_ratio": self.scales.mass_ratio,
                },
            }
        )


def _rfa_error(ol: OpenLoop) -> dict[str, Any]:
    """The RFA's error over the reduced frequencies the analysis used (``k_max``): its own
    fit grid, extended to the flutter point's k when that lies beyond it."""
    k_fit = float(np.max(ol.rfa.reduced_frequencies))
    k_max, error = ol.rfa_check if ol.rfa_check is not None else (k_fit, ol.rfa.fit_error)
    return {
        "max": float(np.max(error)),
        "per_element": np.asarray(error).tolist(),
        "mach": ol.locus_mach,
        "k_max": k_max,
        "fit_k_max": k_fit,
    }


def _version() -> str:
    from aeroscale import __version__

    return __version__


def _clean(value: Any) -> Any:
    """Plain JSON types; non-finite floats become ``None``."""
    if isinstance(value, dict):
        return {str(k): _clean(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_clean(v) for v in value]
    if isinstance(value, np.ndarray):
        return _clean(value.tolist())
    if isinstance(value, bool | np.bool_):
        return bool(value)
    if isinstance(value, int | np.integer):
        return int(value)
    if isinstance(value, float | np.floating):
        return float(value) if math.isfinite(value) else None
    return value
