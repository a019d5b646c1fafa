"""Closed loop: saturation (the flutter-suppression boundary under limits), the ASM variants,
similarity and hinge-moment scaling.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from aeroscale.validation.adapter import FlapActuator, FlapSettings
from aeroscale.validation.control_setup import (
    CASE_I,
    CASE_II,
    DEG,
    FLAP_SPAN_IN,
    FOOT,
    LBF_IN_PER_IN,
    RATIOS,
    SCALE,
    Setup,
    load,
    setup,
    simulate,
)

# ---------------------------------------------------------------------------------------------
# 5. Saturation
# ---------------------------------------------------------------------------------------------


def flap(deflection: str, rate: str = "90 deg/s", moment: str = "729.3 lbf*in/in") -> FlapActuator:
    return FlapActuator(
        FlapSettings(
            max_deflection=deflection,  # type: ignore[arg-type]
            max_rate=rate,  # type: ignore[arg-type]
            max_hinge_moment=moment,  # type: ignore[arg-type]
        )
    )


def stabilised(fs: Setup, ratio: float, act: FlapActuator, dist: dict[str, str]) -> bool:
    return simulate(fs, ratio * fs.vf, dist, actuator=act).outcome == "decayed"


def boundary(fs: Setup, act: FlapActuator, dist: dict[str, str], hi: float = 1.2) -> float:
    """Largest V̄/V̄_F (to 10⁻³) at which the loop still decays within t̄ = 200."""
    lo = 1.0
    if not stabilised(fs, lo, act, dist):
        return float("nan")
    if stabilised(fs, hi, act, dist):
        return float("inf")
    while hi - lo > 1e-3:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if stabilised(fs, mid, act, dist) else (lo, mid)
    return lo


def saturation(fs: Setup, tl: Setup) -> dict[str, Any]:
    rows: list[dict[str, Any]] = []
    for label, s in (("4 deg (case II)", fs), ("1.5 deg", tl)):
        for ratio in RATIOS:
            r = s.sim("case-II", ratio)
            rows.append({"limit": label, "ratio": ratio, "json": r.to_json(), "r": r})
    unlimited = []
    for ratio in RATIOS:
        r = simulate(
            fs, ratio * fs.vf, CASE_II, actuator=flap("1e6 deg", "1e9 deg/s", "1e12 N*m/m")
        )
        unlimited.append(r.to_json())
    configs = [
        ("4 deg, 90 deg/s, 729.3 lbf·in/in (paper)", flap("4 deg")),
        ("1.5 deg, 90 deg/s, 729.3 lbf·in/in (paper)", flap("1.5 deg")),
        ("4 deg, no rate limit, 729.3", flap("4 deg", "1e9 deg/s")),
        ("1.5 deg, no rate limit, 729.3", flap("1.5 deg", "1e9 deg/s")),
        ("4 deg, 90 deg/s, no moment limit", flap("4 deg", moment="1e12 N*m/m")),
        ("1.5 deg, 90 deg/s, no moment limit", flap("1.5 deg", moment="1e12 N*m/m")),
        ("1.5 deg only", flap("1.5 deg", "1e9 deg/s", "1e12 N*m/m")),
    ]
    bounds = [(label, boundary(fs, act, CASE_II)) for label, act in configs]
    case1_bound = boundary(fs, flap("4 deg"), CASE_I, hi=1.3)
    case1_tight = boundary(fs, flap("1.5 deg"), CASE_I, hi=1.3)
    # where and when the plunge peak occurs
    peak_times = []
    for row in rows:
        r = row["r"]
        i = int(np.argmax(np.abs(r.plunge)))
        peak_times.append(float(r.time[i]))
    return {
        "rows": rows,
        "unlimited": unlimited,
        "bounds": bounds,
        "case1_bound": case1_bound,
        "case1_tight": case1_tight,
        "peak_times": peak_times,
    }


# ---------------------------------------------------------------------------------------------
# 3 and 6. ASM, GSM, similarity and hinge-moment scaling
# ---------------------------------------------------------------------------------------------


def asm_variants() -> dict[str, Setup]:
    variants: dict[str, list[str]] = {
        "ASM (paper: μ = 20.241, ζ = 0.000333, 360 deg/s)": [],
        "ASM, μ = 25.6": ["section.mass_ratio=25.6"],
        "ASM, ζ = 0.002": ["section.damping_ratio=0.002"],
        "similar ASM (μ = 25.6, ζ = 0.002, 540 deg/s, 729.3/36)": [
            "section.mass_ratio=25.6",
            "section.damping_ratio=0.002",
            'actuator.max_rate="540 deg/s"',
            'actuator.max_hinge_moment="20.2583333 lbf*in/in"',
            'section.semichord="5.833333333 in"',
        ],
    }
    return {label: setup(load("asm_control", rep)) for label, rep in variants.items()}


def similarity(fs: Setup, asm: dict[str, Setup], gsm: Setup) -> dict[str, Any]:
    rows = []
    for label, s in [*asm.items(), ("GSM", gsm)]:
        for ratio in RATIOS:
            r = s.sim("case-I", ratio)
            f = fs.sim("case-I", ratio)
            nmin = min(len(r.time), len(f.time))

            def dev(x: np.ndarray, y: np.ndarray, n: int = nmin) -> float:
                return float(np.max(np.abs(x[:n] - y[:n])) / np.max(np.abs(y[:n])))

            same_grid = abs(r.response.time_step - f.response.time_step) < 1e-12
            rows.append(
                {
                    "label": label,
                    "ratio": ratio,
                    "vf": s.vf,
                    "mach": s.mach,
                    "json": r.to_json(),
                    "dev_plunge": dev(r.plunge, f.plunge) if same_grid else float("nan"),
                    "dev_pitch": dev(r.pitch, f.pitch) if same_grid else float("nan"),
                    "dev_flap": dev(r.flap, f.flap) if same_grid else float("nan"),
                    "dev_moment": dev(r.hinge_moment, f.hinge_moment)
                    if same_grid
                    else float("nan"),
                }
            )
    return {"rows": rows}


def hinge_scaling(fs: Setup, asm: dict[str, Setup]) -> dict[str, Any]:
    sc_f = fs.case.scales
    paper_asm = next(iter(asm.values()))
    sc_a = paper_asm.case.scales
    similar = list(asm.values())[-1]
    h_limit_fs = 729.3
    mu_ratio = paper_asm.case.section.mass_ratio / fs.case.section.mass_ratio
    out: dict[str, Any] = {
        "flap_span_moment": 50000.0 / FLAP_SPAN_IN,
        "l2": h_limit_fs / SCALE**2,
        "l2_mu": h_limit_fs / SCALE**2 * mu_ratio,
        "mu_ratio": mu_ratio,
        "moment_unit_fs": sc_f.moment_per_span,
        "moment_unit_asm": sc_a.moment_per_span,
        "moment_unit_ratio": sc_f.moment_per_span / sc_a.moment_per_span,
        "power_unit_ratio": sc_f.power_per_span / sc_a.power_per_span,
        "hbar_fs": h_limit_fs * LBF_IN_PER_IN / sc_f.moment_per_span,
        "hbar_asm": 20.26 * LBF_IN_PER_IN / sc_a.moment_per_span,
        "rate_fs": 90 * DEG / sc_f.pitch_frequency,
        "rate_asm": 360 * DEG / sc_a.pitch_frequency,
        "rate_similar": 90 * SCALE,
        "alpha_dot": 10 * DEG / sc_f.pitch_frequency,
        "alpha_dot_asm": 60 * DEG / sc_a.pitch_frequency,
        "gust_paper": 783.2 * math.tan(0.9 * DEG),
        "gust_ours": sc_f.speed(fs.vf) / FOOT * math.tan(0.9 * DEG),
        "mass_fs": sc_f.mass_per_span,
        "mass_asm": sc_a.mass_per_span,
        "rows": [],
    }
    for ratio in RATIOS:
        f = fs.sim("case-I", ratio).to_json()
        a = paper_asm.sim("case-I", ratio).to_json()
        s = similar.sim("case-I", ratio).to_json()
        out["rows"].append({"ratio": ratio, "fs": f, "asm": a, "similar": s})
    return out
