"""The time loop's two paths on the paper plant (18 states, 5 000 steps of Δt̄ = 0.04, case II
at 1.025 V̄_F, the paper's flap limits: it saturates): the fused static-gain loop against the
general loop (the same gain as a ``SteppedLaw``; and two inputs, the flap and a pitch moment).
CPU-time medians, so the load of a shared machine counts less.

    OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/bench_timeloop.py
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from aeroscale_control.lqr import LqrController

from aeroscale.contracts import ActuatorLimits, Plant, StaticGain, SteppedLaw, state_names
from aeroscale.model.timeloop import simulate
from benchmarks._timing import median_seconds
from tests._control_plant import PAPER_SCALES, flutter_speed, paper_model


class GainAsStepped(SteppedLaw):
    def __init__(self, gain: np.ndarray):
        self.gain = gain

    def start(self, plant: object, initial_estimate: np.ndarray) -> None:
        pass

    def step(self, estimate: np.ndarray) -> np.ndarray:
        return -(self.gain @ estimate)


def main() -> None:
    model = paper_model()
    speed = 1.025 * flutter_speed(model)
    a = model.system_matrix(speed)
    flap = ActuatorLimits.from_si(
        math.radians(4), math.radians(90), 729.3 * 0.1129848, PAPER_SCALES
    )
    pitch = ActuatorLimits(math.inf, math.inf, 1e-3)
    x0 = np.zeros(18)
    x0[1] = math.radians(0.9)

    def plant(directions: np.ndarray, limits: tuple[ActuatorLimits, ...]) -> Plant:
        m = directions.shape[1]
        return Plant(
            a=a,
            b_u=model.input_matrix(directions),
            b_w=np.zeros((18, 0)),
            c=np.zeros((0, 18)),
            state_names=state_names(3, 18),
            input_names=tuple(f"u{j}" for j in range(m)),
            limits=limits,
            surfaces=(2, None)[:m],
            dof=3,
        )

    one = plant(np.array([[0.0], [0.0], [1.0]]), (flap,))
    two = plant(np.array([[0.0, 0.0], [0.0, 1.0], [1.0, 0.0]]), (flap, pitch))
    gain = np.atleast_2d(LqrController().gain(one.a, one.b_u))
    gain2 = np.vstack([gain, np.eye(18)[4:5]])
    cases = [
        ("fused loop, StaticGain, 1 input", one, StaticGain(gain)),
        ("general loop, SteppedLaw, 1 input", one, GainAsStepped(gain)),
        ("general loop, StaticGain, 2 inputs", two, StaticGain(gain2)),
    ]
    for label, on, law in cases:

        def work(on: Plant = on, law: StaticGain | SteppedLaw = law) -> object:
            return simulate(on, law, x0, time_step=0.04, duration=200.0)

        seconds = median_seconds(work, repeats=7, warmup=1, clock=time.process_time)
        print(f"{label:40s} {seconds * 1e3:8.1f} ms per 5 000 steps")


if __name__ == "__main__":
    main()
