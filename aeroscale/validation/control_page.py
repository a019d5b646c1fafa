"""The page ``docs/validation/presente2001-control.md``: the closed-loop figures and the page.

:func:`~aeroscale.validation.control_studies.studies` runs the studies; :func:`figures` draws
them; :func:`page_context` derives the numbers the text quotes (``control_text_*``);
:func:`page` renders ``templates/presente2001-control.md.j2``. The comparisons are asserted
by ``tests/validation``.
"""

from __future__ import annotations

from typing import Any

from aeroscale.validation.control_setup import FIGURES, RATIOS
from aeroscale.validation.control_studies import ControlStudies, studies
from aeroscale.validation.control_text_dynamics import dynamics_context
from aeroscale.validation.control_text_power import power_context
from aeroscale.validation.templates import render

__all__ = ["ControlStudies", "figures", "page", "page_context", "studies"]

TEMPLATE = "presente2001-control.md.j2"


def figures(studies: ControlStudies) -> None:
    """Write the page's figures into ``docs/validation/figures``."""
    from aeroscale.validation.control_figures import (
        fig_case,
        fig_kalman,
        fig_power,
        fig_root_loci,
        fig_similarity,
    )

    fs, tl, gsm = studies.full, studies.tight_limit, studies.gsm
    fig_root_loci(fs, studies.asm_paper, gsm, FIGURES / "control_root_locus.png")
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
    fig_similarity(fs, studies.asm, gsm, FIGURES / "control_similarity.png")
    fig_kalman(fs, studies.kalman_responses, FIGURES / "control_kalman.png")
    fig_power(fs, studies.table3, studies.table4, FIGURES / "control_power.png")


def page_context(studies: ControlStudies) -> dict[str, Any]:
    """The names the template uses: the studies and the numbers the text derives from them."""
    earlier = power_context(studies)
    return {**earlier, **dynamics_context(studies, earlier)}


def page(studies: ControlStudies) -> str:
    """The Markdown of ``docs/validation/presente2001-control.md``."""
    return render(TEMPLATE, page_context(studies))
