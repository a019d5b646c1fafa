"""Timing of the control numerics: LQR design, saturated time loop, Kalman filter in the loop.

Run:  .venv/bin/python benchmarks/bench_control.py [--repeats N]

Plant: the paper's full-scale section, Theodorsen loads, four-lag Roger fit (18 states).
Prints the median (and min) wall time of each item over the repeats, with its target.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from aeroscale_actuators.flap import FlapActuator, FlapSettings
from aeroscale_control.lqr import LqrController
from aeroscale_estimation.kalman import KalmanObserver, KalmanSettings

from aeroscale.analysis.simulate import run_simulation
from aeroscale.case.simulation import SimulationSettings
from aeroscale.contracts import ActuatorLimits
from aeroscale.model.riccati import potter_care
from aeroscale.model.timeloop import SAT_DEFLECTION
from tests._control_plant import PAPER_SCALES, flutter_speed, paper_model
from tests._timeloop import loop as simulate
from tests._timeloop import plant_of


def timed(fn: Callable[[], object], repeats: int) -> tuple[float, float]:
    fn()  # warm-up (imports, caches)
    samples = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        samples.append(time.perf_counter() - t0)
    return statistics.median(samples), min(samples)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeats", type=int, default=15)
    args = parser.parse_args()
    n = args.repeats

    model = paper_model()
    vf = flutter_speed(model)
    speed = 1.025 * vf
    a = model.system_matrix(speed)
    b = model.input_matrix(np.array([[0.0], [0.0], [1.0]]))
    ctl = LqrController()
    gain = ctl.gain(a, b)
    act = FlapActuator(
        FlapSettings(
            max_deflection="4 deg",
            max_rate="90 deg/s",  # type: ignore[arg-type]
            max_hinge_moment="729.3 lbf*in/in",
        )
    )
    (limits,) = act.limits(PAPER_SCALES)
    x0 = np.zeros(model.n_states)
    x0[1] = np.radians(0.9)  # case II: saturates
    sim = SimulationSettings(
        name="II",
        disturbance={
            "kind": "pitch-step",  # type: ignore[arg-type]
            "value": "0.9 deg",
        },
        speed_ratios=[1.025],
        duration=200.0,
    )
    tight = ActuatorLimits(limits.deflection * 1.5 / 4.0, limits.rate, limits.hinge_moment)
    steady = KalmanObserver()
    varying = KalmanObserver(KalmanSettings(gain="time-varying"))
    c = steady.output_matrix(3, model.n_states)

    def loop() -> object:
        out = simulate(
            a,
            b,
            gain,
            x0,
            time_step=0.04,
            duration=200.0,
            flap_index=2,
            rate_index=5,
            limits=limits,
        )
        assert len(out.time) == 5001 and np.any(out.saturation)
        return out

    def loop_on_stop() -> object:  # |β| ≤ 1.5°: the flap sits on its deflection stop
        out = simulate(
            a,
            b,
            gain,
            x0,
            time_step=0.04,
            duration=200.0,
            flap_index=2,
            rate_index=5,
            limits=tight,
        )
        assert np.count_nonzero(out.saturation & SAT_DEFLECTION) > 100
        return out

    def loop_with(observer: KalmanObserver) -> Callable[[], object]:
        def run() -> object:
            est = observer.estimator(
                plant_of(a, b, flap_index=2, rate_index=5, limits=None, output_matrix=c), 0.04, x0
            )
            return simulate(
                a,
                b,
                gain,
                x0,
                time_step=0.04,
                duration=200.0,
                flap_index=2,
                rate_index=5,
                limits=limits,
                estimator=est,
                output_matrix=c,
            )

        return run

    import control
    import scipy.linalg

    rows = [
        ("LQR design, Potter (LqrController.design), 18 states", lambda: ctl.gain(a, b), 5e-3),
        ("  potter_care alone", lambda: potter_care(a, b, np.eye(18), 100.0), None),
        (
            "  reference: scipy solve_continuous_are",
            lambda: scipy.linalg.solve_continuous_are(a, b, np.eye(18), 100.0 * np.eye(1)),
            None,
        ),
        ("  reference: control.lqr", lambda: control.lqr(a, b, np.eye(18), 100.0), None),
        ("5000-step saturated closed loop (simulate)", loop, 50e-3),
        ("  the same with |β| ≤ 1.5°, on the deflection stop", loop_on_stop, 50e-3),
        (
            "  run_simulation (design + loop + metrics)",
            lambda: run_simulation(model, speed, sim, act, ctl, None, PAPER_SCALES),
            None,
        ),
        ("5000 steps + filterpy Kalman, steady-state gain", loop_with(steady), 0.5),
        ("5000 steps + filterpy Kalman, time-varying", loop_with(varying), None),
        (
            "  run_simulation with the steady-state Kalman filter",
            lambda: run_simulation(model, speed, sim, act, ctl, steady, PAPER_SCALES),
            None,
        ),
    ]
    print(
        f"median / min of {n} repeats (warm), Python {sys.version.split()[0]}, "
        f"numpy {np.__version__}"
    )
    for label, fn, target in rows:
        med, best = timed(fn, n)
        verdict = (
            ""
            if target is None
            else (f"  target ≤ {target * 1e3:g} ms: {'ok' if med <= target else 'MISSED'}")
        )
        print(f"{label:58s} {med * 1e3:9.2f} ms  (min {best * 1e3:.2f}){verdict}")


if __name__ == "__main__":
    main()
