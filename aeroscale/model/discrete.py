"""Sampling a linear plant: zero-order hold, Van Loan's noise integral, the sampling interval.

The time loop (:mod:`aeroscale.model.timeloop`) marches x_{k+1} = Φ x_k + Γ u_k, exact for an
input held over each step Δt̄ (Φ = e^{AΔt̄}, Γ = ∫₀^Δt̄ e^{Aτ} dτ B); the Kalman filter also needs
the discrete process-noise covariance Q_d of a white noise of intensity V₁ (Van Loan 1978).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from aeroscale.contracts import ComplexArray, DiscretePlant, FloatArray, LinearLaw, Plant

#: Default Δt̄, justified by the convergence check in tests/test_simulation.py.
DEFAULT_TIME_STEP = 0.04
#: Auto Δt̄ is also capped so that Δt̄·ρ(A − BK) ≤ this (sample-and-hold accuracy).
MAX_STEP_TIMES_RADIUS = 0.2


def zoh(a: FloatArray, b: FloatArray, dt: float) -> tuple[FloatArray, FloatArray]:
    """Exact zero-order-hold discretisation.

    Hand-written, beside ``scipy.signal.cont2discrete`` and ``control.c2d``, which compute the
    same single ``expm`` of the augmented matrix [[A, B], [0, 0]]Δt̄ (tests/test_simulation.py
    compares the three to round-off). Measured on the 18-state plant (benchmarks/bench_zoh.py,
    CPU medians, one BLAS thread): this 23–33 µs, ``cont2discrete`` 28–40 µs, ``control.c2d``
    140–240 µs. Against SciPy cost is no reason (within the noise of a shared machine): it is
    kept because it takes (A, B) alone, where ``cont2discrete`` wants dummy C and D and returns
    five arrays, and the time loop calls it for the free and locked plants and the gust input.

    Parameters
    ----------
    a : ndarray, shape (n, n)
    b : ndarray, shape (n, m)
    dt : float
        Step Δt̄.

    Returns
    -------
    phi : ndarray, shape (n, n)
        e^{A Δt̄}.
    gamma : ndarray, shape (n, m)
        ∫₀^Δt̄ e^{Aτ} dτ B, from expm([[A, B], [0, 0]] Δt̄).
    """
    n = a.shape[0]
    b = np.asarray(b, dtype=float).reshape(n, -1)
    m = b.shape[1]
    aug = np.zeros((n + m, n + m))
    aug[:n, :n] = a
    aug[:n, n:] = b
    import scipy.linalg  # lazy: a stored run's report imports the time-loop types only

    e = scipy.linalg.expm(aug * dt)
    return e[:n, :n].copy(), e[:n, n:].copy()


def discretize(plant: Plant, dt: float) -> DiscretePlant:
    """The plant sampled with a zero-order hold on its control inputs."""
    phi, gamma = zoh(plant.a, plant.b_u, dt)
    return DiscretePlant(plant=plant, time_step=dt, phi=phi, gamma_u=gamma)


def van_loan(
    a: FloatArray, noise_intensity: FloatArray, dt: float
) -> tuple[FloatArray, FloatArray]:
    """Discrete process-noise covariance of x' = A x + w, E[w wᵀ] = V₁ δ (Van Loan 1978).

    Delegates to ``filterpy.common.van_loan_discretization(F, G, dt)``, whose model is
    x' = F x + G u with u a *unit* white noise, so G Gᵀ = V₁: G is V₁'s symmetric square root
    (V₁ is positive semi-definite). filterpy does not symmetrise Q_d; this does.

    Returns
    -------
    phi : ndarray, shape (n, n)
        e^{A Δt̄}.
    qd : ndarray, shape (n, n)
        ∫₀^Δt̄ e^{Aτ} V₁ e^{Aᵀτ} dτ, symmetric.
    """
    from filterpy.common import van_loan_discretization  # lazy: filterpy costs ~0.1 s to import

    intensity = np.asarray(noise_intensity, dtype=float)
    if np.count_nonzero(intensity - np.diag(np.diag(intensity))) == 0:
        root = np.diag(np.sqrt(np.maximum(np.diag(intensity), 0.0)))
    else:
        values, vectors = np.linalg.eigh(0.5 * (intensity + intensity.T))
        root = vectors * np.sqrt(np.maximum(values, 0.0))
    phi, qd = van_loan_discretization(np.asarray(a, dtype=float), root, dt)
    return np.array(phi, dtype=float), 0.5 * (qd + qd.T)


def closed_loop_eigenvalues(
    a: FloatArray, b: FloatArray, gain: FloatArray | LinearLaw
) -> ComplexArray:
    """Eigenvalues of A − B K (Eq. 13), in units of ω_α, sorted by decreasing real part; of
    the closed loop on {x, x_k} (:meth:`LinearLaw.closed`) for a law with states."""
    n = a.shape[0]
    if isinstance(gain, LinearLaw):
        ev = np.linalg.eigvals(gain.closed(a, b))
    else:
        ev = np.linalg.eigvals(a - np.asarray(b).reshape(n, -1) @ np.atleast_2d(gain))
    return np.asarray(ev[np.argsort(-ev.real)], dtype=np.complex128)


def default_time_step(closed_loop: NDArray[np.complex128]) -> float:
    """Δt̄ = min(0.04, 0.2/ρ(A − BK))."""
    radius = float(np.max(np.abs(closed_loop))) if closed_loop.size else 0.0
    if radius <= 0.0:
        return DEFAULT_TIME_STEP
    return min(DEFAULT_TIME_STEP, MAX_STEP_TIMES_RADIUS / radius)


__all__ = [
    "DEFAULT_TIME_STEP",
    "MAX_STEP_TIMES_RADIUS",
    "closed_loop_eigenvalues",
    "default_time_step",
    "discretize",
    "van_loan",
    "zoh",
]
