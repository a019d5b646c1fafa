"""The closed-loop page's numbers, sections 0-2 (summary, Table 3, Table 4): derived from
the studies for ``templates/presente2001-control.md.j2``."""

from __future__ import annotations

import math
from typing import Any

from aeroscale.validation.control_format import pzt_factor_range
from aeroscale.validation.control_setup import (
    COMMAND,
    FOOT,
    LBF_IN_PER_IN,
    PAPER_SPEEDS,
    RATIOS,
    SEMISPAN_FT,
    TABLE3,
    TABLE4,
    Setup,
    fmt,
    hp_per_ft,
    sci,
    table,
)
from aeroscale.validation.control_studies import ControlStudies


def power_context(studies: ControlStudies) -> dict[str, Any]:
    """The template's names for the summary and Tables 3-4 (and what the later sections use)."""
    full: Setup = studies.full
    vf, mach = (full.vf, full.mach)
    vf702 = studies.vf702
    table3 = studies.table3
    table4 = studies.table4
    kalman = studies.kalman
    saturation = studies.saturation
    similarity = studies.similarity
    hinge = studies.hinge
    gsm: Setup = studies.gsm
    pzt_rows = table4["ratios"]

    def unit_ratio(key: str) -> float:
        return float(table3["readings"][0][key] / table3["readings"][0]["paper"])

    inv_aero = [1 / x["B"]["vs_aero"] for x in pzt_rows]
    need_ratio_lo = min(min(x["B"]["needed_vs_ratio"], x["D"]["needed_vs_ratio"]) for x in pzt_rows)
    need_pzt_hi = max(
        max(x["B"]["needed_vs_paper_pzt"], x["D"]["needed_vs_paper_pzt"]) for x in pzt_rows
    )
    paper_kalman = studies.kalman["I"]["V₁ = 0, V₂ = I (paper), x̂(0) = 0"][0]
    asm_dev = max(
        r["dev_plunge"] for r in studies.similarity["rows"] if r["label"].startswith("ASM (paper")
    )
    case_speeds_text = ", ".join(format(r * vf, ".4f") for r in RATIOS)
    table3_a = table3["rows"]["A"]
    table3_b = table3["rows"]["B"]
    aero_ratio = [table3_b[i]["power"]["aero"] / TABLE3[i][4] for i in range(3)]
    aero_ratio_d = [table3["rows"]["D"][i]["power"]["aero"] / TABLE3[i][4] for i in range(3)]
    t2_dev = [(table3["rows"]["D"][i]["json"]["t2"] / TABLE3[i][3] - 1) * 100 for i in range(3)]
    spring_share = [
        table3_b[i]["power"]["spring"] / table3_b[i]["power"]["actuator"] for i in range(3)
    ]
    rest_share = [
        table3_b[i]["power"]["nonspring"] / table3_b[i]["power"]["actuator"] for i in range(3)
    ]
    early_dip = table3["rows"]["D"][2]["t2_first_peak"] or float("nan")
    pav_second_worst_pct = (
        sorted(abs(r["hp/ft"] / r["paper"] - 1) for r in table3["readings"])[-2] * 100
    )
    actuator_vs_paper_min = min(table3_b[i]["power"]["actuator"] / TABLE3[i][4] for i in range(3))
    actuator_vs_paper_max = max(table3_b[i]["power"]["actuator"] / TABLE3[i][4] for i in range(3))
    pzt_rows = table4["ratios"]
    pzt_fraction_of_actuator = 1 / pzt_rows[0]["B"]["vs_actuator"]
    kalman_case1 = kalman["I"]
    slow4 = [
        (kalman_case1["V₁ = 10⁻⁴ I"][i]["t2"] / kalman_case1["full-state feedback"][i]["t2"] - 1)
        * 100
        for i in range(3)
    ]
    saturation_rows = saturation["rows"]
    similar_asm_deviation = max(
        r["dev_plunge"] for r in similarity["rows"] if r["label"].startswith("similar")
    )
    rows = []
    for r in table3["readings"]:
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
    units_table = table(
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
        for row in table3["rows"][key]:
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
    table3_table = table(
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
    cI = [row["json"] for row in table3["rows"]["C"]]
    dI = [row["json"] for row in table3["rows"]["D"]]
    c_t1 = ", ".join(format(j["t1"], ".2f") for j in cI)
    c_t1d = ", ".join(
        (format((j["t1"] / TABLE3[i][2] - 1) * 100, "+.1f") + "%" for i, j in enumerate(cI))
    )
    d_t2d = ", ".join(
        (
            format((j["t2"] / TABLE3[i][3] - 1) * 100, "+.0f") + "%" if j["t2"] else "—"
            for i, j in enumerate(dI)
        )
    )
    plant_d_t2_text = ", ".join(fmt(j["t2"], ".1f") for j in dI)
    rows = []
    for key in ("B", "D"):
        for i, row in enumerate(table3["rows"][key]):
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
    power_table = table(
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
    pzt_hand_check = table4["hand"]
    rows = []
    for i, (v, t1, t2, cp, pav) in enumerate(TABLE4):
        x = pzt_rows[i]
        rows.append(
            [f"{v}", f"{t1:.3f}", f"{t2:.2f}", sci(cp, 4), sci(pav, 5), f"{x['paper']:.2f}"]
            + [
                item
                for key in ("B", "D")
                for item in (
                    sci(x[key]["pzt"]),
                    sci(hp_per_ft(table4["rows"][key][i]["json"]["average_power"])),
                    f"1/{1 / x[key]['vs_actuator']:.0f}",
                    f"{x[key]['vs_aero']:.3f}",
                )
            ]
        )
    table4_table = table(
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
    rows = []
    for x in pzt_rows:
        rows.append(
            [
                f"{x['speed']}",
                f"{x['B']['needed_vs_paper_pzt']:.1f}",
                f"{x['D']['needed_vs_paper_pzt']:.1f}",
                f"{x['B']['needed_vs_ratio']:.1f}",
                f"{x['D']['needed_vs_ratio']:.1f}",
            ]
        )
    pzt_factor_table = table(
        [
            "V̄",
            "paper ÷ ours, B",
            "paper ÷ ours, D",
            "via PZT/aero ratio, B",
            "via PZT/aero ratio, D",
        ],
        rows,
    )
    rows = [[k, f"{v:.3g}"] for k, v in pzt_hand_check["candidates"].items()]
    candidates_table = table(["reading", "factor on Eq. (21)"], rows)
    need_lo, need_hi = pzt_factor_range(pzt_rows)
    pzt_power_d_text = ", ".join(sci(x["D"]["pzt"]) for x in pzt_rows)
    pzt_power_d_ratio_2 = pzt_rows[1]["D"]["pzt"] / pzt_rows[0]["D"]["pzt"]
    pzt_power_d_ratio_3 = pzt_rows[2]["D"]["pzt"] / pzt_rows[0]["D"]["pzt"]
    pzt_aero_factor_min = 25 * min(min(x["B"]["vs_aero"], x["D"]["vs_aero"]) for x in pzt_rows)
    pzt_aero_factor_max = 25 * max(max(x["B"]["vs_aero"], x["D"]["vs_aero"]) for x in pzt_rows)
    pzt_actuator_factor_25 = 1 / (pzt_rows[0]["B"]["vs_actuator"] * 25)
    rows = []
    for x in table4["strain"]:
        j = x["json"]
        rows.append(
            [
                x["case"],
                f"{x['ratio']:g}",
                j["outcome"],
                f"{math.degrees(j['peak_flap']):.3f}",
                f"{math.degrees(j['pzt_peak_twist']):.3f}",
                f"{j['pzt_peak_strain'] * 1000000.0:.2f}",
                f"{j['pzt_peak_voltage']:.1f}",
                "yes" if j["pzt_strain_within_limit"] else "**no**",
                "yes" if j["pzt_voltage_within_limit"] else "**no**",
            ]
        )
    strain_table = table(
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
    j0 = table4["strain"][0]["json"]
    return {
        "COMMAND": COMMAND,
        "FOOT": FOOT,
        "LBF_IN_PER_IN": LBF_IN_PER_IN,
        "PAPER_SPEEDS": PAPER_SPEEDS,
        "SEMISPAN_FT": SEMISPAN_FT,
        "aero_ratio": aero_ratio,
        "aero_ratio_d": aero_ratio_d,
        "asm_dev": asm_dev,
        "cI": cI,
        "c_t1": c_t1,
        "c_t1d": c_t1d,
        "d_t2d": d_t2d,
        "dv": dv,
        "early_dip": early_dip,
        "fmt": fmt,
        "full": full,
        "gsm": gsm,
        "hinge": hinge,
        "inv_aero": inv_aero,
        "j": j,
        "j0": j0,
        "kalman": kalman,
        "kalman_case1": kalman_case1,
        "mach": mach,
        "math": math,
        "need_hi": need_hi,
        "need_lo": need_lo,
        "need_pzt_hi": need_pzt_hi,
        "need_ratio_lo": need_ratio_lo,
        "paper_kalman": paper_kalman,
        "pzt_hand_check": pzt_hand_check,
        "pzt_rows": pzt_rows,
        "r": r,
        "rest_share": rest_share,
        "row": row,
        "rows": rows,
        "saturation": saturation,
        "saturation_rows": saturation_rows,
        "similarity": similarity,
        "slow4": slow4,
        "spring_share": spring_share,
        "studies": studies,
        "t2_dev": t2_dev,
        "table": table,
        "table3": table3,
        "table3_a": table3_a,
        "table3_b": table3_b,
        "table4": table4,
        "power_table": power_table,
        "table4_table": table4_table,
        "pzt_factor_table": pzt_factor_table,
        "candidates_table": candidates_table,
        "strain_table": strain_table,
        "units_table": units_table,
        "table3_table": table3_table,
        "unit_ratio": unit_ratio,
        "v": v,
        "case_speeds_text": case_speeds_text,
        "pav_second_worst_pct": pav_second_worst_pct,
        "actuator_vs_paper_min": actuator_vs_paper_min,
        "actuator_vs_paper_max": actuator_vs_paper_max,
        "pzt_fraction_of_actuator": pzt_fraction_of_actuator,
        "similar_asm_deviation": similar_asm_deviation,
        "plant_d_t2_text": plant_d_t2_text,
        "pzt_power_d_text": pzt_power_d_text,
        "pzt_power_d_ratio_2": pzt_power_d_ratio_2,
        "pzt_power_d_ratio_3": pzt_power_d_ratio_3,
        "pzt_aero_factor_min": pzt_aero_factor_min,
        "pzt_aero_factor_max": pzt_aero_factor_max,
        "pzt_actuator_factor_25": pzt_actuator_factor_25,
        "vf": vf,
        "vf702": vf702,
        "x": x,
    }
