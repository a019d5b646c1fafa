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

#: Float arrays of length n_states kept per sample (states, estimates, rates, aero moment
#: work arrays), plus the per-sample scalars (time, moments, power, codes...).
_STATE_ARRAYS = 4
_SCALARS = 16
# Calibration, measured on cases/presente2001/full_scale_control.toml (18 states, 9 simulated
# speeds) with every duration 200 and 2000 (benchmarks/bench_limits.py), on a machine loaded
# by other work (load average ≈ 8 on 2 cores): the times overestimate an idle machine by up to
# about 4× (docs/performance.md: 3.3–3.7 s idle for what is estimated at 13 s), which errs
# towards showing progress. Sizes do not depend on the load.
#: Recording bytes per sample and state: 96.8 MB for 9 × 50 001 samples × 18 states.
RECORDING_BYTES_PER_SAMPLE_STATE = 12.0
#: Seconds per time step of the saturating loop: (24.1 − 14.6) s / (9 × 45 000) ≈ 23 µs.
SECONDS_PER_STEP = 25e-6
#: Seconds per simulated speed besides its steps (gain, discretisation, metrics).
SECONDS_PER_SIMULATION = 0.3
#: Seconds per simulated speed with an observer in the loop (its design), extra.
SECONDS_PER_OBSERVER = 1.8
#: Seconds per speed of the closed-loop root locus (one LQR design each).
SECONDS_PER_GAIN = 0.02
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
    from aeroscale.model.discrete import DEFAULT_TIME_STEP

    dt = settings.time_step if settings.time_step is not None else DEFAULT_TIME_STEP
    steps = settings.duration / dt if dt > 0 else math.inf  # inf for duration = 1e308
    samples = math.ceil(steps) + 1 if math.isfinite(steps) else math.inf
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
    gains = case.stability.steps * SECONDS_PER_GAIN if "controller" in case.providers else 0.0
    observer = "observer" in case.providers
    sims = 0.0
    for sim in case.simulations:
        each = simulation_estimate(sim, states).seconds + SECONDS_PER_SIMULATION
        if sim.observer or (sim.observer is None and observer):
            each += SECONDS_PER_OBSERVER
        sims += each * len(sim.speed_ratios)
    return float(sweep + gains + sims)


def recording_bytes(case: Any) -> float:
    states = model_states(case.section.dof, {k: v.instance for k, v in case.providers.items()})
    return float(
        sum(
            simulation_estimate(sim, states).recording_bytes * len(sim.speed_ratios)
            for sim in case.simulations
        )
    )
