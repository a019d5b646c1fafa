"""Why the paper's Kalman reconstruction spoiled flutter suppression, and what recovers it.

Run:  .venv/bin/python benchmarks/study_kalman.py [--aero theodorsen|dlm]

The plant is the paper's full-scale section with a four-lag Roger fit (18 states) of either
Theodorsen loads (tests/_control_plant.py, the default) or the DLM plugin's loads at the
paper's M = 0.702 (the aeroscale_aero.dlm and aeroscale_approx.roger providers); LQR with
Q̄ = I, R̄ = 1, λ = 100; the paper's flap limits (4 deg, 90 deg/s, 729.3 lbf·in/in). Prints
markdown tables for cases I and II.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from aeroscale_actuators.flap import FlapActuator, FlapSettings
from aeroscale_control.lqr import LqrController
from aeroscale_estimation.kalman import KalmanObserver, KalmanSettings

from aeroscale.analysis.simulate import run_simulation
from aeroscale.case.simulation import SimulationSettings
from aeroscale.model.statespace import AeroelasticModel
from tests._control_plant import PAPER_SCALES, PAPER_SECTION, flutter_speed, paper_model

CONFIGS: list[tuple[str, dict[str, object] | None]] = [
    ("full state", None),
    ("V1 = 0, x̂(0) = 0 (paper)", {}),
    ("V1 = 0, x̂(0) = x(0)", {"initial_estimate": "exact"}),
    ("V1 = 0, time-varying, P0 = 1e-4", {"gain": "time-varying"}),
    ("V1 = 1e-4 I", {"process_noise": 1e-4}),
    ("V1 = 1e-2 I", {"process_noise": 1e-2}),
    ("V1 = 1e-2 on velocities", {"process_noise": 1e-2, "process_noise_on": "velocities"}),
    ("V1 = 1 on lag states", {"process_noise": 1.0, "process_noise_on": "lag"}),
]
CASES = {
    "I (α'(0) = 10 deg/s)": {"kind": "pitch-rate", "value": "10 deg/s"},
    "II (α(0) = 0.9 deg)": {"kind": "pitch-step", "value": "0.9 deg"},
}
RATIOS = (1.0, 1.025, 1.05)


def dlm_model() -> AeroelasticModel:
    """The paper's section with the DLM plugin at M = 0.702 and the Roger plugin's fit."""
    from aeroscale_aero.dlm import DoubletLatticeAerodynamics
    from aeroscale_approx.roger import RogerApproximation

    approx = RogerApproximation()
    k = approx.reduced_frequencies()
    loads = DoubletLatticeAerodynamics().loads(k, 0.702, PAPER_SECTION.geometry)
    return AeroelasticModel(PAPER_SECTION, approx.fit(k, loads))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--aero", choices=["theodorsen", "dlm"], default="theodorsen")
    model = paper_model() if parser.parse_args().aero == "theodorsen" else dlm_model()
    vf = flutter_speed(model)
    act = FlapActuator(
        FlapSettings(
            max_deflection="4 deg",
            max_rate="90 deg/s",  # type: ignore[arg-type]
            max_hinge_moment="729.3 lbf*in/in",
        )
    )
    ctl = LqrController()
    c = KalmanObserver().output_matrix(3, model.n_states)
    a = model.system_matrix(vf)
    unobservable = [
        lam
        for lam in np.linalg.eigvals(a)
        if np.linalg.svd(np.vstack([a - lam * np.eye(model.n_states), c]), compute_uv=False)[-1]
        < 1e-9
    ]
    print(
        f"V̄_F = {vf:.4f} ({model.n_states} states); unobservable modes from "
        f"{{q, q'}}: {len(unobservable)}, at "
        f"{sorted({round(float(z.real), 4) for z in unobservable})} (= −γ_j V̄_F)\n"
    )
    t0 = time.perf_counter()
    for case, dist in CASES.items():
        sim = SimulationSettings(
            name=case,
            disturbance=dist,  # type: ignore[arg-type]
            speed_ratios=list(RATIOS),
            duration=200.0,
        )
        print(f"### Case {case}\n")
        print("| feedback | " + " | ".join(f"V̄/V̄_F = {r}" for r in RATIOS) + " |")
        print("|---|" + "---|" * len(RATIOS))
        for label, kw in CONFIGS:
            obs = None if kw is None else KalmanObserver(KalmanSettings(**kw))  # type: ignore[arg-type]
            cells = []
            for r in RATIOS:
                j = run_simulation(
                    model, r * vf, sim, act, ctl, obs, PAPER_SCALES, speed_ratio=r
                ).to_json()
                peak = math.degrees(j["peak_pitch"])
                final = math.degrees(j["final_pitch_amplitude"])
                t2 = "—" if j["t2"] is None else f"{j['t2']:.0f}"
                pole = j["observer_max_real_part"]
                pole_text = "" if pole is None else f", obs {pole:.3f}"
                cells.append(
                    f"{j['outcome']}: α {peak:.3g}°→{final:.2g}°, t̄₂ {t2}"
                    f"{pole_text}, sat {j['time_saturated']:.0f}"
                )
            print(f"| {label} | " + " | ".join(cells) + " |")
        print()
    print(
        f"({time.perf_counter() - t0:.1f} s; α = peak |α| → amplitude over the last 10% of "
        f"t̄ = 200; obs = max Re eig(A − LC); sat = t̄ with a limit active)"
    )


if __name__ == "__main__":
    main()
