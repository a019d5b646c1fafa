"""Run the time loop on bare matrices (the tests' shorthand for a one-input plant)."""

from __future__ import annotations

from typing import Any

import numpy as np

from aeroscale.contracts import ActuatorLimits, Plant, StateEstimator, StaticGain, state_names
from aeroscale.model.timeloop import TimeResponse, simulate


def plant_of(
    a: np.ndarray,
    b: np.ndarray,
    *,
    flap_index: int,
    rate_index: int,
    limits: ActuatorLimits | None,
    disturbance_input: np.ndarray | None = None,
    output_matrix: np.ndarray | None = None,
) -> Plant:
    """A one-input plant whose input moves the surface at ``flap_index``."""
    n = a.shape[0]
    dof = rate_index - flap_index
    b = np.asarray(b, dtype=float).reshape(n, -1)
    b_w = np.zeros((n, 0)) if disturbance_input is None else disturbance_input
    c = np.zeros((0, n)) if output_matrix is None else output_matrix
    return Plant(
        a=a,
        b_u=b,
        b_w=b_w,
        c=c,
        state_names=state_names(dof, n) if dof <= 3 else tuple(f"x{i}" for i in range(n)),
        input_names=("u",),
        limits=() if limits is None else (limits,),
        surfaces=(flap_index,),
        dof=dof,
    )


def loop(
    a: np.ndarray,
    b: np.ndarray,
    gain: np.ndarray,
    x0: np.ndarray,
    *,
    time_step: float,
    duration: float,
    flap_index: int,
    rate_index: int,
    limits: ActuatorLimits | None,
    disturbance_input: np.ndarray | None = None,
    disturbance: Any = None,
    estimator: StateEstimator | None = None,
    output_matrix: np.ndarray | None = None,
) -> TimeResponse:
    """``simulate`` with u = −K x on the one-input plant of :func:`plant_of`."""
    plant = plant_of(
        a,
        b,
        flap_index=flap_index,
        rate_index=rate_index,
        limits=limits,
        disturbance_input=disturbance_input,
        output_matrix=output_matrix,
    )
    return simulate(
        plant,
        StaticGain(np.atleast_2d(gain)),
        x0,
        time_step=time_step,
        duration=duration,
        disturbance=disturbance,
        estimator=estimator,
    )
