#!/usr/bin/env python
"""Closed-loop results of Presente & Friedmann (Tables 3–4, Figs. 5–14) against aeroscale.

Computes every number and figure of ``docs/validation/presente2001-control.md`` and writes
that file and ``docs/validation/figures/control_*.png``. One command, from the repository root:

    .venv/bin/python scripts/validation/presente2001_control.py

Nothing here changes the model. The cases in ``cases/presente2001`` are run as they are
(through ``aeroscale.engine.run``, exactly what ``aeroscale run`` does); the comparisons at the
paper's absolute V̄, on the paper's Mach number, with other observer settings or other
actuator limits are built here from the same providers with
``aeroscale.analysis.simulate.run_simulation``; every alternative *reading* of the paper (power
definitions, units of Eq. 21) is a post-processing of those responses, used to explain
differences, never to match the paper. Runtime about one minute on the 2-core reference VM.
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from aeroscale_actuators.flap import FlapActuator, FlapSettings
from aeroscale_actuators.pzt import PztActuator
from aeroscale_estimation.kalman import KalmanObserver, KalmanSettings

from aeroscale.analysis.simulate import run_simulation
from aeroscale.case.compose import parse_modifier
from aeroscale.case.load import load_case
from aeroscale.case.model import Case
from aeroscale.case.simulation import SimulationSettings
from aeroscale.engine import Aeroelastic, aeroelastic_system, flutter_at, run
from aeroscale.model.metrics import average_positive_power
from aeroscale.model.statespace import AeroelasticModel
from aeroscale.results import Results, SimulationResult

ROOT = Path(__file__).resolve().parents[2]
CASES = ROOT / "cases" / "presente2001"
DOC = ROOT / "docs" / "validation" / "presente2001-control.md"
FIGURES = ROOT / "docs" / "validation" / "figures"
COMMAND = ".venv/bin/python scripts/validation/presente2001_control.py"

# Units
INCH, FOOT = 0.0254, 0.3048
LBF = 4.4482216152605
PSI = LBF / INCH**2
HP = 550.0 * FOOT * LBF  # 745.6999 W
LBF_IN_PER_IN = LBF  # lbf·in/in = lbf = 4.448 N·m/m
DEG = math.pi / 180.0

# The paper
PAPER_VF, PAPER_MACH = 2.441, 0.702
PAPER_SPEEDS = (2.441, 2.502, 2.563)
RATIOS = (1.0, 1.025, 1.05)
TABLE3 = [  # V̄, ΔV̄ %, t̄1, t̄2, C̄_P, P_av "hp/s"
    (2.441, 0.00, 1.700, 26.65, 4.254e-9, 2.1102e-5),
    (2.502, 2.50, 1.650, 27.150, 5.050e-9, 2.6319e-5),
    (2.563, 5.00, 1.600, 27.550, 5.189e-9, 2.8378e-5),
]
TABLE4 = [  # V̄, t̄1, t̄2, C̄_P, P_av "hp/s"
    (2.441, 1.700, 26.65, 2.255e-8, 1.1186e-4),
    (2.502, 1.650, 27.150, 1.655e-8, 8.6253e-5),
    (2.563, 1.600, 27.550, 1.436e-8, 7.6222e-5),
]
SEMISPAN_FT = 26.33
FLAP_SPAN_IN = 68.5
SCALE = 6.0  # 1:6 models

CASE_I = {"kind": "pitch-rate", "value": "10 deg/s"}
CASE_II = {"kind": "pitch-step", "value": "0.9 deg"}
DURATION = 200.0


# ---------------------------------------------------------------------------------------------
# Set-up helpers
# ---------------------------------------------------------------------------------------------


def load(name: str, settings: Sequence[str] = ()) -> Case:
    """A case of cases/presente2001, optionally modified as ``--set KEY=VALUE`` would."""
    return load_case(CASES / f"{name}.toml", modifiers=[parse_modifier(s) for s in settings])


@dataclass
class Setup:
    """A case, its engine results, and the plant at the engine's Mach number."""

    case: Case
    results: Results
    system: Aeroelastic
    vf: float
    mach: float
    model: AeroelasticModel

    @property
    def sims(self) -> list[SimulationResult]:
        return self.results.simulations

    def sim(self, name: str, ratio: float) -> SimulationResult:
        for s in self.sims:
            if s.name == name and s.speed_ratio is not None and abs(s.speed_ratio - ratio) < 1e-12:
                return s
        raise KeyError((name, ratio))


def setup(case: Case) -> Setup:
    results = run(case)
    system = aeroelastic_system(case)
    flutter = results.open_loop.flutter
    assert flutter is not None
    mach = results.open_loop.locus_mach
    return Setup(case, results, system, flutter.speed, mach, system.model(mach))


def settings(
    disturbance: dict[str, str], observer: bool = False, duration: float = DURATION
) -> SimulationSettings:
    return SimulationSettings(
        name="x",
        disturbance=disturbance,  # type: ignore[arg-type]
        speed_ratios=[1.0],
        duration=duration,
        observer=observer,
    )


def simulate(
    s: Setup,
    speed: float,
    disturbance: dict[str, str] = CASE_I,
    *,
    model: AeroelasticModel | None = None,
    actuator: Any = None,
    observer: Any = None,
    vf: float | None = None,
) -> SimulationResult:
    c = s.case
    return run_simulation(
        model or s.model,
        speed,
        settings(disturbance, observer is not None),
        actuator or c.provider("actuator"),
        c.provider("controller"),  # type: ignore[arg-type]
        observer,
        c.scales,
        speed_ratio=speed / (vf or s.vf),
    )


def aero_hinge(model: AeroelasticModel, r: SimulationResult) -> np.ndarray:
    """C_h of the aerodynamic load vector {−C_l, 2C_m, 2C_h} along the response (RFA, Eq. 4)."""
    v = r.speed
    a = model.system_matrix(v)
    b = model.input_matrix(np.array([[0.0], [0.0], [1.0]]))
    x = r.response.states
    xd = x @ a.T + np.outer(r.hinge_moment, b[:, 0])
    n = model.dof
    rfa = model.rfa
    loads = (
        x[:, :n] @ rfa.c0.T
        + x[:, n : 2 * n] @ rfa.c1.T / v
        + xd[:, n : 2 * n] @ rfa.c2.T / v**2
        + x[:, 2 * n :] @ rfa.d.T
    )
    return np.asarray(0.5 * loads[:, 2])


def first_peak_below(r: SimulationResult) -> float | None:
    """Alternative t̄₂: the first local maximum of |α| after t̄₁ below 10% of the maximum."""
    mag = np.abs(r.pitch)
    peak = float(mag.max())
    i1 = int(np.argmax(mag))
    inner = mag[1:-1]
    idx = np.flatnonzero((inner >= mag[:-2]) & (inner >= mag[2:])) + 1
    idx = idx[(idx > i1) & (mag[idx] < 0.1 * peak)]
    return float(r.time[idx[0]]) if idx.size else None


def window_average(r: SimulationResult, p: np.ndarray, t1: float, t2: float) -> float:
    """Eq. (17)'s average of max(p, 0) over [t̄1, t̄2] (trapezoids on the samples)."""
    return average_positive_power(r.time, p, t1, t2)


def cp_factor(speed: float, mu: float) -> float:
    """C_P per unit P̄: πμ/(2V̄²)."""
    return math.pi * mu / (2.0 * speed**2)


def hp_per_ft(w_per_m: float) -> float:
    return w_per_m * FOOT / HP


def fmt(x: float | None, spec: str = ".3g") -> str:
    if x is None:
        return "—"
    if isinstance(x, float) and not math.isfinite(x):
        return "∞"
    return format(x, spec)


SUPERSCRIPT = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")


def sci(x: float | None, digits: int = 3) -> str:
    if x is None:
        return "—"
    if x == 0.0:
        return "0"
    e = math.floor(math.log10(abs(x)))
    m = x / 10**e
    return f"{m:.{digits - 1}f}·10{str(e).translate(SUPERSCRIPT)}"


def table(header: list[str], rows: list[list[str]]) -> str:
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(out)


# ---------------------------------------------------------------------------------------------
# 1. Table 3: flap power, t̄1, t̄2, units
# ---------------------------------------------------------------------------------------------


def power_readings(s: Setup, model: AeroelasticModel, r: SimulationResult) -> dict[str, float]:
    """Alternative nondimensional average powers (C̄_P) over the response's own window."""
    mu = s.case.section.mass_ratio
    f = cp_factor(r.speed, mu)
    t2 = r.t2 if r.t2 is not None else float(r.time[-1])
    ch = aero_hinge(model, r)
    kb = s.case.section.stiffness_matrix()[2, 2]
    spring = kb * r.flap * r.flap_rate
    return {
        "actuator": r.average_power_coefficient,
        "spring": f * window_average(r, spring, r.t1, t2),
        "nonspring": f * window_average(r, r.hinge_power - spring, r.t1, t2),
        "aero": window_average(r, ch * r.flap_rate, r.t1, t2),  # C_h β' is C_P already
        "aero_neg": window_average(r, -ch * r.flap_rate, r.t1, t2),
        "peak_aero_moment": float(np.max(np.abs(ch)))
        * 2
        * r.speed**2
        / (math.pi * mu)
        * s.case.scales.moment_per_span,
    }


def table3(fs: Setup, m702: AeroelasticModel, vf702: float) -> dict[str, Any]:
    sc = fs.case.scales
    mu = fs.case.section.mass_ratio
    # Units of P_av: the paper's own C̄_P → P_av conversion
    m = sc.mass_per_span
    unit = m * sc.semichord**2 * sc.pitch_frequency**3  # W/m
    us_m = mu * math.pi * 0.0023769 * (35.0 / 12.0) ** 2  # slug/ft
    us_unit = us_m * (35.0 / 12.0) ** 2 * 110.0**3  # ft·lbf/s per ft
    readings = []
    for v, _, _, _, cp, pav in TABLE3 + [(r[0], 0, 0, 0, r[3], r[4]) for r in TABLE4]:
        w_per_m = 2 * unit * v**2 / (math.pi * mu) * cp
        readings.append(
            {
                "speed": v,
                "cp": cp,
                "paper": pav,
                "W/m": w_per_m,
                "hp/ft": hp_per_ft(w_per_m),
                "hp/in": w_per_m * INCH / HP,
                "hp (semispan)": w_per_m * SEMISPAN_FT * FOOT / HP,
                "hp (flap span)": w_per_m * FLAP_SPAN_IN * INCH / HP,
                "ft·lbf/s per ft": w_per_m / LBF,
            }
        )
    rows: dict[str, list[dict[str, Any]]] = {}
    plants = {
        "A": (fs.model, fs.vf, [r * fs.vf for r in RATIOS]),
        "B": (fs.model, fs.vf, list(PAPER_SPEEDS)),
        "C": (m702, vf702, [r * vf702 for r in RATIOS]),
        "D": (m702, vf702, list(PAPER_SPEEDS)),
    }
    responses: dict[str, list[SimulationResult]] = {}
    for key, (model, vf, speeds) in plants.items():
        rows[key] = []
        responses[key] = []
        for v in speeds:
            r = (
                fs.sim("case-I", round(v / vf, 6))
                if key == "A"
                else simulate(fs, v, model=model, vf=vf)
            )
            responses[key].append(r)
            j = r.to_json()
            pr = power_readings(fs, model, r)
            # the aerodynamic hinge power over the paper's own window
            paper_row = TABLE3[len(rows[key])]
            ch = aero_hinge(model, r)
            pr["aero_paper_window"] = window_average(
                r, ch * r.flap_rate, paper_row[2], paper_row[3]
            )
            rows[key].append(
                {"json": j, "power": pr, "vf": vf, "speed": v, "t2_first_peak": first_peak_below(r)}
            )
    # consistency: C_h of the RFA against the flap equation's balance on one response
    r = responses["B"][0]
    model = fs.model
    a = model.system_matrix(r.speed)
    bm = model.input_matrix(np.array([[0.0], [0.0], [1.0]]))
    x = r.response.states
    xd = x @ a.T + np.outer(r.hinge_moment, bm[:, 0])
    sec = fs.case.section
    lhs = (
        xd[:, 3:6] @ sec.mass_matrix()[2]
        + x[:, 3:6] @ sec.damping_matrix()[2]
        + x[:, 0:3] @ sec.stiffness_matrix()[2]
        - r.hinge_moment
    )
    rhs = 2 * r.speed**2 / (math.pi * mu) * aero_hinge(model, r)
    ch_check = float(np.max(np.abs(lhs - rhs)) / np.max(np.abs(rhs)))
    return {
        "ch_check": ch_check,
        "unit_W_per_m": unit,
        "unit_us": us_unit,
        "mass": m,
        "mass_us": us_m,
        "readings": readings,
        "rows": rows,
        "responses": responses,
    }


# ---------------------------------------------------------------------------------------------
# 2. Table 4: PZT
# ---------------------------------------------------------------------------------------------


def pzt_hand(pzt: PztActuator, fs: Setup) -> dict[str, float]:
    """Eq. (21)'s ingredients recomputed by hand in US units and SI (independent of the plugin)."""
    g_lt, g_h = 0.87e6, 0.11e6  # psi
    t_c, t_h, t_p = 6 * 0.030, 1.0325, 0.11667  # in
    b_in, l_ft = 35.0, SEMISPAN_FT
    g = (2 * g_lt * t_c + g_h * t_h) / (2 * t_c + t_h)  # psi
    t_t = 2 * t_c + t_h + 2 * t_p
    h = t_t / 2
    jp = 20.0 / 9.0 * h**3 * b_in**3 / (h**2 + b_in**2)  # in⁴
    gj_lbf_in2 = g * jp
    gj_si = gj_lbf_in2 * LBF * INCH**2
    a, cb = fs.case.section.elastic_axis, fs.case.section.flap.hinge  # type: ignore[union-attr]
    cos_t = -cb
    sin_t = math.sqrt(1 - cos_t**2)
    kappa = sin_t * (cos_t - 1) / (2 * math.pi * (a + 0.5))
    l_m = l_ft * FOOT
    w = fs.case.scales.pitch_frequency
    pref_si = 16.0 / 9.0 * gj_si * w / l_m**2 * kappa**2  # W/m per (β β'), β' per t̄
    pref_nd = pref_si / fs.case.scales.power_per_span  # P̄ per (β β')
    kb = fs.case.section.stiffness_matrix()[2, 2]
    thin = 2.0 / 3.0 * b_in * t_t**3  # (1/3)(2b)t³, thin-strip torsion constant, in⁴
    jp_chord = 20.0 / 9.0 * h**3 * (2 * b_in) ** 3 / (h**2 + (2 * b_in) ** 2)
    jp_full_t = 20.0 / 9.0 * t_t**3 * b_in**3 / (t_t**2 + b_in**2)
    g_one_ply = (2 * g_lt * 0.030 + g_h * t_h) / (2 * 0.030 + t_h)
    tt_one = 2 * 0.030 + t_h + 2 * t_p
    jp_one = 20.0 / 9.0 * (tt_one / 2) ** 3 * b_in**3 / ((tt_one / 2) ** 2 + b_in**2)
    return {
        "G_psi": g,
        "G_Pa": g * PSI,
        "t_t": t_t,
        "Jp_in4": jp,
        "Jp_m4": jp * INCH**4,
        "GJ_lbf_in2": gj_lbf_in2,
        "GJ_SI": gj_si,
        "GJ_plugin": pzt.torsional_stiffness(fs.case.scales.semichord),
        "kappa": kappa,
        "kappa_plugin": pzt.twist_per_flap(fs.case.section),
        "prefactor_SI": pref_si,
        "prefactor_nd": pref_nd,
        "flap_spring_nd": kb,
        "spring_ratio": kb / pref_nd,
        "thin_strip_Jp": thin,
        "candidates": {
            "Eq. (21) as printed (SI or consistent US units)": 1.0,
            "J_p with the chord 2b for b": jp_chord / jp,
            "J_p with t_t for t_t/2": jp_full_t / jp,
            "J_p of a thin strip, (1/3)(2b)t_t³": thin / jp,
            "t_C = 0.030 in (one ply per face) in G and t_t": g_one_ply * jp_one / (g * jp),
            "∂α/∂y = α/l (no 0.75, drops 16/9)": 9.0 / 16.0,
            "κ² dropped (α = β)": 1.0 / kappa**2,
            "l for l², l in m": l_m,
            "l for l², l in ft": l_ft,
            "l for l², l in in": l_ft * 12,
            "G J_p in lbf·in², l² in ft² (×144)": 144.0,
            "÷ πρb²·b²ω_α³ (air mass) for ÷ m b²ω_α³ (×μ)": fs.case.section.mass_ratio,
            "β' per second for per t̄ (×ω_α)": w,
            "J_p with t_t for t_t/2 and κ² dropped": jp_full_t / jp / kappa**2,
        },
    }


def table4(fs: Setup, pz: Setup, m702: AeroelasticModel, vf702: float, t3: dict[str, Any]):
    pzt = pz.case.provider("actuator")
    assert isinstance(pzt, PztActuator)
    hand = pzt_hand(pzt, fs)
    rows = {}
    for key, model, vf in (("B", fs.model, fs.vf), ("D", m702, vf702)):
        rows[key] = []
        for i, v in enumerate(PAPER_SPEEDS):
            r = simulate(pz, v, model=model, vf=vf, actuator=pzt)
            flap = t3["rows"][key][i]["power"]
            rows[key].append({"json": r.to_json(), "flap": flap, "speed": v})
    ratio_rows = []
    for i, v in enumerate(PAPER_SPEEDS):
        paper_ratio = TABLE4[i][3] / TABLE3[i][4]
        entry = {"speed": v, "paper": paper_ratio}
        for key in ("B", "D"):
            pzt_cp = rows[key][i]["json"]["average_power_coefficient"]
            fl = rows[key][i]["flap"]
            entry[key] = {
                "pzt": pzt_cp,
                "vs_actuator": pzt_cp / fl["actuator"],
                "vs_aero": pzt_cp / fl["aero"],
                "needed_vs_paper_pzt": TABLE4[i][3] / pzt_cp,
                "needed_vs_ratio": paper_ratio / (pzt_cp / fl["aero"]),
            }
        ratio_rows.append(entry)
    # strain and voltage: case I (engine) and case II (same actuator)
    strain = []
    for name, dist in (("case I", CASE_I), ("case II", CASE_II)):
        for ratio in RATIOS:
            if name == "case I":
                j = pz.sim("case-I", ratio).to_json()
            else:
                j = simulate(pz, ratio * pz.vf, dist, actuator=pzt).to_json()
            strain.append({"case": name, "ratio": ratio, "json": j})
    return {"hand": hand, "rows": rows, "ratios": ratio_rows, "strain": strain, "actuator": pzt}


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
    res: dict[str, Any] = {}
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
    rows = []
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
    out = {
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


# ---------------------------------------------------------------------------------------------
# Figures
# ---------------------------------------------------------------------------------------------


def _upper(ev: np.ndarray) -> np.ndarray:
    return np.where(ev.imag > 1e-6, ev, np.nan + 0j)


def fig_root_loci(fs: Setup, asm: Setup, gsm: Setup, path: Path) -> None:
    fig, axes = plt.subplots(1, 2, figsize=(12, 5.2))
    ax = axes[0]
    ol = fs.results.open_loop.locus
    cl = fs.results.closed_loop_loci[0]
    sel = (ol.speeds >= 0.5) & (ol.speeds <= 3.0)
    for j in range(ol.eigenvalues.shape[1]):
        ev = _upper(ol.eigenvalues[sel, j])
        ax.plot(ev.real, ev.imag, color="0.75", lw=1.2, label="open loop" if j == 0 else None)
    sc = None
    for j in range(cl.eigenvalues.shape[1]):
        ev = _upper(cl.eigenvalues[sel, j])
        sc = ax.scatter(ev.real, ev.imag, c=cl.speeds[sel], s=4, cmap="viridis", vmin=0.5, vmax=3)
    for ratio, mk in zip(RATIOS, ("o", "s", "^"), strict=True):
        a = fs.model.system_matrix(ratio * fs.vf)
        row = next(r for r in fs.results.closed_loop if abs(r["speed_ratio"] - ratio) < 1e-9)
        ctl = fs.case.provider("controller")
        b = fs.model.input_matrix(np.array([[0.0], [0.0], [1.0]]))
        k = np.atleast_2d(ctl.gain(a, b))  # type: ignore[union-attr]
        ev = np.linalg.eigvals(a - b @ k)
        ev = ev[ev.imag > 1e-6]
        ax.plot(
            ev.real,
            ev.imag,
            mk,
            mfc="none",
            mec="r",
            ms=8,
            label=f"V̄ = {ratio:g} V̄_F (max Re {row['max_real_part']:.4f})",
        )
    ax.axvline(0, color="k", lw=0.6)
    ax.set_xscale("symlog", linthresh=0.1, linscale=2.0)
    ax.set_xlim(-3.0, 0.03)
    ax.set_ylim(0, 2.3)
    ax.set_xlabel("Re s/ω_α (symlog: linear for |Re| < 0.1)")
    ax.set_ylabel("Im s/ω_α")
    ax.set_title(f"Full scale, M = {fs.mach:.3f}: closed loop (colour = V̄), open loop grey")
    ax.legend(fontsize=7, loc="upper left")
    if sc is not None:
        fig.colorbar(sc, ax=ax, label="V̄")
    ax = axes[1]
    for s, color, label in (
        (fs, "k", "full scale"),
        (asm, "tab:blue", "ASM (paper's)"),
        (gsm, "tab:red", "GSM"),
    ):
        cl = s.results.closed_loop_loci[0]
        sel = (cl.speeds >= 0.5) & (cl.speeds <= 3.0)
        for j in range(cl.eigenvalues.shape[1]):
            ev = _upper(cl.eigenvalues[sel, j])
            ax.plot(
                ev.real,
                ev.imag,
                ".",
                color=color,
                ms=1.5,
                label=f"{label}, M = {s.mach:.3f}, V̄_F = {s.vf:.4f}" if j == 0 else None,
            )
    ax.axvline(0, color="k", lw=0.6)
    ax.set_xscale("symlog", linthresh=0.1, linscale=2.0)
    ax.set_xlim(-3.0, 0.03)
    ax.set_ylim(0, 2.3)
    ax.set_xlabel("Re s/ω_α (symlog: linear for |Re| < 0.1)")
    ax.set_title("Closed-loop loci, V̄ = 0.5–3 (LQR designed at each V̄)")
    ax.legend(fontsize=7, loc="upper left", markerscale=6)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _history(
    axes: np.ndarray,
    r: SimulationResult,
    label: str,
    style: dict[str, Any],
    nondim: bool,
    tmax: float = DURATION,
) -> None:
    t = r.time
    sel = t <= tmax
    axes[0].plot(t[sel], r.plunge[sel], label=label, **style)
    axes[1].plot(t[sel], np.degrees(r.pitch[sel]), **style)
    axes[2].plot(t[sel], np.degrees(r.flap[sel]), **style)
    axes[3].plot(t[sel], np.degrees(r.flap_rate[sel]) * r.scales.pitch_frequency, **style)
    unit = 1.0 if nondim else r.scales.moment_per_span / LBF_IN_PER_IN
    axes[4].plot(t[sel], r.hinge_moment[sel] * unit, **style)
    axes[5].plot(t[sel], r.power_coefficient[sel], **style)


def _history_axes(title: str, limits: dict[str, float] | None = None, nondim: bool = False):
    fig, axes = plt.subplots(3, 2, figsize=(12, 9), sharex=True)
    axes = axes.T.ravel()
    names = [
        "ξ = h/b",
        "α, deg",
        "β, deg",
        "dβ/dt, deg/s",
        "H̄ = H/(m b² ω_α²)" if nondim else "H, lbf·in/in",
        "C_P = H̄β'πμ/(2V̄²)",
    ]
    for ax, n in zip(axes, names, strict=True):
        ax.set_ylabel(n)
        ax.grid(alpha=0.3)
    for ax in axes[[2, 5]]:
        ax.set_xlabel("t̄ = ω_α t")
    if limits:
        for key, idx in (("beta", 2), ("rate", 3), ("moment", 4)):
            if key in limits:
                for sgn in (1, -1):
                    axes[idx].axhline(sgn * limits[key], color="0.5", ls=":", lw=0.8)
    fig.suptitle(title)
    return fig, axes


STYLES = [
    dict(color="k", lw=0.9),
    dict(color="tab:blue", lw=0.9),
    dict(color="tab:red", lw=0.9),
    dict(color="tab:green", lw=0.9),
    dict(color="tab:orange", lw=0.9),
]


def fig_case(
    results: list[tuple[str, SimulationResult]],
    title: str,
    path: Path,
    limits: dict[str, float] | None = None,
    tmax: float = DURATION,
    ylims: dict[int, tuple[float, float]] | None = None,
    nondim: bool = False,
) -> None:
    fig, axes = _history_axes(title, limits, nondim)
    for (label, r), style in zip(results, STYLES, strict=False):
        _history(axes, r, label, style, nondim, tmax)
    for idx, lim in (ylims or {}).items():
        axes[idx].set_ylim(*lim)
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def fig_similarity(fs: Setup, asm: dict[str, Setup], gsm: Setup, path: Path) -> None:
    fig, axes = plt.subplots(2, 3, figsize=(13, 7), sharex=True)
    entries = [("full scale", fs)] + [(k, v) for k, v in asm.items()] + [("GSM", gsm)]
    styles = [
        dict(color="k", lw=2.2, alpha=0.5),
        dict(color="tab:blue", lw=0.9),
        dict(color="tab:orange", lw=0.9, ls="--"),
        dict(color="tab:green", lw=0.9, ls="-."),
        dict(color="tab:red", lw=0.9, ls=":"),
        dict(color="tab:purple", lw=0.9),
    ]
    for col, ratio in enumerate((1.0, 1.05)):
        for (label, s), style in zip(entries, styles, strict=True):
            if label.startswith("ASM, "):
                continue
            r = s.sim("case-I", ratio)
            axes[0, col].plot(r.time, r.plunge, label=label, **style)
            axes[1, col].plot(r.time, np.degrees(r.pitch), **style)
        axes[0, col].set_title(f"case I at V̄ = {ratio:g} V̄_F (each model's own V̄_F)")
    for label, s in entries:
        if label.startswith("ASM, ") or label == "GSM":
            continue
        r = s.sim("case-I", 1.0)
        axes[0, 2].plot(
            r.time, r.hinge_moment, label=label, **styles[[e[0] for e in entries].index(label)]
        )
        axes[1, 2].plot(r.time, np.degrees(r.flap), **styles[[e[0] for e in entries].index(label)])
    axes[0, 2].set_title("V̄_F: nondimensional H̄ and β")
    axes[0, 0].set_ylabel("ξ = h/b")
    axes[1, 0].set_ylabel("α, deg")
    axes[0, 2].set_ylabel("H̄ = H/(m b² ω_α²)")
    axes[1, 2].set_ylabel("β, deg")
    for ax in axes[1]:
        ax.set_xlabel("t̄")
    for ax in axes.ravel():
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def fig_kalman(fs: Setup, responses: dict[str, list[SimulationResult]], path: Path) -> None:
    fig, axes = plt.subplots(2, 3, figsize=(13, 7), sharex=True)
    styles = [
        dict(color="k", lw=2.0, alpha=0.5),
        dict(color="tab:red", lw=0.9),
        dict(color="tab:purple", lw=0.9, ls="--"),
        dict(color="tab:blue", lw=0.9),
        dict(color="tab:green", lw=0.9, ls=":"),
    ]
    for (label, rs), style in zip(responses.items(), styles, strict=True):
        for col, r in enumerate(rs):
            axes[0, col].plot(r.time, r.plunge, label=label, **style)
            axes[1, col].plot(r.time, np.degrees(r.pitch), **style)
    for col, ratio in enumerate(RATIOS):
        axes[0, col].set_title(f"case I, V̄ = {ratio:g} V̄_F = {ratio * fs.vf:.4f}")
        axes[0, col].set_ylim(-0.012, 0.012)
        axes[1, col].set_ylim(-0.25, 0.25)
        axes[1, col].set_xlabel("t̄")
    axes[0, 0].set_ylabel("ξ = h/b")
    axes[1, 0].set_ylabel("α, deg")
    for ax in axes.ravel():
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def fig_power(fs: Setup, t3: dict[str, Any], t4: dict[str, Any], path: Path) -> None:
    fig, axes = plt.subplots(1, 3, figsize=(14, 4.3))
    pzt = t4["actuator"]
    for ax, r, v in zip(axes, t3["responses"]["B"], PAPER_SPEEDS, strict=True):
        ch = aero_hinge(fs.model, r)
        sel = r.time <= 50
        cp_pzt = np.asarray(
            pzt.power(r.hinge_moment, r.flap, r.flap_rate, fs.case.section, fs.case.scales)
        ) * cp_factor(r.speed, fs.case.section.mass_ratio)
        ax.plot(
            r.time[sel],
            r.power_coefficient[sel],
            color="k",
            lw=0.9,
            label="actuator H̄β' (aeroscale's C_P)",
        )
        ax.plot(
            r.time[sel],
            30 * ch[sel] * r.flap_rate[sel],
            color="tab:red",
            lw=0.9,
            label="30 × aerodynamic C_h β'",
        )
        ax.plot(
            r.time[sel],
            30 * cp_pzt[sel],
            color="tab:green",
            lw=0.9,
            label="30 × PZT, Eq. (21) as printed",
        )
        ax.set_title(f"V̄ = {v} (= {v / fs.vf:.3f} V̄_F), case I, plant B")
        ax.set_xlabel("t̄")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("C_P")
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


# ---------------------------------------------------------------------------------------------
# The document
# ---------------------------------------------------------------------------------------------


def pzt_factor_range(r4: list[dict[str, Any]]) -> tuple[float, float]:
    """Smallest and largest factor Eq. (21) would need to give Table 4, over plants B and D."""
    needed = [
        x[plant][key]
        for x in r4
        for plant in ("B", "D")
        for key in ("needed_vs_ratio", "needed_vs_paper_pzt")
    ]
    return min(needed), max(needed)


def render(d: dict[str, Any]) -> str:
    fs: Setup = d["fs"]
    vf, mach = fs.vf, fs.mach
    vf702 = d["vf702"]
    t3 = d["t3"]
    t4 = d["t4"]
    kal = d["kalman"]
    sat = d["sat"]
    sim = d["similarity"]
    hs = d["hinge"]
    gsm: Setup = d["gsm"]
    r4 = t4["ratios"]

    def unit_ratio(key: str) -> float:
        return float(t3["readings"][0][key] / t3["readings"][0]["paper"])

    inv_aero = [1 / x["B"]["vs_aero"] for x in r4]
    need_ratio_lo = min(min(x["B"]["needed_vs_ratio"], x["D"]["needed_vs_ratio"]) for x in r4)
    need_pzt_hi = max(max(x["B"]["needed_vs_paper_pzt"], x["D"]["needed_vs_paper_pzt"]) for x in r4)
    paper_kalman = d["kalman"]["I"]["V₁ = 0, V₂ = I (paper), x̂(0) = 0"][0]
    asm_dev = max(
        r["dev_plunge"] for r in d["similarity"]["rows"] if r["label"].startswith("ASM (paper")
    )
    L: list[str] = []
    w = L.append

    w("# Presente & Friedmann (2001): closed loop — flutter suppression, saturation, power, PZT\n")
    w(
        "<!-- Generated by scripts/validation/presente2001_control.py; edit the script, not "
        "this file. -->\n"
    )
    w(
        f"All numbers and figures below come from one command (20–40 s on the 2-core "
        f"reference VM, depending on its load):\n\n```\n{COMMAND}\n```\n"
    )
    w(
        "It runs the cases `cases/presente2001/{full_scale_control, full_scale_tight_limit, "
        "asm_control, gsm_control, pzt_control}.toml` through `aeroscale.engine.run` (what "
        "`aeroscale run` does), and builds the extra comparisons (the paper's absolute speeds, "
        "the paper's Mach number, other observer settings and actuator limits) from the same "
        "providers with `aeroscale.analysis.simulate.run_simulation`. Nothing is tuned: where "
        "the paper differs, the alternatives are post-processings or modified copies of a case, "
        "used to explain the difference. Model details: `docs/theory.md` §9. Open loop: "
        "`docs/validation/presente2001.md`.\n"
    )

    # ---------------------------------------------------------------- context
    w("## 0. Context and summary\n")
    w(
        f"aeroscale's matched-point flutter for the full scale is **V̄_F = {vf:.4f} at "
        f"M = {mach:.4f}** (paper: 2.441 at 0.702); with the DLM loads at the paper's M = 0.702 "
        f"it is V̄_F = {vf702:.4f}. The closed-loop cases simulate at multiples of the model's own "
        f"V̄_F, so the case files' speeds are V̄ = {', '.join(f'{r * vf:.4f}' for r in RATIOS)} "
        f"where the paper's are 2.441/2.502/2.563. Both comparisons are given where they matter: "
        f"**equal V̄/V̄_F** (the same margin above flutter; the physically meaningful one for "
        f"suppression) and **equal V̄** (the paper's numbers literally; 2.441 is "
        f"{PAPER_SPEEDS[0] / vf:.3f} V̄_F on the matched plant and {PAPER_SPEEDS[0] / vf702:.3f} "
        f"V̄_F at M = 0.702). Plants used: **A** the engine's (M = {mach:.4f}, V̄ = r·V̄_F), "
        f"**B** the same plant at the paper's V̄, **C** the DLM/Roger plant at M = 0.702 at "
        f"r·{vf702:.4f}, **D** M = 0.702 at the paper's V̄. LQR Q̄ = I, R̄ = 1, λ = 100 "
        f"designed at each simulated speed; limits 4°, 90°/s, 729.3 lbf·in/in; Δt̄ = 0.04, "
        f"t̄ = 0–200.\n"
    )
    w("Key findings:\n")
    a0 = t3["rows"]["A"]
    b0 = t3["rows"]["B"]
    aero_ratio = [b0[i]["power"]["aero"] / TABLE3[i][4] for i in range(3)]
    aero_ratio_d = [t3["rows"]["D"][i]["power"]["aero"] / TABLE3[i][4] for i in range(3)]
    t2_dev = [(t3["rows"]["D"][i]["json"]["t2"] / TABLE3[i][3] - 1) * 100 for i in range(3)]
    spring_share = [b0[i]["power"]["spring"] / b0[i]["power"]["actuator"] for i in range(3)]
    rest_share = [b0[i]["power"]["nonspring"] / b0[i]["power"]["actuator"] for i in range(3)]
    early_dip = t3["rows"]["D"][2]["t2_first_peak"] or float("nan")
    w(
        f'1. **P_av in Tables 3–4 is horsepower per foot of span** ("hp/s" is a misprint): '
        f"2 m b² ω_α³ (V̄²/πμ) C̄_P with m = μπρ₀b² reproduces the paper's own P_av column from "
        f"its C̄_P column to ≤ "
        f"{sorted(abs(r['hp/ft'] / r['paper'] - 1) for r in t3['readings'])[-2] * 100:.3f}% "
        f"in five of the six rows (the sixth, Table 4 at V̄ = 2.563, is "
        f"{(t3['readings'][5]['hp/ft'] / t3['readings'][5]['paper'] - 1) * 100:+.1f}% off: a "
        f"misprint in one of its two columns); hp per inch, per semispan or ft·lbf/s per ft are "
        f"off by factors {unit_ratio('hp/in'):.4f}, {unit_ratio('hp (semispan)'):.2f} and "
        f"{unit_ratio('ft·lbf/s per ft'):.0f}.\n"
    )
    w(
        f"2. **The paper's flap C̄_P is the power of the *aerodynamic* hinge moment**, C_h β' "
        f"(Eq. 16 read literally with the C_h of the load vector), not of the actuator moment "
        f"H_e of Eq. (8). aeroscale's actuator power (which must also work the flap's spring, "
        f"r_β²(ω_β/ω_α)² = {t4['hand']['flap_spring_nd']:.3f}) is "
        f"{min(b0[i]['power']['actuator'] / TABLE3[i][4] for i in range(3)):.0f}–"
        f"{max(b0[i]['power']['actuator'] / TABLE3[i][4] for i in range(3)):.0f}× the paper's "
        f"C̄_P (at the paper's V̄); the aerodynamic hinge power of the same responses is "
        f"{min(aero_ratio):.2f}–{max(aero_ratio):.2f}× the paper's, with the same rise with V̄. "
        f"t̄₁ agrees to a few per cent; t̄₂ agrees at the paper's V̄ on the M = 0.702 plant "
        f"({min(t2_dev):+.0f} to {max(t2_dev):+.0f}%), not at V̄_F itself (t̄₂ = "
        f"{a0[0]['json']['t2']:.0f} against 26.65: the "
        f"LQR reflection of a neutral flutter pole is barely damped).\n"
    )
    r4 = t4["ratios"]
    w(
        f"3. **PZT (Table 4)**: the hand recomputation confirms the plugin (G J_p = "
        f"{t4['hand']['GJ_SI']:.4g} N·m², κ = {t4['hand']['kappa']:.4f}); Eq. (21) as printed "
        f"gives {1 / r4[0]['B']['vs_actuator']:.0f}× *less* power than the actuator flap power and "
        f"{min(inv_aero):.1f}–{max(inv_aero):.1f}× "
        f"less than the aerodynamic hinge power, where the paper has 2.8–5.3× *more*. Table 4 "
        f"needs Eq. (21) × ≈ "
        f"{need_ratio_lo:.0f}–{need_pzt_hi:.0f}; "
        f"l for l² with l in feet (×26.3) or a normalisation by the air mass πρb² instead of m "
        f"(×μ = 25.6) fit, but the tables cannot tell which (§2). Strain and voltage are within "
        f"200 µε / 200 V for case I by a wide margin; the voltage limit, not the strain, is the "
        f"binding one (β_eq ≤ "
        f"{math.degrees(t4['strain'][0]['json']['pzt_flap_equivalent_for_voltage_limit']):.2f}°).\n"
    )
    kI = kal["I"]
    slow4 = [
        (kI["V₁ = 10⁻⁴ I"][i]["t2"] / kI["full-state feedback"][i]["t2"] - 1) * 100
        for i in range(3)
    ]
    w(
        f"4. **Kalman (Fig. 7)**: with V₁ = 0, V₂ = I and x̂(0) = 0 the response at V̄_F "
        f"*oscillates without converging* (α "
        f"{math.degrees(paper_kalman['peak_pitch']):.3f}° → "
        f"{math.degrees(paper_kalman['final_pitch_amplitude']):.3f}° at t̄ = 200), "
        f"as in the paper — the uncorrected initial estimation error of the neutral flutter "
        f"mode; above V̄_F it decays, only slower than full-state feedback. The paper's "
        f"divergence at 1.05 V̄_F cannot come from a perfect-model steady-state filter in case "
        f"I (no limit is reached, and the linear loop separates into eig(A−BK) ∪ eig(A−LC), "
        f"verified); a filter designed once at V̄_F diverges at 1.05 (and already at 1.025) "
        f"V̄_F. Process noise V₁/V₂ = 10⁻² (on all states, the velocities or the lag states) or "
        f"V₁ = 1 on the lag states recovers full-state performance; 10⁻⁴ stabilises but is "
        f"{min(slow4):.0f}–{max(slow4):.0f}% slower (t̄₂).\n"
    )
    sr = sat["rows"]
    w(
        f"5. **Saturation (case II)**: peak plunge at V̄_F is "
        f"{sr[0]['json']['peak_plunge'] * 100:.1f}% "
        f"(4°) and {sr[3]['json']['peak_plunge'] * 100:.1f}% (1.5°) of the semichord, against "
        f"the paper's 10% and 15%: the peak comes in the first cycle (t̄ ≈ "
        f"{sat['peak_times'][0]:.0f}), is set by the initial condition and is the same without "
        f"any limit ({sat['unlimited'][0]['peak_plunge'] * 100:.1f}%). The 1.5° limit does "
        f"reduce the stabilisable margin, and the rate limit is what destabilises: see §5.\n"
    )
    w(
        f"6. **Scaling**: 729.3/6² = {hs['l2']:.2f} lbf·in/in reproduces the paper's ASM limit "
        f"(Eq. 16 at equal μ); with the ASM's own μ = 20.241 the similar value is "
        f"{hs['l2_mu']:.2f}. The scaled rate limit should be 90 × 6 = 540°/s, not the paper's "
        f"(and `asm_control.toml`'s) 360°/s; neither binds in case I. A truly similar ASM "
        f"(μ and ζ kept) reproduces the full-scale nondimensional response to "
        f"{max(r['dev_plunge'] for r in sim['rows'] if r['label'].startswith('similar')):.0e}; "
        f"the paper's ASM (μ = 20.241, ζ = 0.000333) flutters at V̄_F = "
        f"{d['asm']['ASM (paper: μ = 20.241, ζ = 0.000333, 360 deg/s)'].vf:.4f} and its response "
        f"differs by up to "
        f"{asm_dev * 100:.0f}% "
        f"of the peak.\n"
    )
    w(
        "Figure numbering: the paper's captions and its text disagree (the text calls the ASM "
        "plunge Fig. 11 and the saturation plots Figs. 13–14, the captions call those the power "
        "coefficient and the ASM/GSM root loci). Below, figures are named by content.\n"
    )

    # ---------------------------------------------------------------- Table 3
    w("## 1. Table 3 — flap, full scale, case I\n")
    w(
        "Definitions (aeroscale, `docs/theory.md` §9.7, the paper's Eq. 17): t̄₁ = time of "
        'the maximum |α|; t̄₂ = the time after which |α| stays below 10% of that maximum ("pitch '
        "oscillations reduced by 90% from its maximum value\"); C_P = H̄β'·πμ/(2V̄²) so that "
        "P = H β̇ = 2 m b² ω_α³ (V̄²/πμ) C_P (Eq. 17's line above); C̄_P = the average of "
        "max(C_P, 0) over [t̄₁, t̄₂] (negative power neglected, as the paper says); P̄_av = "
        "(2V̄²/πμ) C̄_P (Eq. 17) and P_av = m b² ω_α³ P̄_av per unit span. Case I: α'(0) = "
        f"10°/s ÷ ω_α = {hs['alpha_dot']:.8f} (paper: 0.00158666).\n"
    )
    w("### 1.1 What P_av is\n")
    w(
        f"m = μπρ₀b² = {t3['mass']:.3f} kg/m = {t3['mass_us']:.4f} slug/ft (ρ₀ = 1.225 kg/m³), "
        f"m b² ω_α³ = {t3['unit_W_per_m']:.5g} W/m = {t3['unit_us']:.5g} ft·lbf/s per ft. The "
        f"paper's P_av from its own C̄_P under each reading of the unit (ratio to the printed "
        f"P_av):\n"
    )
    rows = []
    for r in t3["readings"]:
        rows.append(
            [f"{r['speed']}", sci(r["cp"], 4), sci(r["paper"], 5)]
            + [
                f"{r[k] / r['paper']:.4g}"
                for k in (
                    "hp/ft",
                    "hp/in",
                    "hp (semispan)",
                    "hp (flap span)",
                    "ft·lbf/s per ft",
                    "W/m",
                )
            ]
        )
    w(
        table(
            [
                "V̄",
                "C̄_P (paper)",
                "P_av (paper)",
                "hp/ft",
                "hp/in",
                "hp per semispan",
                "hp per flap (68.5 in)",
                "ft·lbf/s per ft",
                "W/m",
            ],
            rows,
        )
        + "\n\n(rows 1–3 Table 3, rows 4–6 Table 4)\n"
    )
    w(
        "Only **hp per foot of span** reproduces the column (to the printed digits, except the "
        "last Table 4 row, 3% off, evidently a misprint), in both tables. So the paper's P_av is "
        "P in hp/ft, computed from C̄_P with the wing's m in both "
        'tables (also for the PZT, whatever "m_s" in the text means). This conversion is used '
        "below for aeroscale's hp/ft column.\n"
    )

    w("### 1.2 Table 3 beside aeroscale (actuator power)\n")
    rows = []
    for v, dv, t1, t2, cp, pav in TABLE3:
        rows.append(
            [
                "paper",
                f"{v}",
                f"{dv:.2f}",
                f"{t1:.3f}",
                f"{t2:.2f}",
                sci(cp, 4),
                sci(pav, 5),
                "—",
                "—",
                "—",
            ]
        )
    labels = {
        "A": f"A: M = {mach:.3f}, r·V̄_F",
        "B": f"B: M = {mach:.3f}, paper V̄",
        "C": "C: M = 0.702, r·V̄_F",
        "D": "D: M = 0.702, paper V̄",
    }
    for key in "ABCD":
        for row in t3["rows"][key]:
            j = row["json"]
            rows.append(
                [
                    labels[key],
                    f"{row['speed']:.4f}",
                    f"{(row['speed'] / row['vf'] - 1) * 100:.2f}",
                    f"{j['t1']:.2f}",
                    fmt(j["t2"], ".2f"),
                    sci(j["average_power_coefficient"]),
                    sci(hp_per_ft(j["average_power"])),
                    f"{j['peak_plunge']:.4f}",
                    f"{math.degrees(j['peak_flap']):.3f}",
                    f"{j['peak_hinge_moment'] / LBF_IN_PER_IN:.0f}",
                ]
            )
    w(
        table(
            [
                "",
                "V̄",
                "ΔV̄ % (own V̄_F)",
                "t̄₁",
                "t̄₂",
                "C̄_P",
                "P_av, hp/ft",
                "peak ξ",
                "peak β, °",
                "peak H, lbf·in/in",
            ],
            rows,
        )
        + "\n"
    )
    cI = [row["json"] for row in t3["rows"]["C"]]
    dI = [row["json"] for row in t3["rows"]["D"]]
    c_t1 = ", ".join(format(j["t1"], ".2f") for j in cI)
    c_t1d = ", ".join(
        format((j["t1"] / TABLE3[i][2] - 1) * 100, "+.1f") + "%" for i, j in enumerate(cI)
    )
    d_t2d = ", ".join(
        format((j["t2"] / TABLE3[i][3] - 1) * 100, "+.0f") + "%" if j["t2"] else "—"
        for i, j in enumerate(dI)
    )
    w(
        f"**t̄₁** (time of the pitch maximum, a quarter period of the pitch-dominated response "
        f"to the initial rate): at equal V̄/V̄_F on the M = 0.702 plant (C) "
        f"{c_t1} against 1.70/1.65/1.60 ({c_t1d}); "
        f"the sampling is Δt̄ = 0.04 (2.4% of t̄₁), the paper's apparently 0.05. Agreement.\n"
    )
    w(
        f"**t̄₂**: at the paper's V̄ on the paper's Mach (D) "
        f"{', '.join(fmt(j['t2'], '.1f') for j in dI)} against 26.65/27.15/27.55 "
        f"({d_t2d}); at "
        f"equal V̄/V̄_F the flutter-speed row is far off ({a0[0]['json']['t2']:.0f} on A, "
        f"{cI[0]['t2']:.0f} on C). The reason is the plant, not the metric: exactly at V̄_F the "
        f"flutter pole is neutral and the LQR (λ = 100, a 'high control cost') only moves it to "
        f"Re = {fs.results.closed_loop[0]['max_real_part']:.4f} (A), so the flutter-mode part "
        f"of α decays by 90% only after ~ln 10/0.011 ≈ 200 t̄; where it starts from a smaller "
        f"share of the peak, sooner (101). At 5–11% above V̄_F the slowest closed-loop pole is "
        f"at Re ≈ −0.03 on both plants and t̄₂ settles at 30–36, close to the paper's ≈ 27 at all "
        f"three speeds. The paper's t̄₂ grows slightly with V̄ and is ≈ 27 even at its V̄_F; "
        f"ours falls with V̄ from a large value — consistent with the paper's closed-loop "
        f"flutter pole at 'V̄_F' being better damped than a reflection of a neutral pole allows "
        f"(unexplained; the paper gives no closed-loop eigenvalues). t̄₂ is the last crossing of "
        f"10% "
        f'of the peak, resolved to Δt̄; the paper\'s "reduced by 90% from its maximum value" '
        f"admits no earlier reading that is robust (the pitch history has small early local "
        f"maxima below 10% — e.g. at t̄ = {early_dip:.2f} on the last D row — long before the "
        f"oscillation has decayed).\n"
    )

    w("### 1.3 The power: which hinge moment?\n")
    w(
        "The same responses, power post-processed four ways (C̄_P, nondimensional, each over "
        "the response's own [t̄₁, t̄₂]): the actuator moment H̄ (aeroscale's definition); its "
        "part r_β²(ω_β/ω_α)²β that works the flap's own spring; the rest; and the aerodynamic "
        "hinge moment C_h of the load vector (RFA, Eq. 4) times β' — also over the paper's own "
        f"window [t̄₁, t̄₂] of Table 3. (Check: this C_h equals the flap equation's balance "
        f"M̄_β q'' + C̄_β q' + K̄_β q − H̄ divided by 2V̄²/πμ to {t3['ch_check']:.0e}.)\n"
    )
    rows = []
    for key in ("B", "D"):
        for i, row in enumerate(t3["rows"][key]):
            p = row["power"]
            rows.append(
                [
                    labels[key],
                    f"{row['speed']}",
                    sci(TABLE3[i][4], 4),
                    sci(p["actuator"]),
                    sci(p["spring"]),
                    sci(p["nonspring"]),
                    sci(p["aero"]),
                    f"{p['aero'] / TABLE3[i][4]:.2f}",
                    sci(p["aero_paper_window"]),
                    f"{p['aero_paper_window'] / TABLE3[i][4]:.2f}",
                    sci(p["aero_neg"]),
                    f"{p['peak_aero_moment'] / LBF_IN_PER_IN:.2f}",
                ]
            )
    w(
        table(
            [
                "plant",
                "V̄",
                "paper C̄_P",
                "actuator H̄β'",
                "spring part",
                "non-spring part",
                "aero C_hβ'",
                "÷ paper",
                "aero, paper's window",
                "÷ paper",
                "aero −C_hβ'",
                "peak aero H, lbf·in/in",
            ],
            rows,
        )
        + "\n"
    )
    w(
        f"The actuator's power is the rate of change of the flap spring's energy, almost "
        f"entirely: the spring part alone, positive part averaged, is "
        f"{min(spring_share) * 100:.0f}–{max(spring_share) * 100:.0f}% of the total and the "
        f"remainder {min(rest_share) * 100:.0f}–{max(rest_share) * 100:.0f}% (negative power, the "
        f"release of the spring energy, being neglected). It is "
        f"{min(b0[i]['power']['actuator'] / TABLE3[i][4] for i in range(3)):.0f}–"
        f"{max(b0[i]['power']['actuator'] / TABLE3[i][4] for i in range(3)):.0f}× the paper's. "
        f"The aerodynamic hinge power C_hβ' reproduces the paper's magnitude "
        f"({min(aero_ratio):.2f}–{max(aero_ratio):.2f}× on B, with a nearly constant ratio, i.e. "
        f"the same rise from 2.441 to 2.563), and the peak aerodynamic hinge moment is only "
        f"~1 lbf·in/in against an actuator moment of "
        f"{b0[0]['json']['peak_hinge_moment'] / LBF_IN_PER_IN:.0f} lbf·in/in. Eq. (16), "
        f"H̄ = 2(V̄²/πμ)C_h, is exactly the flap entry of the load vector of Eq. (1), so reading "
        f"its C_h as the aerodynamic coefficient is natural. Further support: the paper's "
        f"Table 4/Table 3 ratio varies with V̄ (5.3, 3.3, 2.8), which is impossible if the flap "
        f"power were, like ours, dominated by a spring term ∝ ββ' that has the same form as "
        f"Eq. (21) (our actuator-to-PZT ratio is constant, §2). On the M = 0.702 plant the ratio "
        f"is {min(aero_ratio_d):.2f}–{max(aero_ratio_d):.2f}; the remaining "
        f"{(1 - max(aero_ratio)) * 100:.0f}–{(1 - min(aero_ratio_d)) * 100:.0f}% is of the size "
        f"the different plants (flutter speeds {vf:.3f}/{vf702:.3f} against 2.441, hence "
        f"different margins at equal V̄) and windows produce; it is not resolved further. "
        f"**Conclusion**: aeroscale's `average_power` is the actuator's mechanical power "
        f"(what a servo must deliver; the physically required quantity, and our default); the "
        f"paper's C̄_P is the aerodynamic hinge power, which ignores the work done on the flap's "
        f"elastic restraint and inertia. Both are shown in the power figure.\n"
    )
    w("![Power coefficient](figures/control_power.png)\n")
    w(
        "*Case I at the paper's V̄ (plant B), first 50 t̄ as in the paper's power figure: "
        "aeroscale's actuator C_P against 30× the aerodynamic C_hβ'.*\n"
    )

    # ---------------------------------------------------------------- Table 4
    h = t4["hand"]
    w("## 2. Table 4 — piezoelectric twist (Eqs. 18–21)\n")
    w("### 2.1 Eq. (21) by hand\n")
    w(
        f"- G = (2G_LT t_C + G_H t_H)/(2t_C + t_H) with t_C = 6 × 0.030 = 0.18 in per face sheet: "
        f"**{h['G_psi'] / 1e6:.5f} Mpsi = {h['G_Pa'] / 1e9:.4f} GPa**.\n"
        f"- t_t = 2t_C + t_H + 2t_P = {h['t_t']:.4f} in; J_p = (20/9)(t_t/2)³b³/((t_t/2)² + b²) "
        f"= **{h['Jp_in4']:.3f} in⁴ = {h['Jp_m4']:.4e} m⁴** (for comparison the thin-strip "
        f"torsion constant (1/3)(2b)t_t³ = {h['thin_strip_Jp']:.1f} in⁴: the printed formula is "
        f"≈ (5/18)bt_t³, 0.42× of it).\n"
        f"- G J_p = {h['GJ_lbf_in2']:.5g} lbf·in² = **{h['GJ_SI']:.5g} N·m²** (plugin: "
        f"{h['GJ_plugin']:.5g}).\n"
        f"- κ = sin θ_f(cos θ_f − 1)/(2π(a + ½)), cos θ_f = −c_β: **{h['kappa']:.5f}** (plugin "
        f"{h['kappa_plugin']:.5f}).\n"
        f"- Prefactor (16/9) G J_p ω_α κ²/l² with l = 26.33 ft = {SEMISPAN_FT * FOOT:.4f} m: "
        f"**{h['prefactor_SI']:.5g} W/m per unit ββ'** (β' per t̄); divided by m b² ω_α³: "
        f"**{h['prefactor_nd']:.4e}**. The flap's spring in the same units, r_β²(ω_β/ω_α)² = "
        f"{h['flap_spring_nd']:.3f}: **{h['spring_ratio']:.0f}× stiffer**. Units check: "
        f"N·m² · s⁻¹ / m² = W/m, a power per unit span, as Eq. (20) says.\n"
    )
    w(
        "The plugin's numbers are confirmed. Since both the PZT power and the spring part of the "
        "flap power are elastic-energy rates ∝ ββ', the PZT twist of the *same* β costs ≈ 1/"
        f"{h['spring_ratio']:.0f} of the actuator's flap power — the other engineer's finding "
        "holds.\n"
    )
    w("### 2.2 Table 4 beside aeroscale\n")
    rows = []
    for i, (v, t1, t2, cp, pav) in enumerate(TABLE4):
        x = r4[i]
        rows.append(
            [f"{v}", f"{t1:.3f}", f"{t2:.2f}", sci(cp, 4), sci(pav, 5), f"{x['paper']:.2f}"]
            + [
                item
                for key in ("B", "D")
                for item in (
                    sci(x[key]["pzt"]),
                    sci(hp_per_ft(t4["rows"][key][i]["json"]["average_power"])),
                    f"1/{1 / x[key]['vs_actuator']:.0f}",
                    f"{x[key]['vs_aero']:.3f}",
                )
            ]
        )
    w(
        table(
            [
                "V̄",
                "t̄₁ (paper)",
                "t̄₂ (paper)",
                "C̄_P (paper)",
                "P_av hp/ft (paper)",
                "paper PZT/flap",
                "B: C̄_P Eq. 21",
                "B: hp/ft",
                "B: PZT/actuator",
                "B: PZT/aero C_hβ'",
                "D: C̄_P Eq. 21",
                "D: hp/ft",
                "D: PZT/actuator",
                "D: PZT/aero C_hβ'",
            ],
            rows,
        )
        + "\n"
    )
    w(
        "The paper's t̄₁, t̄₂ columns are identical to Table 3's: the same simulation (the "
        "equivalent flap), as in aeroscale. The factor by which Eq. (21) would have to be "
        "multiplied to give Table 4 — directly (paper C̄_P ÷ ours), or through the ratio to the "
        "aerodynamic flap power (which removes the plant differences of §1):\n"
    )
    rows = []
    for x in r4:
        rows.append(
            [
                f"{x['speed']}",
                f"{x['B']['needed_vs_paper_pzt']:.1f}",
                f"{x['D']['needed_vs_paper_pzt']:.1f}",
                f"{x['B']['needed_vs_ratio']:.1f}",
                f"{x['D']['needed_vs_ratio']:.1f}",
            ]
        )
    w(
        table(
            [
                "V̄",
                "paper ÷ ours, B",
                "paper ÷ ours, D",
                "via PZT/aero ratio, B",
                "via PZT/aero ratio, D",
            ],
            rows,
        )
        + "\n"
    )
    w("Candidate misreadings of Eq. (21) and its data, and the factor each produces:\n")
    rows = [[k, f"{v:.3g}"] for k, v in h["candidates"].items()]
    w(table(["reading", "factor on Eq. (21)"], rows) + "\n")
    need_lo, need_hi = pzt_factor_range(r4)
    w(
        f"**What reproduces**: the PZT/flap *structure* — the same t̄₁, t̄₂, a PZT power that "
        f"falls with V̄ (ours: {', '.join(sci(x['D']['pzt']) for x in r4)} on D, i.e. "
        f"1 : {r4[1]['D']['pzt'] / r4[0]['D']['pzt']:.2f} : "
        f"{r4[2]['D']['pzt'] / r4[0]['D']['pzt']:.2f}, "
        f"paper 1 : 0.73 : 0.64) while the aerodynamic flap power rises. **What does not**: the "
        f"magnitude — Table 4 needs Eq. (21) × {need_lo:.0f}–{need_hi:.0f}. The single readings "
        f"that land in that band are 'l for l²' with l in feet (×26.3), a division by the air "
        f'mass πρb²·b²ω_α³ instead of m b²ω_α³ (×μ = 25.6; "m_s" in the text might be such a '
        f"mass — but Table 4's P_av is converted back with the wing's m, §1.1), or J_p with t_t "
        f"for t_t/2 combined with a dropped κ² (×24); the spread of the required factor "
        f"({need_lo:.0f}–{need_hi:.0f}, from our plants and β histories not being the paper's) "
        f"cannot separate them. None is "
        f"adopted: aeroscale keeps Eq. (21) as printed, with consistent units. With a factor "
        f"≈ 25 the PZT would cost "
        f"{25 * min(min(x['B']['vs_aero'], x['D']['vs_aero']) for x in r4):.1f}–"
        f"{25 * max(max(x['B']['vs_aero'], x['D']['vs_aero']) for x in r4):.1f}× the "
        f"*aerodynamic* flap power, as the paper says, but it would "
        f"still cost ≈ 1/"
        f"{1 / (r4[0]['B']['vs_actuator'] * 25):.0f} of the *actuator* flap power.\n"
    )
    w("### 2.3 Strain and voltage against 200 µε and 200 V\n")
    w(
        "The paper gives no formula; the plugin's model (`docs/theory.md` §9.8: two PZT "
        "layers over the chord, arm Z_ma, producing the twisting moment M_y = G J_p ∂α/∂y; free "
        "strain ε = d₃₁V/t_P) gives:\n"
    )
    rows = []
    for x in t4["strain"]:
        j = x["json"]
        rows.append(
            [
                x["case"],
                f"{x['ratio']:g}",
                j["outcome"],
                f"{math.degrees(j['peak_flap']):.3f}",
                f"{math.degrees(j['pzt_peak_twist']):.3f}",
                f"{j['pzt_peak_strain'] * 1e6:.2f}",
                f"{j['pzt_peak_voltage']:.1f}",
                "yes" if j["pzt_strain_within_limit"] else "**no**",
                "yes" if j["pzt_voltage_within_limit"] else "**no**",
            ]
        )
    w(
        table(
            [
                "case",
                "V̄/V̄_F",
                "outcome",
                "peak β_eq, °",
                "peak twist, °",
                "strain, µε",
                "voltage, V",
                "≤ 200 µε",
                "≤ 200 V",
            ],
            rows,
        )
        + "\n"
    )
    j0 = t4["strain"][0]["json"]
    w(
        f"Per degree of equivalent flap: "
        f"{j0['pzt_peak_strain'] * 1e6 / math.degrees(j0['peak_flap']):.2f} µε "
        f"and {j0['pzt_peak_voltage'] / math.degrees(j0['peak_flap']):.1f} V, so the strain limit "
        f"allows β_eq ≤ {math.degrees(j0['pzt_flap_equivalent_for_strain_limit']):.1f}° but the "
        f"voltage limit only β_eq ≤ "
        f"{math.degrees(j0['pzt_flap_equivalent_for_voltage_limit']):.2f}°. "
        f'Case I is far inside both (the paper: "strains fall within this limit"). Case II '
        f"needs β_eq ≈ 2° and comes close to the 200 V limit; the diverged row is meaningless "
        f"(linear plant). These limits are reported, not enforced.\n"
    )

    # ---------------------------------------------------------------- figures
    w("## 3. Root loci and time histories\n")
    w("![Closed-loop root loci](figures/control_root_locus.png)\n")
    rowsx = []
    for s_label, s in (("full scale", fs), ("ASM (paper)", d["asm_paper"]), ("GSM", gsm)):
        rowsx.append(
            [s_label, f"{s.mach:.4f}", f"{s.vf:.4f}"]
            + [f"{r['max_real_part']:.4f}" for r in s.results.closed_loop]
        )
    w(table(["", "M", "V̄_F", "max Re, V̄_F", "1.025 V̄_F", "1.05 V̄_F"], rowsx) + "\n")
    w(
        "*Left: full scale, open loop (grey) and closed loop (colour = V̄). As in the paper's "
        "closed-loop locus, the unstable flutter branch is reflected into the left half-plane; "
        "at V̄_F itself the reflection of a neutral root stays close to the axis. Right: ASM and "
        "GSM closed-loop loci against the full scale's. The ASM's loci are close to the full "
        "scale's (same M range, different μ), the GSM's (M ≈ 0.12) differ — the paper's point "
        "that only the ASM resembles the full scale. Eigenvalues in ω_α units, so the three are "
        "directly comparable.*\n"
    )
    w("![Case I, full scale](figures/control_case1.png)\n")
    w(
        f"*Case I (α'(0) = 10°/s), full scale, plant A at V̄_F, 1.025 and 1.05 V̄_F: plunge, "
        f"pitch, flap, flap rate, actuator hinge moment (limit 729.3 lbf·in/in) and C_P. The "
        f"peak plunge is {a0[0]['json']['peak_plunge']:.4f}–{a0[2]['json']['peak_plunge']:.4f} "
        f'and rises with V̄, "below 0.05 of a semichord" as in the paper\'s Fig. 6. No limit is '
        f"reached in case I.*\n"
    )
    w("![Case II](figures/control_case2.png)\n")
    w(
        "*Case II (α(0) = 0.9°), 4° limit, at V̄_F, 1.025 and 1.05 V̄_F (the last diverges; "
        "y-axes clipped).*\n"
    )
    w("![Tight limit](figures/control_tight_limit.png)\n")
    w("*Case II with |β| ≤ 4° and |β| ≤ 1.5° at V̄_F and 1.025 V̄_F.*\n")
    w("![ASM, GSM and full scale](figures/control_similarity.png)\n")
    w(
        "*Case I, nondimensional: full scale, the paper's ASM, the truly similar ASM (on top of "
        "the full scale) and the GSM, each at its own V̄_F and 1.05 V̄_F.*\n"
    )
    w("![GSM](figures/control_gsm.png)\n")
    w(
        f"*GSM, case I at its own V̄_F = {gsm.vf:.4f} (M = {gsm.mach:.3f}; paper 2.579 at 0.123), "
        f"1.025 and 1.05 V̄_F, with the full-scale limits and disturbance. Dimensional hinge "
        f"moments are tiny (the unit m b²ω_α² is 6⁴ = 1296× smaller than the full scale's), so "
        f"no limit binds.*\n"
    )
    w("### 3.1 Similarity, quantified\n")
    w(
        "Case I at equal V̄/V̄_F; 'deviation' = max over t̄ ∈ [0, 200] of |x_model − x_full|, "
        "relative to the full scale's peak (nondimensional ξ, α, β, H̄ on the same time grid).\n"
    )
    rows = []
    for r in sim["rows"]:
        j = r["json"]
        rows.append(
            [
                r["label"],
                f"{r['ratio']:g}",
                f"{r['vf']:.4f}",
                f"{r['mach']:.4f}",
                f"{j['peak_plunge']:.5f}",
                f"{math.degrees(j['peak_pitch']):.4f}",
                fmt(j["t2"], ".1f"),
                sci(j["average_power_coefficient"]),
                fmt(r["dev_plunge"], ".2e"),
                fmt(r["dev_pitch"], ".2e"),
                fmt(r["dev_moment"], ".2e"),
            ]
        )
    for ratio in RATIOS:
        j = fs.sim("case-I", ratio).to_json()
        rows.append(
            [
                "full scale",
                f"{ratio:g}",
                f"{vf:.4f}",
                f"{mach:.4f}",
                f"{j['peak_plunge']:.5f}",
                f"{math.degrees(j['peak_pitch']):.4f}",
                fmt(j["t2"], ".1f"),
                sci(j["average_power_coefficient"]),
                "0",
                "0",
                "0",
            ]
        )
    w(
        table(
            [
                "model",
                "V̄/V̄_F",
                "V̄_F",
                "M_F",
                "peak ξ",
                "peak α, °",
                "t̄₂",
                "C̄_P",
                "dev ξ",
                "dev α",
                "dev H̄",
            ],
            rows,
        )
        + "\n"
    )
    sim_rows = {(r["label"], r["ratio"]): r for r in sim["rows"]}
    gsm_pitch = (
        sim_rows[("GSM", 1.0)]["json"]["peak_pitch"] / fs.sim("case-I", 1.0).to_json()["peak_pitch"]
    )
    pa = "ASM (paper: μ = 20.241, ζ = 0.000333, 360 deg/s)"
    w(
        f"The truly similar ASM (b/6, ω_α × 6, **μ and ζ unchanged**, limits scaled: 540°/s and "
        f"729.3/36 lbf·in/in) has the same V̄_F and Mach and reproduces the full scale's "
        f"nondimensional response to ≤ "
        f"{max(r['dev_plunge'] for r in sim['rows'] if r['label'].startswith('similar')):.1e} — "
        f"the numerical similarity solution of the paper's two-pronged approach. The paper's ASM "
        f"changes two nondimensional parameters: μ = 20.241 (the paper lowers μ by the "
        f"ρ₀/ρ = 1.2649 of its flutter altitude; at sea level this is simply a different μ) and "
        f"ζ = 0.000333 (Eq. 26 scales ζ with b, but ζ in Eq. 2 is already a damping *ratio*, "
        f"invariant under the scaling). Separately: μ = 25.6 alone restores V̄_F = "
        f"{d['asm']['ASM, μ = 25.6'].vf:.4f} and cuts the deviation to "
        f"{sim_rows[('ASM, μ = 25.6', 1.0)]['dev_plunge'] * 100:.1f}% at V̄_F; ζ = 0.002 alone "
        f"leaves V̄_F = {d['asm']['ASM, ζ = 0.002'].vf:.4f}. So the paper's ASM is "
        f"{(1 - d['asm_paper'].vf / vf) * 100:.1f}% below the full scale in V̄_F (open loop, see "
        f"`presente2001.md`), and its closed-loop response at equal V̄/V̄_F differs by up to "
        f"{max(sim_rows[(pa, r)]['dev_plunge'] for r in RATIOS) * 100:.0f}% in ξ — similar in "
        f"peaks (as the paper says of its Fig. 11 vs Fig. 6) but not in decay. The GSM's peaks "
        f'are of the same order (the paper: "very similar … same order of magnitude") but its '
        f"pitch peak is {gsm_pitch:.1f}× the full scale's and comes at t̄₁ = "
        f"{sim_rows[('GSM', 1.0)]['json']['t1']:.1f} instead of "
        f"{fs.sim('case-I', 1.0).t1:.1f}.\n"
    )

    # ---------------------------------------------------------------- Kalman
    w("## 4. Full-state against Kalman-estimated feedback (the paper's Fig. 7)\n")
    w(
        "Case I, plant A, measurements {ξ, α, β, ξ', α', β'}, V₂ = I, the steady-state filter "
        "of Eqs. (14–15) run with filterpy (`docs/theory.md` §9.3), x̂(0) = 0 unless "
        "stated. Cell: outcome; peak |α| → amplitude over the last tenth of t̄ = 200; t̄₂; "
        "max Re eig(A − LC).\n"
    )

    def cell(j: dict[str, Any]) -> str:
        obs = j["observer_max_real_part"]
        return (
            f"{j['outcome']}: {math.degrees(j['peak_pitch']):.3g}° → "
            f"{math.degrees(j['final_pitch_amplitude']):.2g}°, t̄₂ {fmt(j['t2'], '.0f')}"
            + ("" if obs is None else f", obs {obs:.4f}")
        )

    rows = [[label] + [cell(j) for j in js] for label, js in kal["I"].items()]
    w(table(["case I", *[f"{r:g} V̄_F = {r * vf:.4f}" for r in RATIOS]], rows) + "\n")
    w(
        f"At the paper's absolute V̄ (plant B, {PAPER_SPEEDS[0] / vf:.3f}–"
        f"{PAPER_SPEEDS[2] / vf:.3f} V̄_F):\n"
    )
    rows = [[label] + [cell(j) for j in js] for label, js in kal["paper_speeds"].items()]
    w(table(["case I", *[f"V̄ = {v}" for v in PAPER_SPEEDS]], rows) + "\n")
    w("Case II (α(0) = 0.9°, saturating), same settings:\n")
    rows = [
        [label] + [cell(j) for j in js]
        for label, js in kal["II"].items()
        if label
        in (
            "full-state feedback",
            "V₁ = 0, V₂ = I (paper), x̂(0) = 0",
            "V₁ = 0, filter designed at V̄_F",
            "V₁ = 10⁻² I",
            "V₁ = 1 on lag states",
        )
    ]
    w(table(["case II", *[f"{r:g} V̄_F" for r in RATIOS]], rows) + "\n")
    w("![Kalman](figures/control_kalman.png)\n")
    w(
        "*Case I, plant A: plunge and pitch with full-state feedback, the paper's filter "
        "(V₁ = 0, x̂(0) = 0), the same filter designed once at V̄_F, V₁ = 10⁻² I and V₁ = 1 on "
        "the lag states (the last two lie on the full-state curve).*\n"
    )
    ch = kal["checks"]
    paperI = kI["V₁ = 0, V₂ = I (paper), x̂(0) = 0"]
    w("Checks of the claims in `docs/theory.md` §9.3 and §9.9 (own runs, plant A):\n")
    w(
        f"- *V₁ = 0 only mirrors the unstable poles*: eig(A − LC) equals {{stable eig(A)}} ∪ "
        f"{{−σ + iω of each unstable σ + iω}} to {ch[1.025]['mirror_mismatch']:.1e} "
        f"(1.025 V̄_F) and {ch[1.05]['mirror_mismatch']:.1e} (1.05 V̄_F). **Confirmed.** The "
        f"estimation error of every stable mode decays at its open-loop rate (slowest "
        f"{ch[1.025]['slowest_stable']:.4f} at 1.025, {ch[1.05]['slowest_stable']:.4f} at 1.05 "
        f"V̄_F), the flutter mode's at its open-loop growth rate σ = "
        f"{ch[1.025]['open_loop_growth']:.4f} and {ch[1.05]['open_loop_growth']:.4f}, against "
        f"{ch[1.025]['controlled']:.4f} / {ch[1.05]['controlled']:.4f} for the "
        f"controlled loop; at V̄_F (σ = 0) not at all (obs ≈ −2·10⁻⁵ from the 10⁻¹⁰ floor; the "
        f"strict V₁ = 0 has no stabilising solution there and aeroscale says so).\n"
    )
    w(
        f"- *Separation*: the 36 eigenvalues of the linear observer-based loop equal "
        f"eig(A − BK) ∪ eig(A − LC) to {ch[1.05]['separation_mismatch']:.1e}. So in case I, "
        f"where no limit is reached, a perfect-model filter cannot make the loop diverge at any "
        f"speed where both sets are stable: the paper's divergence at 1.05 V̄_F needs something "
        f"else.\n"
    )
    w(
        "- *x̂(0) = x(0) gives full-state feedback exactly*: identical rows above. "
        "**Confirmed** — the failure is the uncorrected initial estimation error.\n"
    )
    w(
        f"- *The lag states are observable with DLM loads*: min over eigenvalues of "
        f"σ_min([A − λI; C])/‖A‖ = {ch['pbh_min']:.1e} at V̄_F (observable, weakly); the lag "
        f"blocks D̄_j have singular values "
        f"{', '.join('/'.join(f'{x:.2g}' for x in sv) for sv in ch['lag_rank'])}. With process "
        f"noise the slowest observer pole sits at −γ₁V̄ (−0.025 × V̄ = "
        f"{-0.025 * vf:.4f}, {-0.025 * 1.025 * vf:.4f}, {-0.025 * 1.05 * vf:.4f}: the 'obs' "
        f"column): the slowest lag root caps the filter's speed. **Confirmed.**\n"
    )
    w(
        f"- *Only V₁/V₂ matters*: V₁ = 10⁻⁴, V₂ = 1 against V₁ = 10⁻¹⁰, V₂ = 10⁻⁶ differ by "
        f"{kal['ratio_only']:.1e} (relative, in α). **Confirmed.**\n"
    )
    w(
        "- *A time-varying filter does not help by itself*: with P₀ = 10⁻⁴ I it is worse "
        "(sustained at 1.025 V̄_F); with P₀ = 10² I (large against R_d) it corrects the initial "
        "error at once and equals full-state feedback. **Confirmed.**\n"
    )
    dv = kI["V₁ = 0, filter designed at V̄_F"]
    tv = kI["V₁ = 0, time-varying, P₀ = 10⁻⁴ I"]
    w(
        f"**Reproduction of the paper's Fig. 7** (\"at V̄_F + 5% results diverge, whereas for "
        f'cases with slower speeds above flutter the system oscillates without converging"). '
        f"With the filter as the paper describes it (perfect model at each speed, V₁ = 0, "
        f"V₂ = I, steady state) aeroscale reproduces the non-converging oscillation at V̄_F "
        f"({cell(paperI[0])}): the filter's gain does nothing on the neutral flutter mode, the "
        f"estimate never contains the flutter motion the disturbance excited, and the "
        f"controller never acts on it. Above V̄_F the response decays, more slowly than with "
        f"full state (t̄₂ {fmt(paperI[1]['t2'], '.0f')} and {fmt(paperI[2]['t2'], '.0f')} "
        f"against {fmt(kI['full-state feedback'][1]['t2'], '.0f')} and "
        f"{fmt(kI['full-state feedback'][2]['t2'], '.0f')}), because the mirrored flutter pole "
        f"decays at the open-loop growth rate; by the separation check it cannot diverge. Two "
        f"departures from that filter each reproduce part of the rest, none all of it: "
        f"(a) the filter designed once at V̄_F and used at the higher speeds (its gain keeps the "
        f"neutral-pole degeneracy, L ≈ 0 on the flutter mode, and its model does not flutter, "
        f"so the true plant runs practically open loop): {dv[1]['outcome']} at 1.025 "
        f"({math.degrees(dv[1]['peak_pitch']):.2f}° at t̄ = 200) and {dv[2]['outcome']} at "
        f"1.05 V̄_F ({math.degrees(dv[2]['peak_pitch']):.0f}°) — the paper's divergence, but "
        f"already at 1.025; (b) the time-varying filter started from a small P₀ = 10⁻⁴ I: "
        f"{tv[0]['outcome']} at V̄_F, {tv[1]['outcome']} at 1.025 V̄_F, {tv[2]['outcome']} "
        f"(slowly, t̄₂ {fmt(tv[2]['t2'], '.0f')}) at 1.05 V̄_F — the paper's non-convergence at "
        f"the two lower speeds, but no divergence. What all three share with the paper is the "
        f"mechanism: V₁ = 0 makes the filter trust its (zero) initial estimate of a neutral or "
        f"barely unstable mode. Which variant the paper ran cannot be decided from the text; "
        f"aeroscale's default stays the steady-state filter designed at the simulated speed.\n"
    )
    w(
        "**What recovers suppression**: process noise that makes the filter correct the "
        "stable, lightly damped and neutral modes. V₁ = 10⁻² I, 10⁻² on the structural "
        "velocities (a force-like disturbance) or on the lag states (unmodelled aerodynamics, "
        "the physically sensible choice), or V₁ = 1 on the lag states: t̄₂ returns to that of "
        "full-state feedback to within a few per cent (sometimes shorter: the estimator "
        "changes the transient), with the slowest observer pole at −γ₁V̄. V₁ = 10⁻⁴ I "
        f"converges but {min(slow4):.0f}–{max(slow4):.0f}% more slowly (observer poles "
        f"−0.03…−0.05). In case II the "
        "full-state loop itself diverges at 1.05 V̄_F through saturation (§5), so the observer "
        "cannot be blamed there; at V̄_F, V₁ = 0 again sustains the oscillation and V₁ = 10⁻² "
        "cures it.\n"
    )

    # ---------------------------------------------------------------- saturation
    w("## 5. Saturation — case II and the 1.5° limit\n")
    rows = []
    for row, tp in zip(sr, sat["peak_times"], strict=True):
        j = row["json"]
        rows.append(
            [
                row["limit"],
                f"{row['ratio']:g}",
                j["outcome"],
                f"{j['peak_plunge']:.4f}",
                f"{tp:.1f}",
                f"{math.degrees(j['peak_flap']):.2f}",
                f"{j['peak_hinge_moment'] / LBF_IN_PER_IN:.0f}",
                f"{j['time_at_deflection_limit']:.0f}",
                f"{j['time_at_rate_limit']:.0f}",
                f"{j['time_at_hinge_moment_limit']:.0f}",
                fmt(j["t2"], ".0f"),
            ]
        )
    for ratio, j in zip(RATIOS, sat["unlimited"], strict=True):
        rows.append(
            [
                "no limits",
                f"{ratio:g}",
                j["outcome"],
                f"{j['peak_plunge']:.4f}",
                "",
                f"{math.degrees(j['peak_flap']):.2f}",
                f"{j['peak_hinge_moment'] / LBF_IN_PER_IN:.0f}",
                "",
                "",
                "",
                fmt(j["t2"], ".0f"),
            ]
        )
    w(
        table(
            [
                "limit",
                "V̄/V̄_F",
                "outcome",
                "peak ξ",
                "t̄ of peak ξ",
                "peak β, °",
                "peak H, lbf·in/in",
                "t̄ at β limit",
                "t̄ at rate limit",
                "t̄ at H limit",
                "t̄₂",
            ],
            rows,
        )
        + "\n"
    )
    w(
        "Highest V̄/V̄_F at which case II still decays within t̄ = 200 (bisection to 10⁻³; the "
        "loop is designed at each speed):\n"
    )

    def bnd(x: float, hi: float = 1.2) -> str:
        return f"> {hi:g} (bracket searched)" if math.isinf(x) else f"{x:.3f}"

    rows = [[label, bnd(b)] for label, b in sat["bounds"]]
    rows.append(["case I, 4 deg (paper's limits)", bnd(sat["case1_bound"], 1.3)])
    rows.append(["case I, 1.5 deg", bnd(sat["case1_tight"], 1.3)])
    w(table(["limits", "stabilised up to V̄/V̄_F"], rows) + "\n")
    b4 = dict(sat["bounds"])
    w(
        f"**Plunge amplitude.** The paper sees 10% (4°) against 15% (1.5°) of the semichord at "
        f"flutter. aeroscale gives {sr[0]['json']['peak_plunge'] * 100:.1f}% and "
        f"{sr[3]['json']['peak_plunge'] * 100:.1f}%: the 10% is matched within "
        f"{abs(sr[0]['json']['peak_plunge'] / 0.10 - 1) * 100:.0f}%, the 15% is not. The plunge "
        f"peak occurs at t̄ ≈ {sat['peak_times'][0]:.0f}, within the first oscillation of the "
        f"free response to α(0) = 0.9°, and is practically the same with no limits at all "
        f"({sat['unlimited'][0]['peak_plunge'] * 100:.1f}%), so no limit model can make it 50% "
        f"larger at V̄_F. A larger plunge with the tighter limit requires the response to *grow* "
        f"before the control catches it, which in aeroscale happens only above V̄_F (and then "
        f"into divergence). Unexplained; the paper's Figs. 13–14 are not available to us in "
        f"numbers.\n"
    )
    w(
        f"**Failure at higher speeds.** Reproduced: with the paper's limits case II is "
        f"stabilised up to {fmt(b4['4 deg, 90 deg/s, 729.3 lbf·in/in (paper)'], '.3f')} V̄_F "
        f"(4°) and {fmt(b4['1.5 deg, 90 deg/s, 729.3 lbf·in/in (paper)'], '.3f')} V̄_F (1.5°) "
        f"— the tighter limit expands the flutter boundary by a smaller amount, as the paper "
        f"says — and diverges at 1.05 V̄_F with both. The culprit is the **rate** limit "
        f"(90°/s ≡ β'_max = {hs['rate_fs']:.5f}): without it the 4° loop is stable to "
        f"{fmt(b4['4 deg, no rate limit, 729.3'], '.3f')} V̄_F; removing the hinge-moment "
        f"limit changes it little ({fmt(b4['4 deg, 90 deg/s, no moment limit'], '.3f')}). The "
        f"deflection limit of 4° is never reached (peak β ≈ 2–3°); 1.5° is reached and, with no "
        f"other limit, still allows {fmt(b4['1.5 deg only'], '.3f')} V̄_F. Case I (11× smaller "
        f"disturbance) stays stable with "
        f"either limit up to the top of the searched bracket, 1.3 V̄_F. At the paper's absolute "
        f"V̄ (≥ 1.058 V̄_F on "
        f"our plant) case II diverges with either limit — a consequence of our lower V̄_F, not a "
        f"different saturation behaviour.\n"
    )
    w("### 5.1 The deflection stop model (changed)\n")
    w(
        "The flap's deflection stop now **locks** the flap (docs/theory.md §9.5): when a step "
        "would carry β past β_max, the flap lands on the stop, an inelastic impact brings β' to "
        "0, and it then moves with the constrained dynamics (β = β_max, β' = 0, the stop "
        "carrying the loads) until the actuator and the air loads pull it off. Before, every "
        "step on the stop solved for the hinge moment that brings β exactly to β_max at the next "
        "sample — an inversion of the sampled plant through its sampling zero near −1, which "
        "amplified rounding ~1.5× per step (docs/similarity.md §6) and let the flap chatter on "
        "the stop with a nonzero rate. Only the cases whose deflection limit is reached change: "
        "of the shipped cases (`aeroscale run --json` on every `cases/presente2001/*.toml`, "
        "before and after; every other simulation output is bit-identical) that is "
        "`full_scale_tight_limit.toml`, whose case II changes as follows (one-time measurement "
        "of the two models; the old one is no longer in the code):\n"
    )
    stop_rows = [
        (
            "`peak_plunge`",
            "0.086924 → 0.086865 (−0.07%)",
            "0.0967 (−9e-9)",
            "11.422 → 11.101 (−2.8%)",
        ),
        (
            "`peak_pitch`",
            "0.015708 (=)",
            "0.015708 (=)",
            "5.1719 → 5.0270 (−2.8%)",
        ),
        (
            "`peak_flap`, `peak_flap_rate_nondim`, `peak_hinge_moment_nondim`",
            "at the limits (=)",
            "at the limits (=)",
            "at the limits (=)",
        ),
        (
            "`peak_stop_moment`, N·m/m",
            "4274 → 1856 (−57%)",
            "9451 → 9838 (+4.1%)",
            "12303 → 10501 (−15%)",
        ),
        (
            "`peak_aerodynamic_hinge_moment`, N·m/m",
            "34.564 → 34.509 (−0.16%)",
            "38.943 → 38.952 (+0.02%)",
            "2170.5 → 2109.7 (−2.8%)",
        ),
        (
            "`peak_power`, W/m",
            "4089.4 (=)",
            "4561.5 → 4562.9 (+0.03%)",
            "5095.8 (=)",
        ),
        (
            "`average_power_nondim`",
            "3.5558e-6 → 3.4459e-6 (−3.1%)",
            "7.7826e-6 → 7.3758e-6 (−5.2%)",
            "— (diverged)",
        ),
        (
            "`average_aerodynamic_power_coefficient`",
            "2.5394e-7 → 2.4458e-7 (−3.7%)",
            "4.4708e-7 → 4.0952e-7 (−8.4%)",
            "—",
        ),
        (
            "`t2`",
            "157.64 (=)",
            "158.76 → 158.40 (−0.23%)",
            "—",
        ),
        (
            "`final_pitch_amplitude`",
            "0.0011499 → 0.0011485 (−0.12%)",
            "7.9087e-4 → 7.3539e-4 (−7.0%)",
            "5.1719 → 5.0270 (−2.8%)",
        ),
        (
            "`time_saturated`",
            "12.76 → 13.08",
            "111.00 → 109.48",
            "195.96 → 196.16",
        ),
        (
            "`time_at_hinge_moment_limit`",
            "6.64 (=)",
            "81.60 → 79.88",
            "190.32 → 190.20",
        ),
        (
            "`time_at_deflection_limit`",
            "5.24 → 7.96",
            "32.36 → 40.32",
            "57.84 → 75.44",
        ),
        (
            "`time_at_rate_limit`",
            "4.52 (=)",
            "61.36 → 60.28",
            "100.04 → 100.08",
        ),
        (
            "`outcome`",
            "decayed (=)",
            "decayed (=)",
            "diverged (=)",
        ),
    ]
    w(table(["output", "V̄_F", "1.025 V̄_F", "1.05 V̄_F"], [list(r) for r in stop_rows]) + "\n")
    w(
        "The peaks the limits set are unchanged; the flap now *rests* on its stop (longer "
        "t̄ at the deflection limit, which now counts every locked step, where the old stop "
        "alternated between the hinge-moment and deflection codes) and does no work there "
        "(P = H β' = 0), so the average power falls by 3–5% and the aerodynamic power by 4–8%; "
        "the diverging 1.05 V̄_F response grows 3% less in 200 t̄. The stabilised boundaries "
        "(table above) move little: with the paper's 1.5° limits 1.026 (old stop) → "
        f"{fmt(b4['1.5 deg, 90 deg/s, 729.3 lbf·in/in (paper)'], '.3f')} V̄_F, without the "
        f"rate limit 1.037 → {fmt(b4['1.5 deg, no rate limit, 729.3'], '.3f')}, without the "
        f"moment limit 1.027 → {fmt(b4['1.5 deg, 90 deg/s, no moment limit'], '.3f')}, 1.5° "
        f"only 1.045 → {fmt(b4['1.5 deg only'], '.3f')}. Against the paper: its qualitative "
        "finding (the 1.5° limit expands the flutter boundary less than 4°) holds as before, "
        "and the plunge peak at V̄_F (8.69% → 8.69% of the semichord) is no closer to its "
        "15%: the change is neither closer to nor further from the paper where it can be "
        "compared (its Figs. 13–14 give no power or times in numbers).\n"
    )

    # ---------------------------------------------------------------- hinge scaling
    w("## 6. Hinge moment, rate and power scaling (Eqs. 16, 25)\n")
    w(
        "Eq. (16): H = H̄ · m b² ω_α², with m = μπρb². For a 1:l model (l = 6) with ω_α × l "
        "(Eq. 25), equal μ and ρ: m b² ω_α² scales as μ b⁴ ω_α² ∝ 1/l², power per span "
        "m b² ω_α³ ∝ 1/l, time ∝ 1/l, rates ∝ l.\n"
    )
    w(
        f"- Full-scale limit: 50 000 lbf·in over a 68.5 in flap = {hs['flap_span_moment']:.2f} "
        f"lbf·in/in (paper: 729.3, a 0.09% rounding difference; the cases use 729.3).\n"
        f"- ASM limit by 1:l²: 729.3/36 = **{hs['l2']:.2f} lbf·in/in** = the paper's 20.26. "
        f"This assumes equal μ. With the paper's ASM μ = 20.241 the unit m b² ω_α² is "
        f"{hs['moment_unit_ratio']:.2f}× smaller than the full scale's (not 36×), so 20.26 "
        f"lbf·in/in is H̄_max = {hs['hbar_asm']:.4e} against the full scale's "
        f"{hs['hbar_fs']:.4e} ({hs['hbar_asm'] / hs['hbar_fs']:.3f}×); the similar value would "
        f"be 729.3 × (20.241/25.6)/36 = {hs['l2_mu']:.2f} lbf·in/in.\n"
        f"- Rate: β'_max = β̇_max/ω_α is invariant, so the scaled rate is 90 × 6 = "
        f"**{hs['rate_similar']:.0f}°/s**. The paper (and `cases/presente2001/asm_control.toml`, "
        f"as an explicit departure from its `[scaling]`, which the ledger flags: "
        f"docs/scaling.md §5) uses 360°/s = ×4: β'_max = {hs['rate_asm']:.5f} "
        f"against {hs['rate_fs']:.5f}. Not binding in case I (peak flap rate "
        f"{math.degrees(hs['rows'][2]['asm']['peak_flap_rate']):.1f}°/s in the ASM at 1.05 "
        f"V̄_F), so it does not affect the comparison; it would in case II.\n"
        f"- Disturbance: 10°/s × 6 = 60°/s, α'(0) = {hs['alpha_dot_asm']:.8f} = the full "
        f"scale's {hs['alpha_dot']:.8f}. Correct.\n"
        f"- Case II gust equivalence: V_F tan 0.9° = {hs['gust_paper']:.2f} ft/s at the paper's "
        f'783.2 ft/s (paper: "approximately 12.5"), {hs["gust_ours"]:.2f} ft/s at our '
        f"V_F.\n"
    )
    rows = []
    for x in hs["rows"]:
        f, a, s = x["fs"], x["asm"], x["similar"]
        rows.append(
            [
                f"{x['ratio']:g}",
                f"{f['peak_hinge_moment'] / LBF_IN_PER_IN:.2f}",
                f"{f['peak_hinge_moment'] / LBF_IN_PER_IN / 36:.3f}",
                f"{s['peak_hinge_moment'] / LBF_IN_PER_IN:.3f}",
                f"{a['peak_hinge_moment'] / LBF_IN_PER_IN:.3f}",
                f"{f['average_power']:.4g}",
                f"{f['average_power'] / 6:.4g}",
                f"{s['average_power']:.4g}",
                f"{a['average_power']:.4g}",
            ]
        )
    w(
        table(
            [
                "V̄/V̄_F",
                "FS peak H, lbf·in/in",
                "FS ÷ 36",
                "similar ASM",
                "paper's ASM",
                "FS P_av, W/m",
                "FS ÷ 6",
                "similar ASM",
                "paper's ASM",
            ],
            rows,
        )
        + "\n"
    )
    w(
        "The similar ASM's hinge moment and power are exactly the full scale's ÷ 36 and ÷ 6: "
        "the scaling laws of Eqs. (16) and (25) hold for the simulation (a similarity "
        "solution), including saturation when the limits are scaled the same way. The paper's "
        "ASM departs from them by its μ (unit factor 0.79) and by its different closed-loop "
        "response (§3.1). Peak hinge moments stay far below the limits in case I in all "
        "models.\n"
    )

    w("## 7. Differences not resolved\n")
    need_lo, need_hi = pzt_factor_range(r4)
    w(
        f"- t̄₂ at V̄_F (ours {a0[0]['json']['t2']:.0f} on A, {cI[0]['t2']:.0f} on C, against "
        f"26.65): set by the damping of the reflected neutral flutter pole; the paper's "
        f"flutter-speed row behaves as if that pole were damped like ours at 5–10% above V̄_F.\n"
        f"- The last {(1 - max(aero_ratio)) * 100:.0f}–{(1 - min(aero_ratio_d)) * 100:.0f}% "
        f"between the aerodynamic hinge power and the paper's C̄_P (§1.3).\n"
        f"- The magnitude of Table 4 (a factor {need_lo:.0f}–{need_hi:.0f} on Eq. 21; several "
        f"candidate misreadings, none identifiable).\n"
        f"- The 15% plunge with the 1.5° limit at flutter (ours "
        f"{sr[3]['json']['peak_plunge'] * 100:.1f}%).\n"
        f"- The divergence of the Kalman loop in case I at 1.05 V̄_F together with mere "
        f"non-convergence at 1.025 V̄_F: a perfect-model filter cannot diverge; a filter "
        f"designed at V̄_F diverges at both speeds.\n"
    )
    return "\n".join(L)


# ---------------------------------------------------------------------------------------------


def main() -> int:
    t0 = time.perf_counter()
    FIGURES.mkdir(parents=True, exist_ok=True)
    fs = setup(load("full_scale_control"))
    tl = setup(load("full_scale_tight_limit"))
    pz = setup(load("pzt_control"))
    gsm = setup(load("gsm_control"))
    asm = asm_variants()
    asm_paper = next(iter(asm.values()))
    m702 = fs.system.model(PAPER_MACH)
    _, fp = flutter_at(fs.system, PAPER_MACH, np.linspace(0.1, 5.0, 200), "p", 1e-6)
    assert fp is not None
    vf702 = fp.speed
    print(f"set-up {time.perf_counter() - t0:.1f} s", file=sys.stderr)

    t3 = table3(fs, m702, vf702)
    t4 = table4(fs, pz, m702, vf702, t3)
    print(f"tables {time.perf_counter() - t0:.1f} s", file=sys.stderr)
    kal = kalman_study(fs)
    print(f"kalman {time.perf_counter() - t0:.1f} s", file=sys.stderr)
    sat = saturation(fs, tl)
    print(f"saturation {time.perf_counter() - t0:.1f} s", file=sys.stderr)
    simil = similarity(fs, asm, gsm)
    hs = hinge_scaling(fs, asm)

    fig_root_loci(fs, asm_paper, gsm, FIGURES / "control_root_locus.png")
    lim = {"beta": 4.0, "rate": 90.0, "moment": 729.3}
    fig_case(
        [(f"V̄ = {r:g} V̄_F = {r * fs.vf:.4f}", fs.sim("case-I", r)) for r in RATIOS],
        "Case I (α'(0) = 10°/s), full scale, full-state feedback",
        FIGURES / "control_case1.png",
        lim,
    )
    fig_case(
        [(f"V̄ = {r:g} V̄_F", fs.sim("case-II", r)) for r in RATIOS],
        "Case II (α(0) = 0.9°), full scale, 4° limit",
        FIGURES / "control_case2.png",
        lim,
        ylims={0: (-0.3, 0.3), 1: (-3, 3), 5: (-6e-4, 6e-4)},
    )
    fig_case(
        [
            ("4°, V̄_F", fs.sim("case-II", 1.0)),
            ("1.5°, V̄_F", tl.sim("case-II", 1.0)),
            ("4°, 1.025 V̄_F", fs.sim("case-II", 1.025)),
            ("1.5°, 1.025 V̄_F", tl.sim("case-II", 1.025)),
        ],
        "Case II: flap deflection limit 4° against 1.5°",
        FIGURES / "control_tight_limit.png",
        {"beta": 1.5, "rate": 90.0, "moment": 729.3},
    )
    fig_case(
        [(f"GSM, V̄ = {r:g} V̄_F = {r * gsm.vf:.4f}", gsm.sim("case-I", r)) for r in RATIOS]
        + [("full scale, V̄_F", fs.sim("case-I", 1.0))],
        f"GSM (b = 5.83 in, ω_α = 110 rad/s, M ≈ {gsm.mach:.3f}), case I",
        FIGURES / "control_gsm.png",
        nondim=True,
    )
    fig_similarity(fs, asm, gsm, FIGURES / "control_similarity.png")
    fig_kalman(fs, kal.pop("responses"), FIGURES / "control_kalman.png")
    fig_power(fs, t3, t4, FIGURES / "control_power.png")
    runtime = time.perf_counter() - t0
    data = {
        "fs": fs,
        "vf702": vf702,
        "t3": t3,
        "t4": t4,
        "kalman": kal,
        "sat": sat,
        "similarity": simil,
        "hinge": hs,
        "gsm": gsm,
        "asm": asm,
        "asm_paper": asm_paper,
        "runtime": runtime,
    }
    DOC.write_text(render(data), encoding="utf-8")
    print(f"wrote {DOC.relative_to(ROOT)} in {runtime:.0f} s", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
