"""Closed loop: Table 3 (flap power, t1, t2, units) and Table 4 (PZT, Eq. 21 by hand)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from aeroscale.validation.adapter import AeroelasticModel, PztActuator, SimulationResult
from aeroscale.validation.control_setup import (
    CASE_I,
    CASE_II,
    FLAP_SPAN_IN,
    FOOT,
    HP,
    INCH,
    LBF,
    PAPER_SPEEDS,
    PSI,
    RATIOS,
    SEMISPAN_FT,
    TABLE3,
    TABLE4,
    Setup,
    aero_hinge,
    cp_factor,
    first_peak_below,
    hp_per_ft,
    simulate,
    window_average,
)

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
    rows: dict[str, Any] = {}
    for key, model, vf in (("B", fs.model, fs.vf), ("D", m702, vf702)):
        rows[key] = []
        for i, v in enumerate(PAPER_SPEEDS):
            r = simulate(pz, v, model=model, vf=vf, actuator=pzt)
            flap = t3["rows"][key][i]["power"]
            rows[key].append({"json": r.to_json(), "flap": flap, "speed": v})
    ratio_rows = []
    for i, v in enumerate(PAPER_SPEEDS):
        paper_ratio = TABLE4[i][3] / TABLE3[i][4]
        entry: dict[str, Any] = {"speed": v, "paper": paper_ratio}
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
