"""The page ``docs/validation/presente2001.md``: the open-loop studies, their figures, the page.

:func:`studies` runs every open-loop study and returns an :class:`OpenLoopStudies`;
:func:`page_context` derives the numbers the text quotes (and records each statement of the
text that the numbers stop supporting, shown at the end of the page); :func:`page` renders
``templates/presente2001.md.j2``. The comparisons are asserted by ``tests/validation``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from aeroscale.validation.adapter import st
from aeroscale.validation.open_loop_damping import asm_study, damping_study
from aeroscale.validation.open_loop_format import fixed, percent, shape
from aeroscale.validation.open_loop_readings import (
    one_parameter_fits,
    plunge_study,
    readings,
    rfa_study,
    sensitivities,
)
from aeroscale.validation.open_loop_setup import (
    BASE,
    CASE,
    COMMAND,
    LABEL,
    PAPER,
    flutter,
    pct,
    slope,
)
from aeroscale.validation.open_loop_tables import (
    in_vacuo,
    kmethod_2dof,
    loci,
    mach_sweep,
    paper_point_growth,
    table2,
)
from aeroscale.validation.templates import render

TEMPLATE = "presente2001.md.j2"


@dataclass
class OpenLoopStudies:
    """Every open-loop study's result (each a mapping or array, as its study returns it)."""

    #: Table 2: (model, "paper") and (model, "matched" | "fixed", method) -> row.
    table2: dict[Any, Any]
    #: V̄_F, ω_F/ω_α and V̄_D against Mach, base section and ASM.
    sweep: dict[str, np.ndarray]
    #: Root loci at the full scale's matched Mach.
    loci: dict[str, Any]
    #: Full-scale flutter at its matched Mach, p and p-k.
    full_flutter_p: st.FlutterPoint | None
    full_flutter_pk: st.FlutterPoint | None
    #: The 2-dof k-method check against p-k and Theodorsen.
    kmethod: dict[str, float]
    #: Growth rate at the paper's flutter points.
    growth: dict[str, float]
    sensitivities: list[dict[str, Any]]
    readings: list[dict[str, Any]]
    fits: list[dict[str, Any]]
    plunge: dict[str, Any]
    rfa: list[dict[str, Any]]
    asm: dict[str, Any]
    damping: dict[str, Any]
    #: In-vacuo natural frequencies of the base section.
    in_vacuo: np.ndarray


def studies() -> OpenLoopStudies:
    """Run every open-loop study (about a minute alone on 2 cores)."""
    table = table2()
    matched_mach = table["full", "matched", "p"]["mach"]
    return OpenLoopStudies(
        table2=table,
        sweep=mach_sweep(),
        loci=loci(matched_mach),
        full_flutter_p=flutter(BASE, matched_mach, "p"),
        full_flutter_pk=flutter(BASE, matched_mach, "pk"),
        kmethod=kmethod_2dof(),
        growth=paper_point_growth(),
        sensitivities=sensitivities(),
        readings=readings(),
        fits=one_parameter_fits(),
        plunge=plunge_study(),
        rfa=rfa_study(),
        asm=asm_study(),
        damping=damping_study(),
        in_vacuo=in_vacuo(BASE),
    )


def figures(studies: OpenLoopStudies) -> None:
    """Write the page's figures into ``docs/validation/figures``."""
    from aeroscale.validation.open_loop_figures import figure_locus, figure_mach, figure_readings

    figure_mach(studies.sweep, studies.table2, studies.plunge)
    figure_locus(studies.loci, studies.full_flutter_p)
    figure_readings(studies.fits, studies.readings)


def page_context(studies: OpenLoopStudies) -> dict[str, Any]:
    """The names the template uses: the studies and the numbers the text derives from them."""
    CHECKS: list[str] = []

    def check(condition: bool, statement: str) -> None:
        """A statement the page makes in words; listed on the page if the numbers stop
        supporting it (the tests assert the same comparisons)."""
        if not condition:
            CHECKS.append(statement)

    table2, sweep, damping, asm, plunge = (
        studies.table2,
        studies.sweep,
        studies.damping,
        studies.asm,
        studies.plunge,
    )
    full_matched_p, full_matched_pk = (
        table2["full", "matched", "p"],
        table2["full", "matched", "pk"],
    )
    full_fixed_p, full_fixed_pk = (table2["full", "fixed", "p"], table2["full", "fixed", "pk"])
    gsm_matched_p, gsm_matched_pk = (table2["gsm", "matched", "p"], table2["gsm", "matched", "pk"])
    gsm_fixed_p, gsm_fixed_pk = (table2["gsm", "fixed", "p"], table2["gsm", "fixed", "pk"])
    asm_matched_p = table2["asm", "matched", "p"]
    paper_full, paper_gsm, paper_asm = (
        table2["full", "paper"],
        table2["gsm", "paper"],
        table2["asm", "paper"],
    )
    reading_full_p, reading_full_pk = (
        plunge["rows"]["full", "p", None],
        plunge["rows"]["full", "pk", None],
    )
    reading_gsm_p, reading_gsm_pk = (
        plunge["rows"]["gsm", "p", None],
        plunge["rows"]["gsm", "pk", None],
    )
    reading_asm_mu25, reading_asm = (
        plunge["rows"]["asm", "p", 25.6],
        plunge["rows"]["asm", "p", None],
    )
    kmethod = studies.kmethod
    readings = studies.readings
    base_reading = readings[0]
    noflap = next(x for x in readings if x["name"].startswith("no flap"))
    coarse = next(x for x in readings if x["name"].startswith("dlm without"))
    rfa = studies.rfa
    rfa_gsm = [x["gsm_bt"][0] for x in rfa if "gsm_bt" in x]
    p_vs_pk_gsm = pct(gsm_fixed_p["vf"], gsm_fixed_pk["vf"])
    p_vs_pk_full = pct(full_fixed_p["vf"], full_fixed_pk["vf"])
    dlm_mach0_p, dlm_mach0_pk = (float(sweep["base_p_v"][0]), float(sweep["base_pk_v"][0]))
    theodorsen_pk = kmethod["three_pk_v"]
    growth = studies.growth
    fits = {x["name"]: x for x in studies.fits}
    ratio_paper = PAPER["full"]["vf"] / PAPER["gsm"]["vf"]
    ratio_p, ratio_pk = (
        full_fixed_p["vf"] / gsm_fixed_p["vf"],
        full_fixed_pk["vf"] / gsm_fixed_pk["vf"],
    )
    gsm_over_full = PAPER["gsm"]["vf"] / PAPER["full"]["vf"]
    in_vacuo_modes = studies.in_vacuo
    full_flutter_pk = studies.full_flutter_pk
    assert full_flutter_pk is not None
    branch = ["plunge", "pitch", "flap"][full_flutter_pk.mode]
    flap_ratio = abs(full_matched_p["mode"][2]) / abs(full_matched_p["mode"][1])
    flap_sens = max(
        abs(x[k])
        for x in studies.sensitivities
        if x["name"] in ("c_β", "x_β", "r_β²", "ω_β/ω_α")
        for k in ("gsm", "full")
    )
    plateau = plunge["plateau"]
    plateau_low = plateau[plateau[:, 0] <= 0.0625 + 1e-09]
    # V̄_F of the GSM and the full scale on the plateau (columns 1 and 3)
    plateau_low_gsm, plateau_low_full = plateau_low[:, 1], plateau_low[:, 3]
    hz_reading_660 = {m: 2 * np.pi * PAPER[m]["wf"] / 660.0 for m in PAPER}
    damping_rad_reading = next(x for x in readings if "rad/s]" in x["name"])

    def close(x: dict[str, Any], tol: float = 1.0) -> bool:
        return (
            abs(pct(x["gsm"][0], 2.579)) < tol
            and abs(pct(x["full"][0], 2.441)) < tol
            and (abs(pct(x["vd_full"], 2.636)) < 0.1)
        )

    matches = [n for n, x in enumerate(readings) if close(x)]
    worst = max(
        abs(pct(reading_full_p["vf"], 2.441)),
        abs(pct(reading_gsm_p["vf"], 2.579)),
        abs(pct(reading_full_pk["vf"], 2.441)),
        abs(pct(reading_gsm_pk["vf"], 2.579)),
    )
    check(abs(pct(full_matched_p["vd"], 2.636)) < 0.05, "V̄_D full scale reproduces to < 0.05 %")
    check(abs(pct(gsm_matched_p["vd"], 3.244)) < 0.05, "V̄_D GSM reproduces to < 0.05 %")
    check(abs(pct(full_fixed_p["vd"], 2.636)) > 3, "V̄_D at M = 0.702 does not reproduce")
    check(
        pct(full_matched_p["vf"], 2.441) < -4 and pct(gsm_matched_p["vf"], 2.579) < -4,
        "flutter ≈ 5 % low",
    )
    check(abs(p_vs_pk_gsm) < 0.2 and abs(p_vs_pk_full) < 0.6, "p vs p-k small")
    check(abs(pct(noflap["gsm"][0], base_reading["gsm"][0])) < 0.2, "flap does not matter")
    check(flap_sens < 0.02, "flap parameters move V̄_F < 0.02 % per step")
    check(abs(kmethod["k_v"] - kmethod["pk_v"]) < 0.0001, "k method = p-k")
    check(max(rfa_gsm) < 2.579 * 0.96, "no RFA variant closes the GSM gap")
    check(abs(pct(dlm_mach0_p, theodorsen_pk)) < 0.2, "dlm at M = 0 = Theodorsen")
    check(
        all(readings[n]["group"] == "ω_h" for n in matches) and len(matches) == 2,
        "only the two ω_h readings reproduce both flutter speeds and divergence",
    )
    check(
        abs(pct(reading_full_p["vf"], 2.441)) < 0.2 and abs(pct(reading_gsm_p["vf"], 2.579)) < 0.2,
        "the plunge reading reproduces both matched flutter speeds to 0.2 %",
    )
    check(
        abs(pct(reading_full_p["mach"], 0.702)) < 0.2
        and abs(pct(reading_gsm_p["mach"], 0.123)) < 1,
        "and M_F",
    )
    check(
        abs(pct(reading_gsm_p["w_rads"], 55.84)) < 2, "GSM ω_F (rad/s) within 2 % under the reading"
    )
    check(pct(reading_full_p["w_rads"], 46.89) < -10, "full-scale ω_F contradicts the reading")
    check(np.ptp(plateau_low[:, 1]) / plateau_low[0, 1] < 0.005, "V̄_F flat in ω_h/ω_α below 0.0625")
    check(abs(asm["ratio_fixed"] - asm["sqrt_mu"]) < 1e-09, "V̄_D ∝ √μ at fixed M")
    check(
        damping["flap_onset_M0702"] > damping["bt_M0702"][0]
        and damping["flap_onset_asm"] > damping["bt_asm"][0],
        "flap branch not first at M = 0.702 and at the ASM point, ζ = 0",
    )
    sweep_mach_cells = " | ".join(format(m, ".2f") for m in sweep["mach"][::2])
    series = (
        (sweep["base_p1_v"], "V̄_F p (μ = 25.6)"),
        (sweep["base_pk_v"], "V̄_F p-k"),
        (sweep["base_p1_w"], "ω_F/ω_α p"),
        (sweep["base_div"], "V̄_D"),
        (plunge["sweep"][:, 0], "V̄_F p, ω_h/ω_α = 0.25/2π"),
        (plunge["sweep"][:, 1], "ω_F/ω_α p, ω_h/ω_α = 0.25/2π"),
        (sweep["asm_p1_v"], "V̄_F p, ASM"),
        (sweep["asm_pk_v"], "V̄_F p-k, ASM"),
        (sweep["asm_div"], "V̄_D, ASM"),
    )
    series_cells = tuple(
        ((" | ".join((f"{v:.4f}" for v in values[::2])), label) for values, label in series)
    )
    bad = sweep["asm_p_v"] < 1
    spur = ", ".join(
        (
            f"M = {m:.2f}: V̄ = {v:.3f}, ω/ω_α = {w:.3f}"
            for m, v, w in zip(
                sweep["asm_spurious"], sweep["asm_p_v"][bad], sweep["asm_p_w"][bad], strict=True
            )
        )
    )
    pk03 = ", ".join((f"{v:.4f}" for v, _ in sweep["asm_pk03"]))
    full_flutter_p = studies.full_flutter_p
    reading_rows = {"full": reading_full_p, "gsm": reading_gsm_p, "asm": reading_asm}
    rows = asm["rows"]
    modal_zeta = damping["modal_zeta"]
    q22_exact, q22_fit, q22_kmethod = damping["spurious_q22"]
    zeta0_p, zeta0_pk = (damping["zeta0_p"], damping["zeta0_pk"])
    spurious0 = damping["spurious"]
    return {
        "CASE": CASE,
        "CHECKS": CHECKS,
        "COMMAND": COMMAND,
        "LABEL": LABEL,
        "PAPER": PAPER,
        "asm": asm,
        "asm_matched_p": asm_matched_p,
        "base_reading": base_reading,
        "branch": branch,
        "coarse": coarse,
        "damping": damping,
        "damping_rad_reading": damping_rad_reading,
        "dlm_mach0_p": dlm_mach0_p,
        "dlm_mach0_pk": dlm_mach0_pk,
        "fits": fits,
        "fixed": fixed,
        "flap_ratio": flap_ratio,
        "flap_sens": flap_sens,
        "full_fixed_p": full_fixed_p,
        "full_fixed_pk": full_fixed_pk,
        "full_flutter_p": full_flutter_p,
        "full_flutter_pk": full_flutter_pk,
        "full_matched_p": full_matched_p,
        "full_matched_pk": full_matched_pk,
        "growth": growth,
        "gsm_fixed_p": gsm_fixed_p,
        "gsm_matched_p": gsm_matched_p,
        "gsm_matched_pk": gsm_matched_pk,
        "gsm_over_full": gsm_over_full,
        "hz_reading_660": hz_reading_660,
        "in_vacuo_modes": in_vacuo_modes,
        "kmethod": kmethod,
        "matches": matches,
        "modal_zeta": modal_zeta,
        "noflap": noflap,
        "np": np,
        "p_vs_pk_full": p_vs_pk_full,
        "p_vs_pk_gsm": p_vs_pk_gsm,
        "paper_asm": paper_asm,
        "paper_full": paper_full,
        "paper_gsm": paper_gsm,
        "pct": pct,
        "percent": percent,
        "pk03": pk03,
        "plateau": plateau,
        "plateau_low": plateau_low,
        "plateau_low_full": plateau_low_full,
        "plateau_low_gsm": plateau_low_gsm,
        "plunge": plunge,
        "q22_exact": q22_exact,
        "q22_fit": q22_fit,
        "q22_kmethod": q22_kmethod,
        "ratio_p": ratio_p,
        "ratio_paper": ratio_paper,
        "ratio_pk": ratio_pk,
        "reading_asm": reading_asm,
        "reading_asm_mu25": reading_asm_mu25,
        "reading_full_p": reading_full_p,
        "reading_full_pk": reading_full_pk,
        "reading_gsm_p": reading_gsm_p,
        "reading_gsm_pk": reading_gsm_pk,
        "reading_rows": reading_rows,
        "readings": readings,
        "rfa": rfa,
        "rfa_gsm": rfa_gsm,
        "rows": rows,
        "series_cells": series_cells,
        "shape": shape,
        "slope": slope,
        "spur": spur,
        "spurious0": spurious0,
        "studies": studies,
        "sweep": sweep,
        "table2": table2,
        "theodorsen_pk": theodorsen_pk,
        "sweep_mach_cells": sweep_mach_cells,
        "worst": worst,
        "zeta0_p": zeta0_p,
        "zeta0_pk": zeta0_pk,
    }


def page(studies: OpenLoopStudies) -> str:
    """The Markdown of ``docs/validation/presente2001.md``."""
    return render(TEMPLATE, page_context(studies))
