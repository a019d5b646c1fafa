"""Closed-loop time simulation with actuator saturation, hinge moment and power (Eqs. 16–17, 21).

The plant is the aeroelastic state space of Eqs. (7) and (9),

    x' = A(V̄) x + B u + B_g w,      x = {q, q', η_a},   t̄ = ω_α t,

discretised exactly for a zero-order-hold input over Δt̄ (Φ = e^{AΔt̄}, Γ = ∫₀^Δt̄ e^{Aτ} dτ B,
computed once per speed from one matrix exponential of the augmented matrix). The controller
is sampled: u_k = −K x_k (or −K x̂_k with an observer) is held over [t̄_k, t̄_{k+1}). The only
nonlinearity is the actuator saturation:

1. **Hinge moment**: the command is clipped to |H̄| ≤ H̄_max (the actuator's force limit).
2. **Rate stop**: from the exact discrete map, β'_{k+1} = Φ_β' x_k + Γ_β' u is affine in u, so
   |β'_{k+1}| ≤ β'_max is an interval of u; a command outside it is reduced to the value that
   brings the rate exactly to the limit at the next sample.
3. **Deflection stop, landing**: likewise β_{k+1} = Φ_β x_k + Γ_β u; a command that would carry
   the flap past β_max is reduced to the value that lands it on β_max at the next sample
   (deflection has priority over the rate). If the flap then moves into the stop, an inelastic
   impact — an impulsive reaction that changes only q' (by M⁻¹ e_β J, never q or η_a) — brings
   β' to 0 and the flap is locked.
4. **Deflection stop, locked**: β = ±β_max, β' = 0; the stop's reaction keeps β'' = 0, so the
   motion is x' = P A x + P B_g w with P = I − B e_β'ᵀ/B_β' (the actuator's moment drops out),
   discretised exactly. At each sample, if the free step with the actuator's moment would
   leave β inside the limit, the flap is released. This model never inverts the sampled plant
   from u to β while on the stop: that inversion (relative degree 2, a sampling zero near −1)
   amplified rounding at every step (docs/theory.md §9.5).
5. The actuator moment stays within H̄_max; the excess a landing needs, and the held
   equivalent of the reaction while locked, is the mechanical stop's (``stop_moment``).

Limits are therefore never exceeded at the samples (to a relative 1e-12 margin kept inside
them for rounding). Between samples the exact motion can overshoot by O(Δt̄²) — not
represented.

Disturbances: an initial pitch rate α'(0) (case I), an initial pitch angle α(0) (case II), or a
1−cos vertical gust. The gust w_g (upward positive) is a uniform downwash over the chord,
aerodynamically identical to a plunge velocity ḣ = w_g imposed on the air but not on the
structure; with ξ'_g = w_g/(b ω_α) its loads through the RFA's plunge column are
(V̄²/πμ)[C₁ ξ'_g/V̄ + C₂ ξ''_g/V̄² + D̄ η_g], with the lag states driven by E ξ'_g. The
approximations: no gust penetration (Küssner) lag — the whole chord sees the gust at once, valid
for gust lengths ≫ chord — and the C₀ plunge column (zero for exact loads) is not applied.

Metrics: the actuator hinge moment H̄ = H/(m b² ω_α²) (Eq. 16), instantaneous power
P̄ = H̄ β' and C_P = P̄ πμ/(2V̄²) (Eq. 17), and the average power of Eq. (17) over
[t̄₁, t̄₂] — t̄₁ the time of the pitch maximum, t̄₂ the time after which |α| stays below 10% of
it — with negative power (energy returned by the flow) neglected.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Annotated, Any, Literal, Protocol

import numpy as np
import scipy.linalg
from numpy.typing import NDArray
from pydantic import Field, field_validator, model_validator

from aeroscale.errors import AnalysisError
from aeroscale.resources import MAX_SIMULATION_SAMPLES
from aeroscale.settings import Settings, setting

if TYPE_CHECKING:
    from aeroscale.model.section import Scales
    from aeroscale.model.statespace import AeroelasticModel
    from aeroscale.providers import ActuatorProvider, ControllerProvider, ObserverProvider

Matrix = NDArray[np.float64]
Vector = NDArray[np.float64]

#: Default Δt̄, justified by the convergence check in tests/test_simulation.py.
DEFAULT_TIME_STEP = 0.04
#: Auto Δt̄ is also capped so that Δt̄·ρ(A − BK) ≤ this (sample-and-hold accuracy).
MAX_STEP_TIMES_RADIUS = 0.2
#: Limits are enforced this much (relatively) inside their declared value, for rounding.
LIMIT_MARGIN = 1e-12
#: Fraction of the pitch maximum that defines t̄₂ (Eq. 17: "reduced by 90%").
DECAY_FRACTION = 0.1

# Saturation codes, one bit per active limit in a step.
SAT_HINGE = 1
SAT_DEFLECTION = 2
SAT_RATE = 4
SAT_STOP = 8
SAT_IMPULSE = 16


# ---------------------------------------------------------------------------------------------
# Settings of one [[simulation]] entry
# ---------------------------------------------------------------------------------------------


class PitchRateDisturbance(Settings):
    """Initial pitch rate α'(0) (the paper's case I: "10 deg/s")."""

    kind: Literal["pitch-rate"] = setting(description="An initial pitch rate.")
    value: float = setting(
        description="Initial pitch rate dα/dt (dimensional; divided by ω_α).",
        unit="rad/s",
        examples=["10 deg/s"],
    )


class PitchStepDisturbance(Settings):
    """Initial pitch angle α(0) (the paper's case II: "0.9 deg")."""

    kind: Literal["pitch-step"] = setting(description="An initial pitch angle.")
    value: float = setting(
        description="Initial pitch angle α(0).", unit="rad", examples=["0.9 deg"]
    )


class GustDisturbance(Settings):
    """A 1−cos vertical gust, w_g(t) = (w₀/2)(1 − cos 2π(t − t₀)/T) for t₀ ≤ t ≤ t₀ + T."""

    kind: Literal["1-cos"] = setting(description="A 1−cos vertical gust.")
    amplitude: float = setting(
        description="Peak gust velocity w₀, upward positive.",
        unit="m/s",
        examples=["12.5 ft/s"],
    )
    length: float | None = setting(
        None,
        description="Gust length V·T (the full 1−cos wavelength).",
        unit="m",
        gt=0.0,
        examples=["50 ft"],
    )
    length_semichords: float | None = setting(
        None,
        description="Gust length in semichords (instead of `length`).",
        gt=0.0,
    )
    start: float = setting(0.0, description="Start time t̄₀ of the gust.", ge=0.0)

    @model_validator(mode="after")
    def _one_length(self) -> GustDisturbance:
        if (self.length is None) == (self.length_semichords is None):
            raise ValueError('give exactly one of `length` (e.g. "50 ft") or `length_semichords`')
        return self


Disturbance = Annotated[
    PitchRateDisturbance | PitchStepDisturbance | GustDisturbance, Field(discriminator="kind")
]
DISTURBANCE_KINDS = ("pitch-rate", "pitch-step", "1-cos")


class SimulationSettings(Settings):
    """One ``[[simulation]]`` entry: a disturbance simulated at several speeds."""

    name: str = setting(description="Name of the simulation, used in results.", examples=["case-I"])
    disturbance: Disturbance = setting(
        description='What starts the response: kind = "pitch-rate", "pitch-step" or '
        '"1-cos", with that kind\'s keys.'
    )
    speed_ratios: list[Annotated[float, Field(gt=0.0)]] = setting(
        description="Speeds to simulate, as multiples of the open-loop flutter speed.",
        examples=[[1.0, 1.025, 1.05]],
    )
    duration: float = setting(description="Simulated time t̄ = ω_α t.", gt=0.0)
    time_step: float | None = setting(
        None,
        description=f"Sampling interval Δt̄ of the plant and controller (default "
        f"{DEFAULT_TIME_STEP:g}, reduced if Δt̄·ρ(A−BK) > {MAX_STEP_TIMES_RADIUS:g}).",
        gt=0.0,
    )
    observer: bool | None = setting(
        None,
        description="Feed back the observer's estimate (true) or the exact state (false); "
        "default: the estimate when the case has an [observer].",
    )

    @field_validator("disturbance", mode="before")
    @classmethod
    def _known_kind(cls, value: Any) -> Any:
        if isinstance(value, dict) and value.get("kind") not in DISTURBANCE_KINDS:
            from aeroscale.errors import did_you_mean

            kind = value.get("kind")
            hint = did_you_mean(str(kind), DISTURBANCE_KINDS) if kind is not None else None
            known = ", ".join(f'"{k}"' for k in DISTURBANCE_KINDS)
            text = "missing disturbance kind" if kind is None else f'unknown kind "{kind}"'
            advice = f"{hint} " if hint else ""
            raise ValueError(f"{text}; hint: {advice}known kinds: {known}")
        return value

    @field_validator("speed_ratios")
    @classmethod
    def _some_speeds(cls, value: list[float]) -> list[float]:
        if not value:
            raise ValueError("give at least one speed ratio")
        return value


# ---------------------------------------------------------------------------------------------
# Contracts used by the actuator and observer providers
# ---------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class ActuatorLimits:
    """Actuator limits in the simulation's nondimensional units.

    Attributes
    ----------
    deflection : float
        β_max, rad.
    rate : float
        β'_max = (dβ/dt)_max / ω_α, per unit t̄.
    hinge_moment : float
        H̄_max = H_max / (m b² ω_α²).
    """

    deflection: float
    rate: float
    hinge_moment: float

    @classmethod
    def from_si(
        cls, deflection: float, rate: float, hinge_moment: float, scales: Scales
    ) -> ActuatorLimits:
        """From β_max (rad), rate (rad/s) and hinge moment per span (N·m/m)."""
        return cls(
            deflection=deflection,
            rate=rate / scales.pitch_frequency,
            hinge_moment=hinge_moment / scales.moment_per_span,
        )


class StateEstimator(Protocol):
    """A discrete estimator driven by the time loop: update with y_k, then predict with u_k."""

    def update(self, measurement: Vector) -> Vector:
        """Correct with y_k = C x_k; return the estimate x̂_{k|k}, shape (n_states,)."""
        ...

    def predict(self, control: float) -> None:
        """Propagate over one step with the applied input u_k."""
        ...


# ---------------------------------------------------------------------------------------------
# Discretisation and linear analysis
# ---------------------------------------------------------------------------------------------


def zoh(a: Matrix, b: Matrix, dt: float) -> tuple[Matrix, Matrix]:
    """Exact zero-order-hold discretisation.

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
    e = scipy.linalg.expm(aug * dt)
    return e[:n, :n].copy(), e[:n, n:].copy()


def van_loan(a: Matrix, noise_intensity: Matrix, dt: float) -> tuple[Matrix, Matrix]:
    """Discrete process-noise covariance of x' = A x + w, E[w wᵀ] = V₁ δ (Van Loan 1978).

    Returns
    -------
    phi : ndarray, shape (n, n)
        e^{A Δt̄}.
    qd : ndarray, shape (n, n)
        ∫₀^Δt̄ e^{Aτ} V₁ e^{Aᵀτ} dτ, symmetric.
    """
    n = a.shape[0]
    aug = np.zeros((2 * n, 2 * n))
    aug[:n, :n] = -a
    aug[:n, n:] = noise_intensity
    aug[n:, n:] = a.T
    e = scipy.linalg.expm(aug * dt)
    phi = e[n:, n:].T
    qd = phi @ e[:n, n:]
    return phi.copy(), 0.5 * (qd + qd.T)


def closed_loop_eigenvalues(a: Matrix, b: Matrix, gain: Matrix) -> NDArray[np.complex128]:
    """Eigenvalues of A − B K (Eq. 13), in units of ω_α, sorted by decreasing real part."""
    n = a.shape[0]
    ev = np.linalg.eigvals(a - np.asarray(b).reshape(n, -1) @ np.atleast_2d(gain))
    return np.asarray(ev[np.argsort(-ev.real)], dtype=np.complex128)


def default_time_step(closed_loop: NDArray[np.complex128]) -> float:
    """Δt̄ = min(0.04, 0.2/ρ(A − BK))."""
    radius = float(np.max(np.abs(closed_loop))) if closed_loop.size else 0.0
    if radius <= 0.0:
        return DEFAULT_TIME_STEP
    return min(DEFAULT_TIME_STEP, MAX_STEP_TIMES_RADIUS / radius)


# ---------------------------------------------------------------------------------------------
# The time loop
# ---------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class TimeResponse:
    """Raw output of :func:`simulate`; N = steps + 1 samples.

    Attributes
    ----------
    time : ndarray, shape (N,)
        t̄.
    states : ndarray, shape (N, n_states)
        x at the samples.
    estimates : ndarray, shape (N, n_states) or None
        x̂_{k|k} fed back, when an estimator was in the loop.
    commanded : ndarray, shape (N,)
        Controller command −K x̂_k before saturation.
    actuator_moment : ndarray, shape (N,)
        Actuator moment H̄ held over [t̄_k, t̄_{k+1}), |H̄| ≤ H̄_max.
    stop_moment : ndarray, shape (N,)
        Reaction of the deflection/rate stops over the step (0 when not engaged).
    saturation : ndarray of int8, shape (N,)
        Bit mask of the active limits: 1 hinge moment, 2 deflection, 4 rate, 8 stop reaction,
        16 impulsive rate stop.
    time_step : float
        Δt̄.
    """

    time: Vector
    states: Matrix
    estimates: Matrix | None
    commanded: Vector
    actuator_moment: Vector
    stop_moment: Vector
    saturation: NDArray[np.int8]
    time_step: float


def simulate(
    a: Matrix,
    b: Matrix,
    gain: Matrix,
    initial_state: Vector,
    *,
    time_step: float,
    duration: float,
    flap_index: int,
    rate_index: int,
    limits: ActuatorLimits | None,
    disturbance_input: Matrix | None = None,
    disturbance: Callable[[Vector], Matrix] | None = None,
    estimator: StateEstimator | None = None,
    output_matrix: Matrix | None = None,
) -> TimeResponse:
    """March the sampled closed loop with saturation on the exactly discretised plant.

    Parameters
    ----------
    a : ndarray, shape (n, n)
        Plant A (the true plant at the simulated speed).
    b : ndarray, shape (n, 1)
        Plant B (a single control input).
    gain : ndarray, shape (1, n)
        K of u = −K x (or −K x̂).
    initial_state : ndarray, shape (n,)
        x(0).
    time_step, duration : float
        Δt̄ (adjusted down so that an integer number of steps spans ``duration``) and t̄_end.
    flap_index, rate_index : int
        Indices of β and β' in x.
    limits : ActuatorLimits or None
        Saturation limits; ``None`` for the unconstrained linear loop.
    disturbance_input : ndarray, shape (n, n_w), optional
        B_g of x' = A x + B u + B_g w.
    disturbance : callable, optional
        w(t̄) for an array of times (nt,) → (nt, n_w); sampled at mid-step and held.
    estimator : StateEstimator, optional
        Estimator in the loop; then ``output_matrix`` is required.
    output_matrix : ndarray, shape (n_y, n), optional
        C of the measurements y = C x.

    Returns
    -------
    TimeResponse
    """
    n = a.shape[0]
    b = np.asarray(b, dtype=float).reshape(n, -1)
    if b.shape[1] != 1:
        raise ValueError("the simulation supports one control input")
    k_row = np.asarray(gain, dtype=float).reshape(-1)
    steps = max(1, math.ceil(duration / time_step - 1e-9))
    dt = duration / steps
    phi, gam = zoh(a, b, dt)
    g = gam[:, 0].copy()
    fi, ri = flap_index, rate_index
    g_b, g_r = float(g[fi]), float(g[ri])
    if limits is not None and (g_b <= 0.0 or g_r <= 0.0):
        # Over a step short against the plant's periods Γβ, Γβ' > 0 for a moment that pushes
        # the flap; a negative one means either the step spans a good part of a period (the
        # flap has swung back by the end of it) or the actuator pushes the wrong way.
        radius = float(np.max(np.abs(np.linalg.eigvals(a)))) if n else 0.0
        too_long = dt * radius > MAX_STEP_TIMES_RADIUS * 5
        raise AnalysisError(
            f"the control does not move the flap forward over a step (Γβ = {g_b:.3g}, "
            f"Γβ' = {g_r:.3g}, Δt̄ = {dt:.4g}, Δt̄·ρ(A) = {dt * radius:.3g})",
            f"[[simulation]] time_step is too long for the plant: use at most "
            f"{MAX_STEP_TIMES_RADIUS / radius:.3g}, or leave it out for the automatic step"
            if too_long
            else "check the actuator's force direction",
        )
    b_col = b[:, 0]
    if limits is not None and b_col[ri] <= 0.0:
        raise AnalysisError(
            f"the control does not accelerate the flap (B_β' = {b_col[ri]:.3g})",
            "check the actuator's force direction",
        )

    n_samples = steps + 1
    time = np.linspace(0.0, duration, n_samples)
    states = np.empty((n_samples, n))
    states[0] = initial_state
    estimates = np.empty((n_samples, n)) if estimator is not None else None
    commanded = np.zeros(n_samples)
    moment = np.zeros(n_samples)
    stop = np.zeros(n_samples)
    codes = np.zeros(n_samples, dtype=np.int8)

    dist_b = dist_r = None
    dist_x: Matrix | None = None
    if disturbance is not None and disturbance_input is not None:
        _, gam_w = zoh(a, disturbance_input, dt)
        w = np.atleast_2d(disturbance(time[:-1] + 0.5 * dt))
        dist_x = w @ gam_w.T  # (steps, n)
        active = np.flatnonzero(np.any(dist_x != 0.0, axis=1))
        last_active = int(active[-1]) + 1 if active.size else 0
        dist_b = dist_x[:, fi].tolist()
        dist_r = dist_x[:, ri].tolist()
    else:
        last_active = 0

    if limits is None:
        hm = bm = rm = math.inf
    else:
        shrink = 1.0 - LIMIT_MARGIN
        hm = limits.hinge_moment
        bm = limits.deflection * shrink
        rm = limits.rate * shrink
    # rows·x gives the command −Kx and the free deflection and rate of the next sample. With
    # big = [Φ; rows·Φ] one product per step gives x_{k+1} and rows·x_{k+1} together.
    rows = np.vstack([-k_row, phi[fi], phi[ri]])
    big = np.vstack([phi, rows @ phi])
    g_big = np.concatenate([g, rows @ g])
    b_big = np.concatenate([b_col, rows @ b_col])
    dist_big = None if dist_x is None else np.hstack([dist_x, dist_x @ rows.T])
    if estimator is not None and output_matrix is None:
        raise ValueError("an estimator needs the output matrix")
    c_mat = output_matrix
    # The locked flap (see the module docstring, 4.): a stop reaction along the flap's
    # generalized-force direction B keeps β'' = 0, so x' = P A x (+ P B_g w) with
    # P = I − B e_β'ᵀ / B_β'; discretised exactly like the free plant.
    big_lock = dist_big_lock = None
    if limits is not None:
        proj = np.eye(n) - np.outer(b_col, np.eye(n)[ri]) / b_col[ri]
        if disturbance_input is not None and dist_x is not None:
            phi_lock, gam_w_lock = zoh(proj @ a, proj @ disturbance_input, dt)
            dist_lock = w @ gam_w_lock.T
            dist_big_lock = np.hstack([dist_lock, dist_lock @ rows.T])
        else:
            phi_lock, _ = zoh(proj @ a, b, dt)
        big_lock = np.vstack([phi_lock, rows @ phi_lock])
    lock = 0.0  # 0 free, ±1 locked on the ±β_max stop
    beta_limit = math.inf if limits is None else limits.deflection
    rate_limit = math.inf if limits is None else limits.rate
    z = np.empty(n + 3)
    tmp = np.empty(n + 3)

    x = states[0]
    cmd, p_b, p_r = (rows @ x).tolist()
    for k in range(n_samples):
        if estimator is not None:
            assert c_mat is not None and estimates is not None
            xh = estimator.update(c_mat @ x)
            estimates[k] = xh
            cmd = -float(k_row @ xh)
        if k < last_active:
            assert dist_b is not None and dist_r is not None
            p_b += dist_b[k]
            p_r += dist_r[k]

        code = 0
        u = cmd
        if u > hm:
            u, code = hm, SAT_HINGE
        elif u < -hm:
            u, code = -hm, SAT_HINGE
        if lock != 0.0 and lock * (p_b + g_b * u) < bm:
            lock = 0.0  # the loads and the actuator pull the flap off its stop
        if lock != 0.0:
            # Locked on the stop: the actuator's moment (clipped) is reported; the motion is
            # the constrained one, whatever the moment. stop: the held-equivalent reaction,
            # the moment that a free step would need to stay at β_max (reported, and given to
            # the estimator as the flap's total moment; it feeds nothing back into the plant).
            u_eq = (lock * bm - p_b) / g_b
            commanded[k] = cmd
            moment[k] = u
            stop[k] = u_eq - u
            codes[k] = code | SAT_DEFLECTION | SAT_STOP
            if k == steps:
                break
            assert big_lock is not None
            np.dot(big_lock, x, out=z)
            if k < last_active:
                assert dist_big_lock is not None
                z += dist_big_lock[k]
            z[fi] = lock * bm  # exact: remove the rounding of the constrained map
            z[ri] = 0.0
            states[k + 1] = z[:n]
            x = states[k + 1]
            cmd, p_b, p_r = (rows @ x).tolist()
            if estimator is not None:
                estimator.predict(u_eq)
            continue
        landing = 0.0
        if limits is not None:
            lo_b, hi_b = (-bm - p_b) / g_b, (bm - p_b) / g_b
            lo_r, hi_r = (-rm - p_r) / g_r, (rm - p_r) / g_r
            # The rate limit first, then the deflection (it has priority): a command that
            # would carry β past β_max lands the flap on its stop at the next sample.
            if u < lo_r:
                u, code = lo_r, code | SAT_RATE
            elif u > hi_r:
                u, code = hi_r, code | SAT_RATE
            if u < lo_b:
                u, code, landing = lo_b, (code & ~SAT_RATE) | SAT_DEFLECTION, -1.0
            elif u > hi_b:
                u, code, landing = hi_b, (code & ~SAT_RATE) | SAT_DEFLECTION, 1.0
        act = -hm if u < -hm else (hm if u > hm else u)
        commanded[k] = cmd
        moment[k] = act
        if act != u:
            stop[k] = u - act
            code |= SAT_STOP
        if k == steps:
            codes[k] = code
            break

        np.dot(big, x, out=z)
        np.multiply(g_big, u, out=tmp)
        z += tmp
        if k < last_active:
            assert dist_big is not None
            z += dist_big[k]
        if landing != 0.0:
            rate_next = z.item(ri)
            if landing * rate_next > 0.0:
                # Inelastic impact on the stop: an impulsive reaction along B (it changes q'
                # only) brings β' to 0, and the flap is locked from this sample on.
                np.multiply(b_big, -rate_next / b_col[ri], out=tmp)
                z += tmp
                z[fi] = landing * bm
                z[ri] = 0.0
                lock = landing
                code |= SAT_IMPULSE
            elif abs(rate_next) > rm:  # touching the stop while moving off it too fast
                np.multiply(b_big, (math.copysign(rm, rate_next) - rate_next) / b_col[ri], out=tmp)
                z += tmp
                code |= SAT_IMPULSE
        # Rounding guard: the projection keeps β, β' a relative 1e-12 inside the limits, so
        # these clips only ever remove rounding (a few ulps of ‖x‖).
        beta_next = z.item(fi)
        if abs(beta_next) > beta_limit:
            z[fi] = math.copysign(beta_limit, beta_next)
        if abs(z.item(ri)) > rate_limit:
            z[ri] = math.copysign(rate_limit, z.item(ri))
        codes[k] = code
        states[k + 1] = z[:n]
        x = states[k + 1]
        cmd, p_b, p_r = z[n:].tolist()
        if estimator is not None:
            estimator.predict(u)

    return TimeResponse(
        time=time,
        states=states,
        estimates=estimates,
        commanded=commanded,
        actuator_moment=moment,
        stop_moment=stop,
        saturation=codes,
        time_step=dt,
    )


#: A state beyond this magnitude has left any physical meaning (ξ, α, β are O(1) at most) and
#: is a step or two from overflowing to inf: the response is cut there.
OVERFLOW = 1e100


def finite_part(response: TimeResponse) -> tuple[TimeResponse, float | None]:
    """The response up to its last sample with every value finite and below ``OVERFLOW``,
    and the time t̄ it was cut at (``None`` when it was not): a diverging loop overflows
    floats in finite time, and metrics of inf or NaN mean nothing."""
    columns = [response.states, response.commanded[:, None], response.actuator_moment[:, None]]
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


# ---------------------------------------------------------------------------------------------
# Metrics
# ---------------------------------------------------------------------------------------------


def response_window(time: Vector, pitch: Vector) -> tuple[float, float | None]:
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


def average_positive_power(time: Vector, power: Vector, t1: float, t2: float) -> float:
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


def average_positive_step_power(time: Vector, step_power: Vector, t1: float, t2: float) -> float:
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


@dataclass(frozen=True)
class SimulationResult:
    """One simulated response and its metrics. Arrays have N samples; nondimensional unless
    named ``_si``.

    Attributes
    ----------
    name : str
    speed : float
        V̄.
    speed_ratio : float or None
        V̄ / V̄_F.
    mach : float
        M = V/a at this speed.
    response : TimeResponse
        Time, states, estimates, command, moments and saturation codes.
    power : ndarray, shape (N,)
        Actuation power P̄ of the actuator's model (flap: H̄ β'; pzt: Eq. 21).
    hinge_power : ndarray, shape (N,)
        H̄ β' (Eq. 17's integrand, the flap power).
    power_coefficient : ndarray, shape (N,)
        C_P = P̄ πμ / (2 V̄²).
    t1, t2 : float, float or None
        Averaging window of Eq. (17).
    average_power : float
        P̄_av (negative power neglected), per m b² ω_α³.
    average_hinge_power : float
        The same for H̄ β'.
    aerodynamic_hinge_moment : ndarray, shape (N,)
        H̄_a = 2(V̄²/πμ) C_h, the air's moment on the flap (Eq. 16).
    average_aerodynamic_power : float
        Eq. (17) with C_P = C_h β' (the paper's definition, which leaves out the work done on
        the flap's own spring and inertia), per m b² ω_α³.
    scales : Scales
    closed_loop : ndarray, complex
        Eigenvalues of A − BK at this speed (linear, unsaturated), ω_α units.
    observer_poles : ndarray, complex, or None
        Eigenvalues of A − LC of the continuous observer (Eq. 15), when one is in the loop.
    extra : dict
        Actuator-specific results (e.g. PZT strain and voltage).
    """

    name: str
    speed: float
    speed_ratio: float | None
    mach: float
    mass_ratio: float
    response: TimeResponse
    power: Vector
    hinge_power: Vector
    power_coefficient: Vector
    t1: float
    t2: float | None
    average_power: float
    average_hinge_power: float
    aerodynamic_hinge_moment: Vector
    average_aerodynamic_power: float
    scales: Scales
    closed_loop: NDArray[np.complex128]
    observer_poles: NDArray[np.complex128] | None
    dof: int
    flap_index: int
    extra: dict[str, float | bool | None] = field(default_factory=dict)
    #: t̄ at which a forcing disturbance (a gust) ends; ``None`` for initial conditions.
    forced_until: float | None = None
    #: t̄ at which the response left the finite range and its record was cut (see
    #: :func:`finite_part`); ``None`` when it did not.
    overflow_at: float | None = None

    # -- convenience views -------------------------------------------------------------------
    @property
    def time(self) -> Vector:
        return self.response.time

    @property
    def plunge(self) -> Vector:
        return self.response.states[:, 0]

    @property
    def pitch(self) -> Vector:
        return self.response.states[:, 1]

    @property
    def flap(self) -> Vector:
        return self.response.states[:, self.flap_index]

    @property
    def flap_rate(self) -> Vector:
        return self.response.states[:, self.dof + self.flap_index]

    @property
    def hinge_moment(self) -> Vector:
        """Actuator H̄ (Eq. 16), shape (N,)."""
        return self.response.actuator_moment

    @property
    def saturated(self) -> bool:
        return bool(np.any(self.response.saturation[:-1] != 0))

    @property
    def time_saturated(self) -> float:
        """t̄ spent with any limit active."""
        return float(np.count_nonzero(self.response.saturation[:-1]) * self.response.time_step)

    def time_at(self, code: int) -> float:
        """t̄ spent with the limit of saturation bit ``code`` active."""
        sat = self.response.saturation[:-1]
        return float(np.count_nonzero(sat & code) * self.response.time_step)

    @property
    def decayed(self) -> bool:
        return self.t2 is not None

    @property
    def outcome(self) -> str:
        """ "decayed" (|α| fell below 10% of its peak and stayed there), "diverged" (the last
        tenth's amplitude exceeds twice the first quarter's), "sustained", or "forced" (the
        disturbance still acts in the last tenth of the record, so decay cannot be judged)."""
        if self.decayed:
            return "decayed"
        if self.overflow_at is not None:
            return "diverged"
        duration = float(self.time[-1])
        if self.forced_until is not None and self.forced_until > 0.9 * duration:
            return "forced"
        mag = np.abs(self.pitch)
        first = float(np.max(mag[: max(1, len(mag) // 4)]))
        last = float(np.max(mag[-max(1, len(mag) // 10) :]))
        return "diverged" if last > 2.0 * first else "sustained"

    @property
    def average_power_coefficient(self) -> float:
        """C̄_P = P̄_av πμ / (2 V̄²)."""
        return self.average_power * math.pi * self.mass_ratio / (2.0 * self.speed**2)

    def to_json(self) -> dict[str, Any]:
        """Plain JSON-ready dict (SI per unit span where dimensional)."""
        s = self.scales
        moment = np.abs(self.hinge_moment)
        tail = max(1, len(self.time) // 10)
        doc: dict[str, Any] = {
            "name": self.name,
            "speed": self.speed,
            "speed_ratio": self.speed_ratio,
            "mach": self.mach,
            "speed_si": s.speed(self.speed),
            "peak_plunge": float(np.max(np.abs(self.plunge))),
            "peak_plunge_m": float(np.max(np.abs(self.plunge))) * s.semichord,
            "peak_pitch": float(np.max(np.abs(self.pitch))),
            "peak_flap": float(np.max(np.abs(self.flap))),
            "peak_flap_rate": float(np.max(np.abs(self.flap_rate))) * s.pitch_frequency,
            "peak_flap_rate_nondim": float(np.max(np.abs(self.flap_rate))),
            "peak_hinge_moment": float(np.max(moment)) * s.moment_per_span,
            "peak_hinge_moment_nondim": float(np.max(moment)),
            "peak_stop_moment": float(np.max(np.abs(self.response.stop_moment)))
            * s.moment_per_span,
            "average_power": self.average_power * s.power_per_span,
            "average_power_nondim": self.average_power,
            "average_power_coefficient": self.average_power_coefficient,
            "average_hinge_power": self.average_hinge_power * s.power_per_span,
            "peak_aerodynamic_hinge_moment": float(np.max(np.abs(self.aerodynamic_hinge_moment)))
            * s.moment_per_span,
            "average_aerodynamic_power": self.average_aerodynamic_power * s.power_per_span,
            "average_aerodynamic_power_coefficient": self.average_aerodynamic_power
            * math.pi
            * self.mass_ratio
            / (2.0 * self.speed**2),
            "peak_power": float(np.max(self.power)) * s.power_per_span,
            "t1": self.t1,
            "t2": self.t2,
            "t2_s": None if self.t2 is None else self.t2 / s.pitch_frequency,
            "decayed": self.decayed,
            "outcome": self.outcome,
            "final_pitch_amplitude": float(np.max(np.abs(self.pitch[-tail:]))),
            "saturated": self.saturated,
            "time_saturated": self.time_saturated,
            "time_at_hinge_moment_limit": self.time_at(SAT_HINGE),
            "time_at_deflection_limit": self.time_at(SAT_DEFLECTION),
            "time_at_rate_limit": self.time_at(SAT_RATE),
            "stop_engaged": bool(np.any(self.response.saturation & (SAT_STOP | SAT_IMPULSE))),
            "closed_loop_max_real_part": float(np.max(self.closed_loop.real)),
            "observer": self.response.estimates is not None,
            "observer_max_real_part": None
            if self.observer_poles is None
            else float(np.max(self.observer_poles.real)),
            "time_step": self.response.time_step,
            "duration": float(self.time[-1]),
        }
        if self.outcome in ("diverged", "forced"):
            # A linear model far outside its range: the averaging window means nothing.
            for key in (
                "average_power",
                "average_power_nondim",
                "average_power_coefficient",
                "average_hinge_power",
                "average_aerodynamic_power",
                "average_aerodynamic_power_coefficient",
            ):
                doc[key] = None
        if self.response.estimates is not None:
            err = self.response.estimates - self.response.states
            doc["final_estimate_error"] = float(np.max(np.abs(err[-tail:])))
        doc.update(self.extra)
        return doc


# ---------------------------------------------------------------------------------------------
# The engine's entry point
# ---------------------------------------------------------------------------------------------


def gust_input(model: AeroelasticModel, speed: float) -> Matrix:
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


def gust_signal(
    settings: GustDisturbance, speed: float, scales: Scales
) -> Callable[[Vector], Matrix]:
    """w(t̄) = {ξ'_g, ξ''_g} of a 1−cos gust at V̄."""
    w0 = settings.amplitude / (scales.semichord * scales.pitch_frequency)
    if settings.length_semichords is not None:
        length = settings.length_semichords
    else:
        assert settings.length is not None
        length = settings.length / scales.semichord
    period = length / speed
    omega = 2.0 * math.pi / period
    t0 = settings.start

    def signal(t: Vector) -> Matrix:
        tau = np.asarray(t) - t0
        inside = (tau >= 0.0) & (tau <= period)
        rate = np.where(inside, 0.5 * w0 * (1.0 - np.cos(omega * tau)), 0.0)
        accel = np.where(inside, 0.5 * w0 * omega * np.sin(omega * tau), 0.0)
        return np.column_stack([rate, accel])

    return signal


def aerodynamic_hinge_moment(
    model: AeroelasticModel,
    a: Matrix,
    b: Matrix,
    response: TimeResponse,
    flap_index: int,
    gust: tuple[Matrix, Callable[[Vector], Matrix]] | None = None,
) -> Vector:
    """The aerodynamic hinge moment H̄_a = 2(V̄²/πμ) C_h along a response (Eq. 16), shape (N,).

    Read off the flap's equation of motion (Eq. 1): (V̄²/πμ){−C_l, 2C_m, 2C_h} =
    M̄ q'' + C̄ q' + K̄ q − e_β H̄, with q'' from x' = A x + B H̄ (+ the gust input), so it
    contains every aerodynamic term of the model (RFA lags, apparent mass, gust) exactly.
    """
    n = model.dof
    x = response.states
    rates = x @ a.T + np.outer(response.actuator_moment, b[:, 0])
    if gust is not None:
        b_g, signal = gust
        rates = rates + np.atleast_2d(signal(response.time)) @ b_g.T
    section = model.section
    q, qd, qdd = x[:, :n], x[:, n : 2 * n], rates[:, n : 2 * n]
    structural = (
        qdd @ section.mass_matrix().T
        + qd @ section.damping_matrix().T
        + q @ section.stiffness_matrix().T
    )
    return np.asarray(structural[:, flap_index] - response.actuator_moment)


def run_simulation(
    model: AeroelasticModel,
    speed: float,
    settings: SimulationSettings,
    actuator: ActuatorProvider,
    controller: ControllerProvider,
    observer: ObserverProvider | None,
    scales: Scales,
    *,
    speed_ratio: float | None = None,
) -> SimulationResult:
    """Simulate one ``[[simulation]]`` entry at one speed.

    Parameters
    ----------
    model : AeroelasticModel
        Section and RFA (at the Mach number the engine chose).
    speed : float
        V̄ of the simulated plant.
    settings : SimulationSettings
    actuator, controller : providers
        Input map, limits and power model; the feedback gain (designed at
        ``controller.design_speed`` or at ``speed``).
    observer : ObserverProvider or None
        Used when ``settings.observer`` is true, or is unset and an observer is given.
    scales : Scales
        Dimensional scales for the disturbance and the SI results.
    speed_ratio : float, optional
        V̄/V̄_F, reported.

    Returns
    -------
    SimulationResult

    Raises
    ------
    AnalysisError
        If the controller or observer cannot be designed, or ``observer = true`` without an
        observer.
    """
    n = model.dof
    use_observer = settings.observer if settings.observer is not None else observer is not None
    if use_observer and observer is None:
        raise AnalysisError(
            f"simulation '{settings.name}' asks for the observer but the case has none",
            "add an [observer] table or set observer = false",
        )
    a = model.system_matrix(speed)
    directions = actuator.force_directions(n)
    b = model.input_matrix(directions)
    design_speed = controller.design_speed or speed
    a_design = a if design_speed == speed else model.system_matrix(design_speed)
    gain = np.atleast_2d(controller.design(a_design, b))
    closed_loop = closed_loop_eigenvalues(a, b, gain)

    fi = actuator.flap_index(n)
    ri = n + fi
    x0 = np.zeros(model.n_states)
    dist = settings.disturbance
    b_g = signal = None
    min_step = math.inf
    forced_until: float | None = None
    if isinstance(dist, PitchRateDisturbance):
        x0[n + 1] = dist.value / scales.pitch_frequency
    elif isinstance(dist, PitchStepDisturbance):
        x0[1] = dist.value
    else:
        b_g = gust_input(model, speed)
        signal = gust_signal(dist, speed, scales)
        length = (
            dist.length_semichords
            if dist.length_semichords is not None
            else (dist.length or 0.0) / scales.semichord
        )
        min_step = length / speed / 20.0
        forced_until = dist.start + length / speed

    dt = settings.time_step or min(default_time_step(closed_loop), min_step)
    samples = settings.duration / dt + 1.0
    if not samples <= MAX_SIMULATION_SAMPLES:  # the automatic step can be finer than the case said
        raise AnalysisError(
            f"simulation '{settings.name}' at V̄ = {speed:.4g} needs {samples:.3g} samples "
            f"(Δt̄ = {dt:.3g} over duration {settings.duration:g}), beyond the limit of "
            f"{MAX_SIMULATION_SAMPLES:.0e}",
            "shorten [[simulation]] duration, or set a longer time_step",
        )

    estimator = None
    c_mat = None
    poles = None
    if use_observer:
        assert observer is not None
        c_mat = observer.output_matrix(n, model.n_states)
        obs_speed = observer.design_speed or speed
        a_obs = a if obs_speed == speed else model.system_matrix(obs_speed)
        poles = closed_loop_eigenvalues(a_obs.T, c_mat.T, observer.design(a_obs, c_mat).T)
        estimator = observer.estimator(a_obs, b, c_mat, dt, x0)

    # A diverging loop may overflow: finite_part() then cuts the record where it left the
    # finite range, so the floating-point warnings on the way there carry no information.
    with np.errstate(over="ignore", invalid="ignore"):
        response = simulate(
            a,
            b,
            gain,
            x0,
            time_step=dt,
            duration=settings.duration,
            flap_index=fi,
            rate_index=ri,
            limits=actuator.limits(scales),
            disturbance_input=b_g,
            disturbance=signal,
            estimator=estimator,
            output_matrix=c_mat,
        )
    response, overflow_at = finite_part(response)
    beta = response.states[:, fi]
    beta_rate = response.states[:, ri]
    moment = response.actuator_moment
    hinge_power = moment * beta_rate
    power = np.asarray(actuator.power(moment, beta, beta_rate, model.section, scales))
    # Step averages for Eq. (17): with H̄ held over a step, the actuator's power evaluated at
    # the step's mean deflection and mean rate is exact for P̄ = H̄β' and for P̄ ∝ ββ' (Eq. 21).
    step = response.time_step
    beta_mid = 0.5 * (beta[1:] + beta[:-1])
    rate_mid = np.diff(beta) / step
    step_power = np.asarray(actuator.power(moment[:-1], beta_mid, rate_mid, model.section, scales))
    step_hinge_power = moment[:-1] * rate_mid
    mu = model.section.mass_ratio
    t1, t2 = response_window(response.time, response.states[:, 1])
    t_end = t2 if t2 is not None else float(response.time[-1])
    aero_moment = aerodynamic_hinge_moment(
        model, a, b, response, fi, None if b_g is None or signal is None else (b_g, signal)
    )
    aero_power = aero_moment * beta_rate
    return SimulationResult(
        name=settings.name,
        speed=speed,
        speed_ratio=speed_ratio,
        mach=scales.mach(speed),
        mass_ratio=mu,
        response=response,
        power=power,
        hinge_power=hinge_power,
        power_coefficient=power * math.pi * mu / (2.0 * speed**2),
        t1=t1,
        t2=t2,
        average_power=average_positive_step_power(response.time, step_power, t1, t_end),
        average_hinge_power=average_positive_step_power(response.time, step_hinge_power, t1, t_end),
        aerodynamic_hinge_moment=aero_moment,
        average_aerodynamic_power=average_positive_power(response.time, aero_power, t1, t_end),
        scales=scales,
        closed_loop=closed_loop,
        observer_poles=poles,
        dof=n,
        flap_index=fi,
        extra=dict(actuator.metrics(beta, beta_rate, model.section, scales)),
        forced_until=forced_until,
        overflow_at=overflow_at,
    )


__all__ = [
    "DISTURBANCE_KINDS",
    "ActuatorLimits",
    "GustDisturbance",
    "PitchRateDisturbance",
    "PitchStepDisturbance",
    "SimulationResult",
    "SimulationSettings",
    "StateEstimator",
    "TimeResponse",
    "average_positive_power",
    "average_positive_step_power",
    "closed_loop_eigenvalues",
    "default_time_step",
    "gust_input",
    "gust_signal",
    "response_window",
    "run_simulation",
    "simulate",
    "van_loan",
    "zoh",
]
