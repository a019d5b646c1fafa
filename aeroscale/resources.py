"""What a case will cost before anything is allocated: states, samples, memory, recording, time.

Estimates only (plain arithmetic on validated settings); the limits they are checked against are
rules of :mod:`aeroscale.case.plausibility`, documented in ``docs/case-files.md``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

#: Most states a model may have (2·DOF + lag states).
MAX_MODEL_STATES = 120
#: Most time samples of one simulation at one speed.
MAX_SIMULATION_SAMPLES = 500_000
#: Most memory the time histories of all simulations may hold.
MAX_MEMORY_BYTES = 2 * 2**30
#: Largest recording ``aeroscale run`` writes without --no-record.
MAX_RECORDING_BYTES = 2 * 2**30

#: Δt̄ used when a simulation gives no time_step (see aeroscale.model.simulation).
DEFAULT_TIME_STEP = 0.04
#: Float arrays of length n_states kept per sample (states, estimates, rates, aero moment
#: work arrays), plus the per-sample scalars (time, moments, power, codes...).
_STATE_ARRAYS = 4
_SCALARS = 16
#: Recording bytes per sample and state, measured: duration 2000 at Δt̄ = 0.04 with
#: 18 states and 3 speeds wrote 97 MB (97e6 / (3 · 50 001 · 18) ≈ 36 B).
RECORDING_BYTES_PER_SAMPLE_STATE = 36.0
#: Seconds per time step of the saturating loop (measured, ≈ 25 µs alone on one core).
SECONDS_PER_STEP = 25e-6
#: Seconds per speed of the p-method sweep per state³ (eigenvalues ≈ 10 n³ flops at ~1 GFLOP/s).
SECONDS_PER_STATE_CUBED = 1e-8


@dataclass(frozen=True)
class SimulationEstimate:
    """The cost of one ``[[simulation]]`` entry at one speed ratio."""

    time_step: float
    samples: float
    memory_bytes: float
    recording_bytes: float
    seconds: float


def model_states(dof: int, providers: dict[str, Any]) -> int:
    """2·DOF structural states plus the approximation's lag states (when it says)."""
    approximation = providers.get("approximation")
    lag_states = approximation.lag_states(dof) if approximation is not None else 0
    return 2 * dof + (lag_states or 0)


def simulation_estimate(settings: Any, states: int) -> SimulationEstimate:
    """Upper-bound Δt̄ is the given time_step or the default; the auto step may be smaller, so
    the count is a lower bound there and is checked again before the loop allocates."""
    dt = settings.time_step if settings.time_step is not None else DEFAULT_TIME_STEP
    samples = math.ceil(settings.duration / dt) + 1 if dt > 0 else math.inf
    return estimate_samples(samples, states, dt)


def estimate_samples(samples: float, states: int, dt: float) -> SimulationEstimate:
    return SimulationEstimate(
        time_step=dt,
        samples=samples,
        memory_bytes=samples * 8.0 * (_STATE_ARRAYS * states + _SCALARS),
        recording_bytes=samples * states * RECORDING_BYTES_PER_SAMPLE_STATE,
        seconds=samples * SECONDS_PER_STEP,
    )


def case_seconds(case: Any) -> float:
    """Rough wall time of a run of ``case`` (for deciding whether to show progress)."""
    states = model_states(case.section.dof, {k: v.instance for k, v in case.providers.items()})
    sweep = case.stability.steps * states**3 * SECONDS_PER_STATE_CUBED
    sims = sum(
        simulation_estimate(sim, states).seconds * len(sim.speed_ratios) for sim in case.simulations
    )
    return float(sweep + sims)


def recording_bytes(case: Any) -> float:
    states = model_states(case.section.dof, {k: v.instance for k, v in case.providers.items()})
    return float(
        sum(
            simulation_estimate(sim, states).recording_bytes * len(sim.speed_ratios)
            for sim in case.simulations
        )
    )
