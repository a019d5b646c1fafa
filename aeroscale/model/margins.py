"""Stability margins of a feedback loop broken at the actuator commands (docs/theory.md §10).

The loop transfer L(s) = C_L (sI − A_L)⁻¹ B_L (D = 0) is in python-control's negative-feedback
convention: the closed loop is x' = (A_L − B_L C_L) x, ``control.feedback(L)``. Time and
frequency are nondimensional (t̄ = ω_α t; ω̄ = ω/ω_α).

- **Full-state law** u = −K x: A_L = A, B_L = B, C_L = K.
- **Observer in the loop** (LQG): the controller sees the measurements y = C x only and its
  observer is driven by the command it issues itself, x̂' = A_o x̂ + B_o u + L (y − C x̂),
  u = −K x̂; states {x, x̂}: A_L = [[A, 0], [L C, A_o − B_o K − L C]], B_L = [B; 0],
  C_L = [0, K].
- **A law with states of its own** (x_k' = A_k x_k + B_k x, u = −(C_k x_k + D x): a
  ``statespace`` controller): the law's states join the loop's, A_L = [[A, 0], [B_k, A_k]],
  B_L = [B; 0], C_L = [D, C_k] (with the observer, x̂ in place of x; :func:`observer_loop`).
- **One input at a time**: loop j broken with the other loops closed,
  (A_L − B_L,¬j C_L,¬j, B_L,j, C_L,j).

Classical margins of a single loop, exactly rather than on a frequency grid: the gain
crossovers |L(jω̄)| = 1 are the imaginary eigenvalues of the Hamiltonian
[[A, −B Bᵀ], [Cᵀ C, −Aᵀ]] (the zeros of 1 − L(−s) L(s)); the phase crossovers, where L(jω̄) is
real, are the imaginary zeros of L(s) − L(−s) (the finite generalized eigenvalues of its
Rosenbrock pencil) and ω̄ = 0. Each is polished on |L| − 1 or Im L. Python-control's
``stability_margins`` finds the same crossings from the transfer function's polynomials, which
lose accuracy past about 20 states (measured: on the 36-state observer loop of
``full_scale_control.toml`` at V̄_F it reports gain crossovers where |L| = 0.77); the tests
compare the two where the polynomials are accurate.

Disk margin (balanced, skew σ = 0): α = 1 / max_ω̄ σ̄(S(jω̄) − ½ I), S = (I + L)⁻¹, over a
logarithmic grid refined around its peak; for several inputs σ̄ is the largest singular value,
so α is the disk margin of a simultaneous, possibly coupled, perturbation of every channel (a
lower bound of the independent-channel one, whose structured singular value python-control
computes only with slycot).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from aeroscale.contracts import FloatArray, LinearLaw

#: A Hamiltonian or pencil eigenvalue λ is taken as imaginary when |Re λ| ≤ this·(1 + |λ|).
IMAGINARY_TOLERANCE = 1e-6
#: Frequencies ω̄ of the disk margin's grid: 10^-3 … 10^3 (the section's modes lie near 0.1–5,
#: the aerodynamic lags at γ V̄ ≲ 10), with the loop's own pole and crossover frequencies added.
DISK_GRID = np.logspace(-3.0, 3.0, 481)


@dataclass(frozen=True)
class Loop:
    """L(s) = C (sI − A)⁻¹ B, square (m × m), negative-feedback convention."""

    a: FloatArray
    b: FloatArray
    c: FloatArray

    @property
    def n_inputs(self) -> int:
        return int(self.b.shape[1])

    def channel(self, j: int) -> Loop:
        """Loop j alone, the others closed."""
        others = [i for i in range(self.n_inputs) if i != j]
        a = self.a - self.b[:, others] @ self.c[others, :]
        return Loop(a, self.b[:, [j]], self.c[[j], :])

    def closed(self) -> FloatArray:
        """A_L − B_L C_L, the closed loop."""
        return np.asarray(self.a - self.b @ self.c)

    def response(self, omega: FloatArray) -> np.ndarray:
        """L(jω̄), shape (len(omega), m, m)."""
        w = np.asarray(omega, dtype=float).reshape(-1, 1, 1)
        n = self.a.shape[0]
        # one batched solve over the frequencies (np.linalg.solve broadcasts)
        resolvent = np.linalg.solve(
            1j * w * np.eye(n) - self.a, np.broadcast_to(self.b, (w.size, *self.b.shape))
        )
        return np.asarray(self.c @ resolvent)


def full_state_loop(
    a: FloatArray, b: FloatArray, gain: FloatArray, law: LinearLaw | None = None
) -> Loop:
    """L = K (sI − A)⁻¹ B of u = −K x; with a law with states of its own
    (x_k' = A_k x_k + B_k x, u = −(C_k x_k + D x)), L = K(s) (sI − A)⁻¹ B with
    K(s) = C_k (sI − A_k)⁻¹ B_k + D: states {x, x_k}, A_L = [[A, 0], [B_k, A_k]],
    B_L = [B; 0], C_L = [D, C_k]."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    if law is None or not law.n_states:
        return Loop(a, b, np.atleast_2d(gain).astype(float))
    n, m = b.shape
    nk = law.n_states
    a_l = np.block([[a, np.zeros((n, nk))], [law.b, law.a]])
    return Loop(a_l, np.vstack([b, np.zeros((nk, m))]), np.hstack([law.d, law.c]))


def observer_loop(
    a: FloatArray,
    b: FloatArray,
    gain: FloatArray,
    model_a: FloatArray,
    model_b: FloatArray,
    c: FloatArray,
    observer_gain: FloatArray,
    law: LinearLaw | None = None,
) -> Loop:
    """L of the law u = −K x̂ with the observer x̂' = A_o x̂ + B_o u + L (y − C x̂) driven by its
    own command (states {x, x̂}); with a law with states of its own, u = −(C_k x_k + D x̂),
    x_k' = A_k x_k + B_k x̂ (states {x, x̂, x_k}):
    A_L = [[A, 0, 0], [L C, A_o − B_o D − L C, −B_o C_k], [0, B_k, A_k]], C_L = [0, D, C_k]."""
    n, m = b.shape
    k = np.atleast_2d(gain) if law is None else law.d
    lc = observer_gain @ c
    a_l = np.block([[a, np.zeros((n, n))], [lc, model_a - model_b @ k - lc]])
    b_l = np.vstack([b, np.zeros((n, m))])
    c_l = np.hstack([np.zeros((m, n)), k])
    if law is not None and law.n_states:
        nk = law.n_states
        a_l = np.block(
            [
                [a_l, np.vstack([np.zeros((n, nk)), -model_b @ law.c])],
                [np.zeros((nk, n)), law.b, law.a],
            ]
        )
        b_l = np.vstack([b_l, np.zeros((nk, m))])
        c_l = np.hstack([c_l, law.c])
    return Loop(a_l, b_l, c_l)


@dataclass(frozen=True)
class Margins:
    """One loop's margins (frequencies ω̄ in units of ω_α, delays in t̄; ``inf`` when the
    quantity is unbounded, ``nan`` when undefined).

    Attributes
    ----------
    gain_margin : (float, float)
        Lower and upper gain factors k (k < 1 < k_upper) between which the loop k·L is
        stable; 0 and ``inf`` when unbounded.
    phase_margin : float
        Smallest |phase change| (deg) at a gain crossover that puts L on −1; ``inf`` without
        a crossover.
    gain_crossover, phase_crossover : float
        ω̄ of the phase margin, and of the gain margin nearer to 1 in dB (``nan``: none).
    disk_margin : float
        α of the balanced disk margin.
    disk_gain_margin : (float, float)
        γ_min, γ_max of the disk (gain factors).
    disk_phase_margin : float
        Degrees.
    disk_frequency : float
        ω̄ of the disk margin.
    delay_margin : float
        t̄ of the smallest loop delay that destabilises (``inf`` without a crossover).
    crossovers : tuple
        Every gain crossover ω̄ with its signed phase margin (deg), and every phase crossover
        ω̄ with its gain factor (python-control's ``returnall`` lists).
    """

    gain_margin: tuple[float, float]
    phase_margin: float
    gain_crossover: float
    phase_crossover: float
    disk_margin: float
    disk_gain_margin: tuple[float, float]
    disk_phase_margin: float
    disk_frequency: float
    delay_margin: float
    gain_crossovers: tuple[tuple[float, float], ...] = ()
    phase_crossovers: tuple[tuple[float, float], ...] = ()
    #: ω̄ of the disk margin's grid and L(jω̄) there, shape (N,) or (N, m, m): the Nyquist plot.
    omega: FloatArray = field(default_factory=lambda: np.zeros(0))
    response: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=complex))


def _siso(loop: Loop, omega: float) -> complex:
    n = loop.a.shape[0]
    return complex((loop.c @ np.linalg.solve(1j * omega * np.eye(n) - loop.a, loop.b))[0, 0])


def _imaginary(values: np.ndarray) -> list[float]:
    """The ω̄ ≥ 0 of the (nearly) imaginary finite values, deduplicated."""
    values = values[np.isfinite(values)]
    picked = values[np.abs(values.real) <= IMAGINARY_TOLERANCE * (1.0 + np.abs(values))]
    out: list[float] = []
    for w in sorted(abs(float(v.imag)) for v in picked):
        if not out or w - out[-1] > 1e-9 * (1.0 + w):
            out.append(w)
    return out


def _polish(f: Callable[[float], float], w: float) -> float:
    """A root of f near w: Brent's method in a bracket of ±1e-6 relative where f changes sign
    there (a tangent crossing keeps w)."""
    from scipy.optimize import brentq  # lazy: scipy.optimize is a heavy import

    h = 1e-6 * max(w, 1e-9)
    lo, hi = max(w - h, 0.0), w + h
    flo, fhi = f(lo), f(hi)
    if flo == 0.0:
        return lo
    if flo * fhi < 0.0:
        return float(brentq(f, lo, hi, xtol=1e-15, rtol=4 * np.finfo(float).eps))
    return w


def gain_crossovers(loop: Loop) -> list[float]:
    """ω̄ where |L(jω̄)| = 1 (single loop)."""
    a, b, c = loop.a, loop.b, loop.c
    h = np.block([[a, -b @ b.T], [c.T @ c, -a.T]])
    candidates = _imaginary(np.linalg.eigvals(h))
    out = []
    for w in candidates:
        w = _polish(lambda x: abs(_siso(loop, x)) - 1.0, w)
        if abs(abs(_siso(loop, w)) - 1.0) < 1e-6:
            out.append(w)
    return out


def phase_crossovers(loop: Loop) -> list[float]:
    """ω̄ ≥ 0 where L(jω̄) is real (single loop), ω̄ = 0 included when A is nonsingular."""
    a, b, c = loop.a, loop.b, loop.c
    n = a.shape[0]
    a_psi = np.block([[a, np.zeros((n, n))], [np.zeros((n, n)), -a]])
    b_psi = np.vstack([b, b])
    c_psi = np.hstack([c, c])
    size = 2 * n + 1
    pencil_a = np.zeros((size, size))
    pencil_a[: 2 * n, : 2 * n] = a_psi
    pencil_a[: 2 * n, 2 * n :] = b_psi
    pencil_a[2 * n :, : 2 * n] = c_psi
    pencil_e = np.zeros((size, size))
    pencil_e[: 2 * n, : 2 * n] = np.eye(2 * n)
    with np.errstate(divide="ignore", invalid="ignore"):
        import scipy.linalg  # lazy: a stored run's report reads LoopResponse, solves nothing

        zeros = scipy.linalg.eigvals(pencil_a, pencil_e)
    candidates = [w for w in _imaginary(zeros) if w > 0.0]
    out = []
    for w in candidates:
        w = _polish(lambda x: _siso(loop, x).imag, w)
        value = _siso(loop, w)
        if abs(value.imag) <= 1e-7 * max(abs(value), 1e-300):
            out.append(w)
    if np.linalg.cond(a) < 1e12:
        out.insert(0, 0.0)
    return out


def _sensitivity_peak(loop: Loop, omega: FloatArray) -> tuple[float, float, np.ndarray]:
    """max_ω̄ σ̄(S − ½ I) and its ω̄, on the grid then refined between the peak's neighbours;
    and L(jω̄) on the grid."""
    from scipy.optimize import minimize_scalar  # lazy: scipy.optimize is a heavy import

    eye = np.eye(loop.n_inputs)

    def peaks(response: np.ndarray) -> FloatArray:
        s = np.linalg.inv(eye + response)
        return np.asarray(np.linalg.norm(s - 0.5 * eye, 2, axis=(1, 2)))

    def peak(w: float) -> float:
        return float(peaks(loop.response(np.array([w])))[0])

    on_grid = loop.response(omega)
    values = peaks(on_grid)
    i = int(np.argmax(values))
    lo, hi = float(omega[max(i - 1, 0)]), float(omega[min(i + 1, len(omega) - 1)])
    best_w, best = float(omega[i]), float(values[i])
    if hi > lo:
        found = minimize_scalar(
            lambda w: -peak(w), bounds=(lo, hi), method="bounded", options={"xatol": 1e-12}
        )
        if -found.fun > best:
            best_w, best = float(found.x), float(-found.fun)
    return best, best_w, on_grid


def disk_grid(loop: Loop, extra: list[float]) -> FloatArray:
    """The disk margin's ω̄ grid: :data:`DISK_GRID`, the loop's open- and closed-loop pole
    frequencies and ``extra``."""
    poles = np.concatenate([np.linalg.eigvals(loop.a), np.linalg.eigvals(loop.closed())])
    own = np.abs(poles.imag)
    own = own[(own > DISK_GRID[0]) & (own < DISK_GRID[-1])]
    return np.unique(np.concatenate([DISK_GRID, own, np.asarray(extra, dtype=float)]))


@dataclass(frozen=True)
class Disk:
    """A balanced disk margin, as ``control.disk_margins(L, [ω̄], skew=0)`` computes it."""

    alpha: float
    gains: tuple[float, float]
    phase: float
    frequency: float
    omega: FloatArray
    response: np.ndarray


def disk(loop: Loop, extra: Sequence[float] = ()) -> Disk:
    """The balanced disk margin α = 1/max σ̄(S − ½I), its gain factors (γ_min, γ_max),
    phase margin (deg) and ω̄; with the grid and L(jω̄) on it."""
    omega = disk_grid(loop, list(extra))
    peak, w, response = _sensitivity_peak(loop, omega)
    alpha = 1.0 / peak
    gamma_min = (1.0 - 0.5 * alpha) / (1.0 + 0.5 * alpha)
    gamma_max = math.inf if alpha >= 2.0 else (1.0 + 0.5 * alpha) / (1.0 - 0.5 * alpha)
    if math.isinf(gamma_max):
        phase = 90.0
    else:
        cosine = (1.0 + gamma_min * gamma_max) / (gamma_min + gamma_max)
        phase = math.inf if abs(cosine) >= 1.0 else math.degrees(math.acos(cosine))
    return Disk(alpha, (max(gamma_min, 0.0), gamma_max), phase, w, omega, response)


def siso_margins(loop: Loop) -> Margins:
    """Classical, disk and delay margins of a single loop."""
    gains = gain_crossovers(loop)
    phases = phase_crossovers(loop)
    signed = []
    delays = []
    for w in gains:
        angle = math.degrees(np.angle(_siso(loop, w)))
        pm = (angle % 360.0) - 180.0  # python-control's convention, in [−180, 180)
        signed.append((w, pm))
        lag = math.radians((angle + 180.0) % 360.0)
        if w > 0.0:
            delays.append(lag / w)
    factors = []
    for w in phases:
        value = _siso(loop, w)
        if value.real < 0.0:
            factors.append((w, 1.0 / abs(value)))
    lower = max((k for _, k in factors if k < 1.0), default=0.0)
    upper = min((k for _, k in factors if k > 1.0), default=math.inf)
    if factors:
        w_gm = min(factors, key=lambda item: abs(math.log(item[1])))[0]
    else:
        w_gm = math.nan
    if signed:
        w_pm, pm = min(signed, key=lambda item: abs(item[1]))
        phase_margin = abs(pm)
    else:
        w_pm, phase_margin = math.nan, math.inf
    d = disk(loop, [*gains, *phases])
    return Margins(
        gain_margin=(lower, upper),
        phase_margin=phase_margin,
        gain_crossover=w_pm,
        phase_crossover=w_gm,
        disk_margin=d.alpha,
        disk_gain_margin=d.gains,
        disk_phase_margin=d.phase,
        disk_frequency=d.frequency,
        delay_margin=min(delays, default=math.inf),
        gain_crossovers=tuple(signed),
        phase_crossovers=tuple(factors),
        omega=d.omega,
        response=d.response[:, 0, 0],
    )


def mimo_disk_margins(loop: Loop) -> Margins:
    """The simultaneous (all-channel) disk margin; the classical keys are undefined (nan)."""
    d = disk(loop)
    nan = math.nan
    return Margins(
        gain_margin=(nan, nan),
        phase_margin=nan,
        gain_crossover=nan,
        phase_crossover=nan,
        disk_margin=d.alpha,
        disk_gain_margin=d.gains,
        disk_phase_margin=d.phase,
        disk_frequency=d.frequency,
        delay_margin=nan,
        omega=d.omega,
        response=d.response,
    )


@dataclass(frozen=True)
class LoopResponse:
    """One loop's frequency response at one closed-loop point, for the Nyquist plot.

    Attributes
    ----------
    speed, speed_ratio : float
        V̄ and V̄/V̄_F of the point.
    law : str
        ``"full-state"`` or ``"observer"``.
    loop : str
        The input whose loop is broken (the others closed).
    omega : ndarray, shape (N,)
        ω̄ (units of ω_α).
    response : ndarray, shape (N,), complex
        L(jω̄).
    """

    speed: float
    speed_ratio: float
    law: str
    loop: str
    omega: FloatArray
    response: np.ndarray


def decibels(factor: float) -> float:
    """20 log₁₀ k (−inf for 0, inf for inf, nan for nan)."""
    if math.isnan(factor):
        return math.nan
    if factor <= 0.0:
        return -math.inf
    return 20.0 * math.log10(factor) if math.isfinite(factor) else math.inf


__all__ = [
    "DISK_GRID",
    "Disk",
    "Loop",
    "LoopResponse",
    "Margins",
    "decibels",
    "disk",
    "full_state_loop",
    "gain_crossovers",
    "mimo_disk_margins",
    "observer_loop",
    "phase_crossovers",
    "siso_margins",
]
