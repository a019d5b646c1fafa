"""The closed-loop studies of ``docs/validation/presente2001-control.md``, run together.

:func:`studies` runs the shipped closed-loop cases through the engine and every study of the
page on them, and returns a :class:`ControlStudies`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from aeroscale.validation.adapter import SimulationResult, flutter_at
from aeroscale.validation.control_kalman import kalman_study
from aeroscale.validation.control_limits import asm_variants, hinge_scaling, saturation, similarity
from aeroscale.validation.control_power import table3, table4
from aeroscale.validation.control_setup import PAPER_MACH, Setup, load, setup


@dataclass
class ControlStudies:
    """Every closed-loop study's result."""

    #: The shipped cases run by the engine (case, results, plant at the engine's Mach).
    full: Setup
    tight_limit: Setup
    pzt: Setup
    gsm: Setup
    #: ASM variants by label (the paper's first), and the paper's.
    asm: dict[str, Setup]
    asm_paper: Setup
    #: The full scale's flutter speed at the paper's M = 0.702 (plant B).
    vf702: float
    table3: dict[str, Any]
    table4: dict[str, Any]
    kalman: dict[str, Any]
    saturation: dict[str, Any]
    similarity: dict[str, Any]
    hinge: dict[str, Any]
    #: The Kalman figure's responses.
    kalman_responses: dict[str, list[SimulationResult]] = field(default_factory=dict)


def studies() -> ControlStudies:
    """Run every closed-loop study."""
    full = setup(load("full_scale_control"))
    tight_limit = setup(load("full_scale_tight_limit"))
    pzt = setup(load("pzt_control"))
    gsm = setup(load("gsm_control"))
    asm = asm_variants()
    asm_paper = next(iter(asm.values()))
    m702 = full.system.model(PAPER_MACH)
    _, point = flutter_at(full.system, PAPER_MACH, np.linspace(0.1, 5.0, 200), "p", 1e-6)
    assert point is not None
    vf702 = point.speed
    t3 = table3(full, m702, vf702)
    t4 = table4(full, pzt, m702, vf702, t3)
    kalman = kalman_study(full)
    responses = kalman.pop("responses")
    return ControlStudies(
        full=full,
        tight_limit=tight_limit,
        pzt=pzt,
        gsm=gsm,
        asm=asm,
        asm_paper=asm_paper,
        vf702=vf702,
        table3=t3,
        table4=t4,
        kalman=kalman,
        saturation=saturation(full, tight_limit),
        similarity=similarity(full, asm, gsm),
        hinge=hinge_scaling(full, asm),
        kalman_responses=responses,
    )
