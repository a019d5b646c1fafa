"""Per-actuator metrics of a simulated response: what each control input did and cost.

One job: from a response's samples and one actuator's input columns, its peaks, the time its
limits were active, its average power (Eq. 17's window and positive part) and the energy it
supplied. A case with several ``[[actuator]]`` entries reports one :class:`ActuatorResult`
per entry; a one-actuator case reports one too, equal to the simulation's own keys
(``peak_hinge_moment``, ``average_power``, ...; ``tests/test_multi_actuator.py`` checks it).

The motion an actuator's power is evaluated on is that of its generalized coordinate: the
deflection and rate of the surface it moves (β, β' for a flap), or, for an input that moves no
surface, the displacement and velocity along its force direction d, dᵀq and dᵀq' (α, α' for a
pitching moment along e_α). Power at step averages, as for the simulation's ``average_power``:
with the input held over a step, P̄ = u β' at the step's mean rate (β_{k+1} − β_k)/Δt̄ is exact.

Nondimensional throughout (t̄ = ω_α t; u = H/(m b² ω_α²); P̄ = P/(m b² ω_α³); energy
Ē = E/(m b² ω_α²)); :meth:`ActuatorResult.to_json` gives SI per unit span.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

#: Power of a response: (input, displacement, rate) → P̄, each shape (nt,).
PowerModel = Callable[[FloatArray, FloatArray, FloatArray], FloatArray]


@dataclass(frozen=True)
class ActuatorResult:
    """What one actuator did in one simulation (nondimensional).

    Attributes
    ----------
    name, kind : str
        The ``[[actuator]]`` entry's name and kind.
    inputs : tuple of str
        The plant's names of its inputs.
    peak_moment : float
        max |u| over the run (for a flap: the hinge moment H̄; for a twist: M̄_α).
    peak_deflection, peak_rate : float or None
        max |β|, max |β'| of the surface it moves; ``None`` when it moves none.
    saturation_fraction : float
        Fraction of the steps with any of its limits active.
    average_power : float or None
        Eq. (17): (1/(t̄₂ − t̄₁)) ∫ max(P̄, 0) dt̄ over the response window; ``None`` when the
        window means nothing (a diverged or forced response).
    energy : float
        ∫ max(P̄, 0) dt̄ over the whole run: the energy it supplied (returned energy neglected).
    extra : dict
        The actuator's own metrics (e.g. a piezoelectric actuator's peak strain and voltage).
    columns : tuple of int
        Its inputs' columns in the plant's B_u (and the response's input arrays).
    limit : float
        Its magnitude limit |u| ≤ H̄_max (``math.inf`` when unlimited).
    power : ndarray, shape (N,)
        Its instantaneous power P̄ at the samples (for plots; the averages use step values).
    """

    name: str
    kind: str
    inputs: tuple[str, ...]
    peak_moment: float
    peak_deflection: float | None
    peak_rate: float | None
    saturation_fraction: float
    average_power: float | None
    energy: float
    extra: dict[str, Any]
    columns: tuple[int, ...] = ()
    limit: float = math.inf
    power: FloatArray = field(default_factory=lambda: np.zeros(0))

    def to_json(
        self, moment_per_span: float, pitch_frequency: float, *, window_valid: bool = True
    ) -> dict[str, Any]:
        """SI per unit span: N·m/m, rad, rad/s, W/m, J/m (nondimensional values alongside);
        ``window_valid=False`` (a diverged or forced response) reports no average power."""
        power_per_span = moment_per_span * pitch_frequency
        doc: dict[str, Any] = {
            "name": self.name,
            "kind": self.kind,
            "inputs": list(self.inputs),
            "peak_moment": self.peak_moment * moment_per_span,
            "peak_moment_nondim": self.peak_moment,
        }
        if self.peak_deflection is not None and self.peak_rate is not None:
            doc["peak_deflection"] = self.peak_deflection
            doc["peak_rate"] = self.peak_rate * pitch_frequency
        doc["saturation_fraction"] = self.saturation_fraction
        average = self.average_power if window_valid else None
        doc["average_power"] = None if average is None else average * power_per_span
        doc["average_power_nondim"] = average
        doc["energy"] = self.energy * moment_per_span
        doc.update(self.extra)
        return doc


def step_power(
    moment: FloatArray, displacement: FloatArray, time_step: float, power: PowerModel
) -> FloatArray:
    """P̄ over each step, shape (N − 1,): the power model at the step's held input, mean
    displacement and mean rate (exact for P̄ = u q' and for P̄ ∝ q q')."""
    mid = 0.5 * (displacement[1:] + displacement[:-1])
    rate = np.diff(displacement) / time_step
    return np.asarray(power(moment[:-1], mid, rate), dtype=float)


def actuator_result(
    *,
    name: str,
    kind: str,
    inputs: tuple[str, ...],
    time: FloatArray,
    moment: FloatArray,
    saturation: NDArray[np.int8],
    displacement: FloatArray,
    rate: FloatArray,
    moves_surface: bool,
    power: PowerModel,
    window: tuple[float, float] | None,
    extra: dict[str, Any] | None = None,
    columns: tuple[int, ...] = (),
    limit: float = math.inf,
) -> ActuatorResult:
    """The metrics of one actuator (one input column) in a response of N samples.

    Parameters
    ----------
    time : ndarray, shape (N,)
        t̄ at the samples (uniform steps).
    moment : ndarray, shape (N,)
        Its input u held over [t̄_k, t̄_{k+1}).
    saturation : ndarray of int8, shape (N,)
        Its saturation bit mask per step (the last sample's is not a step).
    displacement, rate : ndarray, shape (N,)
        The motion of its generalized coordinate (see the module docstring).
    moves_surface : bool
        Whether ``displacement`` is a surface's deflection (then peaks are reported).
    power : callable
        The actuator's power model P̄(u, q, q').
    window : (t̄₁, t̄₂) or None
        Eq. (17)'s averaging window; ``None`` for a response whose window means nothing.
    """
    moment = np.asarray(moment, dtype=float)
    steps = len(time) - 1
    dt = float(time[1] - time[0]) if steps > 0 else 0.0
    per_step = step_power(moment, np.asarray(displacement, dtype=float), dt, power)
    positive = np.maximum(per_step, 0.0) * dt
    average = None
    if window is not None:
        t1, t2 = window
        starts = time[:-1]
        sel = (starts >= t1 - 1e-12) & (starts < t2 - 1e-12)
        average = float(np.sum(positive[sel]) / (t2 - t1)) if t2 > t1 else 0.0
    return ActuatorResult(
        name=name,
        kind=kind,
        inputs=inputs,
        peak_moment=float(np.max(np.abs(moment))) if moment.size else 0.0,
        peak_deflection=float(np.max(np.abs(displacement))) if moves_surface else None,
        peak_rate=float(np.max(np.abs(rate))) if moves_surface else None,
        saturation_fraction=float(np.count_nonzero(saturation[:-1]) / steps) if steps else 0.0,
        average_power=average,
        energy=float(np.sum(positive)),
        extra=dict(extra or {}),
        columns=columns,
        limit=limit,
        power=np.asarray(power(moment, np.asarray(displacement), np.asarray(rate)), dtype=float),
    )


__all__ = ["ActuatorResult", "PowerModel", "actuator_result", "step_power"]
