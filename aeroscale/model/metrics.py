"""Metrics of a simulated response: its finite part, the averaging window, average powers, the
air's hinge moment.

The average power of Eq. (17) is taken over [t̄₁, t̄₂] — t̄₁ the time of the pitch maximum, t̄₂
the time after which |α| stays below 10% of it — with negative power (energy returned by the
flow) neglected. The aerodynamic hinge moment is H̄_a = 2(V̄²/πμ) C_h (Eq. 16).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from aeroscale.contracts import FloatArray
from aeroscale.errors import AnalysisError
from aeroscale.model.gust import Signal
from aeroscale.model.statespace import AeroelasticModel
from aeroscale.model.timeloop import TimeResponse

#: Fraction of the pitch maximum that defines t̄₂ (Eq. 17: "reduced by 90%").
DECAY_FRACTION = 0.1
#: A state beyond this magnitude has left any physical meaning (ξ, α, β are O(1) at most) and
#: is a step or two from overflowing to inf: the response is cut there.
OVERFLOW = 1e100


def finite_part(response: TimeResponse) -> tuple[TimeResponse, float | None]:
    """The response up to its last sample with every value finite and below ``OVERFLOW``,
    and the time t̄ it was cut at (``None`` when it was not): a diverging loop overflows
    floats in finite time, and metrics of inf or NaN mean nothing."""
    columns = [response.states, response.commanded, response.actuator_moment]
    if response.estimates is not None:
        columns.append(response.estimates)
    values = np.hstack(columns)
    bad = ~np.all(np.isfinite(values) & (np.abs(values) < OVERFLOW), axis=1)
    if not bad.any():
        return response, None
    cut = int(np.argmax(bad))
    if cut < 2:
        raise AnalysisError(
            "the simulated response overflows within one step",
            "lower speed_ratios or time_step",
        )
    keep = slice(0, cut)
    return (
        dataclasses.replace(
            response,
            time=response.time[keep],
            states=response.states[keep],
            estimates=None if response.estimates is None else response.estimates[keep],
            commanded=response.commanded[keep],
            actuator_moment=response.actuator_moment[keep],
            stop_moment=response.stop_moment[keep],
            saturation=response.saturation[keep],
        ),
        float(response.time[cut]),
    )


def response_window(time: FloatArray, pitch: FloatArray) -> tuple[float, float | None]:
    """t̄₁ (time of max |α|) and t̄₂ (after which |α| stays ≤ 10% of that maximum).

    Returns
    -------
    t1 : float
    t2 : float or None
        ``None`` when the response has not decayed by 90% within the simulated time (or has
        stayed decayed for less than the last tenth of it).
    """
    mag = np.abs(pitch)
    i1 = int(np.argmax(mag))
    peak = float(mag[i1])
    if peak == 0.0:
        return float(time[i1]), float(time[i1])
    above = np.flatnonzero(mag > DECAY_FRACTION * peak)
    i_last = int(above[-1])
    # The response must stay below the threshold over at least the last tenth of the record,
    # so that a growing oscillation that happens to end near a zero crossing is not "decayed".
    if i_last >= len(time) - 1 or time[-1] - time[i_last + 1] < 0.1 * (time[-1] - time[0]):
        return float(time[i1]), None
    return float(time[i1]), float(time[i_last + 1])


def average_positive_power(time: FloatArray, power: FloatArray, t1: float, t2: float) -> float:
    """(1/(t̄₂ − t̄₁)) ∫_{t̄₁}^{t̄₂} max(P, 0) dt̄ for power sampled at ``time`` (trapezoids).

    Parameters
    ----------
    time : ndarray, shape (nt,)
    power : ndarray, shape (nt,)
        Instantaneous power at the samples.
    t1, t2 : float
        Averaging window.
    """
    if t2 <= t1:
        return 0.0
    sel = (time >= t1 - 1e-12) & (time <= t2 + 1e-12)
    if np.count_nonzero(sel) < 2:
        return 0.0
    p = np.maximum(power[sel], 0.0)
    return float(np.trapezoid(p, time[sel]) / (t2 - t1))


def average_positive_step_power(
    time: FloatArray, step_power: FloatArray, t1: float, t2: float
) -> float:
    """Eq. (17)'s average for power given as step averages, negative steps neglected.

    Parameters
    ----------
    time : ndarray, shape (N,)
        Sample times; step k spans [time[k], time[k+1]).
    step_power : ndarray, shape (N − 1,)
        Mean power over each step (exact for a held hinge moment: H̄_k (β_{k+1} − β_k)/Δt̄).
    t1, t2 : float
        Window; the steps that start in [t̄₁, t̄₂) are summed.
    """
    if t2 <= t1:
        return 0.0
    starts = time[:-1]
    sel = (starts >= t1 - 1e-12) & (starts < t2 - 1e-12)
    widths = np.diff(time)[sel]
    return float(np.sum(np.maximum(step_power[sel], 0.0) * widths) / (t2 - t1))


def aerodynamic_hinge_moment(
    model: AeroelasticModel,
    a: FloatArray,
    b: FloatArray,
    directions: FloatArray,
    time: FloatArray,
    states: FloatArray,
    inputs: FloatArray,
    flap_index: int,
    gust: tuple[FloatArray, Signal] | None = None,
) -> FloatArray:
    """The aerodynamic hinge moment H̄_a = 2(V̄²/πμ) C_h along a response (Eq. 16), shape (N,).

    Read off the flap's equation of motion (Eq. 1): (V̄²/πμ){−C_l, 2C_m, 2C_h} =
    M̄ q'' + C̄ q' + K̄ q − F u, with q'' from x' = A x + B u (+ the gust input) and F the
    inputs' generalized-force directions, so it contains every aerodynamic term of the model
    (RFA lags, apparent mass, gust) exactly.

    Parameters
    ----------
    a, b : ndarray
        A (n, n) and B_u (n, m) of the simulated plant.
    directions : ndarray, shape (dof, m)
        Generalized-force direction of each input on q.
    time : ndarray, shape (N,)
    states : ndarray, shape (N, n)
    inputs : ndarray, shape (N, m)
        The inputs applied (held over each step).
    flap_index : int
        Index of β in q.
    """
    n = model.dof
    x = states
    rates = x @ a.T + inputs @ np.asarray(b).T
    if gust is not None:
        b_g, signal = gust
        rates = rates + np.atleast_2d(signal(time)) @ b_g.T
    section = model.section
    q, qd, qdd = x[:, :n], x[:, n : 2 * n], rates[:, n : 2 * n]
    structural = (
        qdd @ section.mass_matrix().T
        + qd @ section.damping_matrix().T
        + q @ section.stiffness_matrix().T
    )
    forces = inputs @ np.asarray(directions).T
    return np.asarray(structural[:, flap_index] - forces[:, flap_index])


__all__ = [
    "DECAY_FRACTION",
    "OVERFLOW",
    "aerodynamic_hinge_moment",
    "average_positive_power",
    "average_positive_step_power",
    "finite_part",
    "response_window",
]
