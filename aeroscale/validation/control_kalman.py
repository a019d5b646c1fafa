"""Closed loop: full-state against Kalman-estimated feedback (the paper's Fig. 7) and the observer
checks.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from aeroscale.validation.adapter import KalmanObserver, KalmanSettings, SimulationResult
from aeroscale.validation.control_setup import (
    CASE_I,
    CASE_II,
    PAPER_SPEEDS,
    RATIOS,
    Setup,
    simulate,
)

# ---------------------------------------------------------------------------------------------
# 4. Kalman
# ---------------------------------------------------------------------------------------------

KALMAN_CONFIGS: list[tuple[str, dict[str, Any] | None]] = [
    ("full-state feedback", None),
    ("V₁ = 0, V₂ = I (paper), x̂(0) = 0", {}),
    ("V₁ = 0, x̂(0) = x(0)", {"initial_estimate": "exact"}),
    ("V₁ = 0, filter designed at V̄_F", {"design_speed": "VF"}),
    ("V₁ = 0, time-varying, P₀ = 10⁻⁴ I", {"gain": "time-varying"}),
    ("V₁ = 0, time-varying, P₀ = 10² I", {"gain": "time-varying", "initial_covariance": 100.0}),
    ("V₁ = 10⁻⁴ I", {"process_noise": 1e-4}),
    ("V₁ = 10⁻² I", {"process_noise": 1e-2}),
    ("V₁ = 10⁻² on velocities", {"process_noise": 1e-2, "process_noise_on": "velocities"}),
    ("V₁ = 10⁻² on lag states", {"process_noise": 1e-2, "process_noise_on": "lag"}),
    ("V₁ = 1 on lag states", {"process_noise": 1.0, "process_noise_on": "lag"}),
]


def observer_for(kw: dict[str, Any] | None, vf: float) -> KalmanObserver | None:
    if kw is None:
        return None
    kw = dict(kw)
    if kw.get("design_speed") == "VF":
        kw["design_speed"] = vf
    return KalmanObserver(KalmanSettings(**kw))


def kalman_study(fs: Setup) -> dict[str, Any]:
    out: dict[str, Any] = {"I": {}, "II": {}}
    keep: dict[str, list[SimulationResult]] = {}
    for case_name, dist in (("I", CASE_I), ("II", CASE_II)):
        for label, kw in KALMAN_CONFIGS:
            row = []
            for ratio in RATIOS:
                r = simulate(fs, ratio * fs.vf, dist, observer=observer_for(kw, fs.vf))
                row.append(r.to_json())
                if case_name == "I" and label in (
                    "full-state feedback",
                    "V₁ = 0, V₂ = I (paper), x̂(0) = 0",
                    "V₁ = 0, filter designed at V̄_F",
                    "V₁ = 10⁻² I",
                    "V₁ = 1 on lag states",
                ):
                    keep.setdefault(label, []).append(r)
            out[case_name][label] = row
    # at the paper's absolute speeds, case I
    out["paper_speeds"] = {}
    for label, kw in [*KALMAN_CONFIGS[:4], KALMAN_CONFIGS[7]]:
        out["paper_speeds"][label] = [
            simulate(fs, v, CASE_I, observer=observer_for(kw, fs.vf)).to_json()
            for v in PAPER_SPEEDS
        ]
    # ratio-only check: V₁ = 1e-4, V₂ = 1 against V₁ = 1e-10, V₂ = 1e-6
    a = simulate(fs, 1.025 * fs.vf, CASE_I, observer=observer_for({"process_noise": 1e-4}, fs.vf))
    b = simulate(
        fs,
        1.025 * fs.vf,
        CASE_I,
        observer=observer_for(
            {"process_noise": 1e-10, "measurement_noise": 1e-6, "process_noise_floor": 1e-16},
            fs.vf,
        ),
    )
    out["ratio_only"] = float(np.max(np.abs(a.pitch - b.pitch)) / np.max(np.abs(a.pitch)))
    out["responses"] = keep
    out["checks"] = kalman_checks(fs)
    return out


def kalman_checks(fs: Setup) -> dict[str, Any]:
    """Linear-algebra checks of the claims in docs/theory.md §9.3 and §9."""
    model = fs.model
    ctl = fs.case.provider("controller")
    act = fs.case.provider("actuator")
    obs = KalmanObserver(KalmanSettings())
    n = model.n_states
    c = obs.output_matrix(model.dof, n)
    b = model.input_matrix(act.force_directions(model.dof))  # type: ignore[union-attr]
    res: dict[Any, Any] = {}
    for ratio in (1.025, 1.05):
        v = ratio * fs.vf
        a = model.system_matrix(v)
        lgain = obs.gain(a, c)
        ev_a = np.linalg.eigvals(a)
        ev_o = np.linalg.eigvals(a - lgain @ c)
        expected = np.where(ev_a.real < 0, ev_a, -ev_a.real + 1j * ev_a.imag)
        mismatch = max(float(np.min(np.abs(ev_o - e))) for e in expected)
        k = np.atleast_2d(ctl.gain(a, b))  # type: ignore[union-attr]
        big = np.block([[a, -b @ k], [lgain @ c, a - b @ k - lgain @ c]])
        ev_big = np.linalg.eigvals(big)
        sep = np.concatenate([np.linalg.eigvals(a - b @ k), ev_o])
        sep_mismatch = max(float(np.min(np.abs(ev_big - e))) for e in sep)
        unstable = ev_a[ev_a.real > 0]
        res[ratio] = {
            "mirror_mismatch": mismatch,
            "separation_mismatch": sep_mismatch,
            "open_loop_growth": float(np.max(unstable.real)) if unstable.size else 0.0,
            "slowest_stable": float(np.max(ev_a.real[ev_a.real < 0])),
            "controlled": float(np.max(np.linalg.eigvals(a - b @ k).real)),
        }
    a = model.system_matrix(fs.vf)
    pbh = []
    for lam in np.linalg.eigvals(a):
        m = np.vstack([a - lam * np.eye(n), c])
        pbh.append(np.linalg.svd(m, compute_uv=False)[-1])
    res["pbh_min"] = float(min(pbh)) / float(np.linalg.norm(a, 2))
    res["lag_rank"] = [
        [float(x) for x in np.linalg.svd(model.rfa.d[:, 3 * j : 3 * j + 3], compute_uv=False)]
        for j in range(len(model.rfa.lags))
    ]
    return res
