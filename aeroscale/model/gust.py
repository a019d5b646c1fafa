"""The 1−cos vertical gust: its input matrix B_g and its signal w(t̄).

The gust w_g (upward positive) is a uniform downwash over the chord, aerodynamically identical
to a plunge velocity ḣ = w_g imposed on the air but not on the structure; with
ξ'_g = w_g/(b ω_α) its loads through the RFA's plunge column are
(V̄²/πμ)[C₁ ξ'_g/V̄ + C₂ ξ''_g/V̄² + D̄ η_g], with the lag states driven by E ξ'_g. The
approximations: no gust penetration (Küssner) lag — the whole chord sees the gust at once, valid
for gust lengths ≫ chord — and the C₀ plunge column (zero for exact loads) is not applied.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from aeroscale.contracts import FloatArray
from aeroscale.model.statespace import AeroelasticModel

#: w(t̄) for an array of times (nt,) → (nt, n_w).
Signal = Callable[[FloatArray], FloatArray]

#: Names of the gust inputs w = {ξ'_g, ξ''_g}.
GUST_INPUTS = ("gust_velocity", "gust_acceleration")


def gust_input(model: AeroelasticModel, speed: float) -> FloatArray:
    """B_g of the gust inputs w = {ξ'_g, ξ''_g}, shape (n_states, 2).

    ξ'_g = w_g/(b ω_α) is the equivalent plunge velocity of the downwash (upward gust positive).
    """
    n = model.dof
    mu = model.section.mass_ratio
    mass = model.aerodynamic_mass_matrix()
    bg = np.zeros((model.n_states, 2))
    bg[n : 2 * n, 0] = np.linalg.solve(mass, (speed / (math.pi * mu)) * model.rfa.c1[:, 0])
    bg[n : 2 * n, 1] = np.linalg.solve(mass, (1.0 / (math.pi * mu)) * model.rfa.c2[:, 0])
    if model.rfa.n_lag_states:
        bg[2 * n :, 0] = model.rfa.e[:, 0]
    return bg


def gust_signal(amplitude: float, length: float, start: float, speed: float) -> Signal:
    """w(t̄) = {ξ'_g, ξ''_g} of a 1−cos gust at V̄.

    Parameters
    ----------
    amplitude : float
        Peak gust velocity w₀/(b ω_α), nondimensional.
    length : float
        Gust length in semichords (the full 1−cos wavelength).
    start : float
        t̄₀ at which the gust starts.
    speed : float
        V̄.
    """
    w0 = amplitude
    period = length / speed
    omega = 2.0 * math.pi / period
    t0 = start

    def signal(t: FloatArray) -> FloatArray:
        tau = np.asarray(t) - t0
        inside = (tau >= 0.0) & (tau <= period)
        rate = np.where(inside, 0.5 * w0 * (1.0 - np.cos(omega * tau)), 0.0)
        accel = np.where(inside, 0.5 * w0 * omega * np.sin(omega * tau), 0.0)
        return np.column_stack([rate, accel])

    return signal


__all__ = ["GUST_INPUTS", "Signal", "gust_input", "gust_signal"]
