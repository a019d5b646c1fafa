"""Open loop: sensitivities, alternative readings of Table 1, one-parameter fits, the plunge
reading and the RFA variants.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any

import numpy as np
from scipy.optimize import brentq

from aeroscale.validation.adapter import TypicalSection, open_loop
from aeroscale.validation.open_loop_setup import (
    BASE,
    CASE,
    COARSE_DLM,
    P_SPEEDS_FROM_1,
    PAPER,
    PLUNGE_READING,
    TransformedLoads,
    divergence,
    lift_row,
    matched,
    matched_divergence,
    plunge_reading,
    reading,
    replaced_case,
    roger,
    slope,
    system,
    vf,
    with_flap,
)
from aeroscale.validation.open_loop_tables import MACHS, critical_row

# 4. Sensitivities, readings, one-parameter fits, RFA
# --------------------------------------------------------------------------------------------

SENSITIVITY = [
    # name, perturbed section for a signed step, step description
    ("μ", lambda s, e: dataclasses.replace(s, mass_ratio=s.mass_ratio * (1 + e)), "±5 %"),
    ("a", lambda s, e: dataclasses.replace(s, elastic_axis=s.elastic_axis - 0.2 * e), "±0.01"),
    ("x_α", lambda s, e: dataclasses.replace(s, static_moment=s.static_moment * (1 + e)), "±5 %"),
    (
        "r_α²",
        lambda s, e: dataclasses.replace(
            s, radius_of_gyration_sq=s.radius_of_gyration_sq * (1 + e)
        ),
        "±5 %",
    ),
    (
        "ω_h/ω_α",
        lambda s, e: dataclasses.replace(
            s, plunge_frequency_ratio=s.plunge_frequency_ratio * (1 + e)
        ),
        "±5 %",
    ),
    ("ζ", lambda s, e: dataclasses.replace(s, damping_ratio=s.damping_ratio * (1 + e)), "±5 %"),
    ("c_β", lambda s, e: with_flap(s, hinge=0.8 + e), "±0.05"),
    ("x_β", lambda s, e: with_flap(s, static_moment=-0.008 * (1 + e)), "±5 %"),
    ("r_β²", lambda s, e: with_flap(s, radius_of_gyration_sq=0.036 * (1 + e)), "±5 %"),
    ("ω_β/ω_α", lambda s, e: with_flap(s, frequency_ratio=2.0 * (1 + e)), "±5 %"),
]


def sensitivities() -> list[dict[str, Any]]:
    out = []
    for name, make, step in SENSITIVITY:
        e = 0.05
        plus, minus = make(BASE, e), make(BASE, -e)
        row: dict[str, Any] = {"name": name, "step": step}
        for key, mach in (("gsm", 0.123), ("full", 0.702)):
            vp, vm = vf(plus, mach)[0], vf(minus, mach)[0]
            row[key] = 100.0 * (vp - vm) / 2.0 / vf(BASE, mach)[0]
        dp, dm = divergence(plus, 0.7577), divergence(minus, 0.7577)
        row["div"] = 100.0 * (dp - dm) / 2.0 / divergence(BASE, 0.7577)
        out.append(row)
    return out


def damping_diagonal(section: TypicalSection, kind: str) -> tuple[float, ...]:
    """C̄ diagonals of alternative damping readings (Eq. 2 is the default)."""
    assert section.flap is not None
    z, wh, wb = section.damping_ratio, section.plunge_frequency_ratio, section.flap.frequency_ratio
    eq2 = np.array([2 * z * wh, 2 * z, 2 * z * wb])
    m = np.diag(section.mass_matrix())
    if kind == "modal":  # 2 ζ ω_i m_ii: the viscous damping of an uncoupled mode of ratio ζ
        return tuple(eq2 * m)
    if kind == "rad/s":  # ζ ω_i with ω in rad/s left in the t̄ equation (makes Eq. 26 right)
        return tuple(eq2 * CASE["full"].scales.pitch_frequency)
    if kind == "Hz":
        return tuple(eq2 * CASE["full"].scales.pitch_frequency / (2 * np.pi))
    raise ValueError(kind)


def readings() -> list[dict[str, Any]]:
    s = BASE
    flap = s.flap
    assert flap is not None
    cases: list[tuple[str, str, TypicalSection, Any]] = [
        ("Table 1 as written (aeroscale default)", "—", s, None),
        (
            "x_β = +0.008 (flap c.g. aft of the hinge)",
            "flap",
            with_flap(s, static_moment=0.008),
            None,
        ),
        (
            "M̄₂₃ = r_β² (no (c_β − a)x_β transfer term)",
            "flap",
            reading(s, mass_entries=((1, 2, flap.radius_of_gyration_sq),)),
            None,
        ),
        ('c_β = 0.6 ("0.8" read as hinge at 80 % chord)', "flap", with_flap(s, hinge=0.6), None),
        (
            "ω_β/ω_α = √2 (2.0 read as (ω_β/ω_α)²)",
            "flap",
            with_flap(s, frequency_ratio=2**0.5),
            None,
        ),
        ("no flap (pitch–plunge only)", "flap", dataclasses.replace(s, flap=None), None),
        ("a = +0.2 (sign)", "a", dataclasses.replace(s, elastic_axis=0.2), None),
        ("x_α = −0.2 (sign)", "x_α", dataclasses.replace(s, static_moment=-0.2), None),
        (
            "x_α = 0.4 (0.2 read as c.g. aft of midchord)",
            "x_α",
            dataclasses.replace(s, static_moment=0.4),
            None,
        ),
        (
            "x_α = 0.0 (0.2 read from midchord, other direction)",
            "x_α",
            dataclasses.replace(s, static_moment=0.0),
            None,
        ),
        (
            "M̄₁₂ = x_α + x_β = 0.192 (flap in x_α)",
            "x_α",
            reading(s, mass_entries=((0, 1, 0.2 + flap.static_moment),)),
            None,
        ),
        (
            "r_α² = 0.29 (0.25 read about the c.g.; M̄ and K̄)",
            "r_α²",
            dataclasses.replace(s, radius_of_gyration_sq=0.29),
            None,
        ),
        (
            "r_α² = 0.29 in M̄ only (K̄₂₂ = 0.25)",
            "r_α²",
            reading(s, mass_entries=((1, 1, 0.29),)),
            None,
        ),
        (
            "ω_h/ω_α = 0.5 (0.25 read as (ω_h/ω_α)²)",
            "ω_h",
            dataclasses.replace(s, plunge_frequency_ratio=0.5),
            None,
        ),
        (
            "ω_h/ω_α = 0.25/2π = 0.0398 (ω_h in Hz, ω_α in rad/s)",
            "ω_h",
            plunge_reading(s),
            None,
        ),
        (
            "ω_h/ω_α = 0.25² = 0.0625 (K̄₁₁ = 0.25⁴: the ratio squared twice)",
            "ω_h",
            plunge_reading(s, 0.0625),
            None,
        ),
        ("ζ = 0", "damping", dataclasses.replace(s, damping_ratio=0.0), None),
        (
            "modal damping C̄ᵢᵢ = 2ζ(ωᵢ/ω_α)M̄ᵢᵢ",
            "damping",
            reading(s, damping_diagonal=damping_diagonal(s, "modal")),
            None,
        ),
        (
            "C̄ of Eq. 2 × ω_α[rad/s] (the reading that makes Eq. 26 a similarity law)",
            "damping",
            reading(s, damping_diagonal=damping_diagonal(s, "rad/s")),
            None,
        ),
        (
            "C̄ of Eq. 2 × ω_α[Hz]",
            "damping",
            reading(s, damping_diagonal=damping_diagonal(s, "Hz")),
            None,
        ),
        (
            "k per chord: loads at 2k",
            "aero",
            s,
            TransformedLoads(lambda k, at: at(2 * k)),
        ),
        (
            "loads at k/2",
            "aero",
            s,
            TransformedLoads(lambda k, at: at(k / 2)),
        ),
        ("dlm without Richardson extrapolation (one 40-panel lattice)", "aero", s, COARSE_DLM),
        ("lift row × 2 (C_l per ½ρV²b)", "aero", s, lift_row(2.0)),
        ("lift row × ½ (C_l per ρV²·2b)", "aero", s, lift_row(0.5)),
    ]
    out = []
    for name, group, section, aero in cases:
        g = vf(section, 0.123, "p", aero)
        f = vf(section, 0.702, "p", aero)
        out.append(
            {
                "name": name,
                "group": group,
                "gsm": g,
                "full": f,
                "vd_full": matched_divergence(section, "full", aero),
                "vd_gsm": matched_divergence(section, "gsm", aero),
            }
        )
    return out


FITS: list[tuple[str, Callable[[float], TypicalSection], Any, tuple[float, float], float]] = [
    ("x_α", lambda v: dataclasses.replace(BASE, static_moment=v), None, (0.05, 0.2), 0.2),
    (
        "ω_h/ω_α",
        lambda v: dataclasses.replace(BASE, plunge_frequency_ratio=v),
        None,
        (0.03, 0.25),
        0.25,
    ),
    ("ζ", lambda v: dataclasses.replace(BASE, damping_ratio=v), None, (0.002, 0.1), 0.002),
    ("lift-row factor", lambda v: BASE, "lift", (0.5, 1.0), 1.0),
    ("μ", lambda v: dataclasses.replace(BASE, mass_ratio=v), None, (25.6, 35.0), 25.6),
    (
        "r_α²",
        lambda v: dataclasses.replace(BASE, radius_of_gyration_sq=v),
        None,
        (0.25, 0.35),
        0.25,
    ),
    ("a", lambda v: dataclasses.replace(BASE, elastic_axis=v), None, (-0.4, -0.2), -0.2),
]


def one_parameter_fits() -> list[dict[str, Any]]:
    """For each parameter alone: the value giving the GSM's V̄_F = 2.579 at M = 0.123."""
    out = []
    for name, make, aero_kind, bracket, base in FITS:

        def aero_for(v: float, kind: Any = aero_kind) -> Any:
            return lift_row(v) if kind == "lift" else None

        def miss(v: float, make: Any = make, aero_for: Any = aero_for) -> float:
            return vf(make(v), 0.123, "p", aero_for(v))[0] - PAPER["gsm"]["vf"]

        value = brentq(miss, *bracket, xtol=1e-6)
        section, aero = make(value), aero_for(value)
        g, f = vf(section, 0.123, "p", aero), vf(section, 0.702, "p", aero)
        family = []
        lo, hi = sorted((base, value))
        span = hi - lo
        for v in np.linspace(lo - 0.25 * span, hi + 0.25 * span, 9):
            if name in ("ζ", "μ", "r_α²", "x_α", "ω_h/ω_α") and v <= 0:
                continue
            family.append(
                (
                    v,
                    vf(make(v), 0.123, "p", aero_for(v))[0],
                    vf(make(v), 0.702, "p", aero_for(v))[0],
                )
            )
        out.append(
            {
                "name": name,
                "base": base,
                "value": value,
                "gsm": g,
                "full": f,
                "vd_full": matched_divergence(section, "full", aero),
                "vd_gsm": matched_divergence(section, "gsm", aero),
                "family": np.array(family),
            }
        )
    return out


PLATEAU = (0.0, 0.02, PLUNGE_READING, 0.0625, 0.1, 0.15, 0.2, 0.25)


def plunge_study() -> dict[str, Any]:
    """Table 2 under the reading ω_h/ω_α = 0.25/2π, and V̄_F against ω_h/ω_α."""
    rows: dict[Any, Any] = {}
    variants = [
        ("full", "p", None),
        ("full", "pk", None),
        ("gsm", "p", None),
        ("gsm", "pk", None),
        ("asm", "p", 25.6),
        ("asm", "p", None),
    ]
    for model, method, mu in variants:
        section = plunge_reading(CASE[model].section)
        if mu is not None:
            section = dataclasses.replace(section, mass_ratio=mu)
        row = critical_row(model, open_loop(replaced_case(model, method, section)))
        row.update(mu=section.mass_ratio)
        rows[(model, method, mu)] = row
    plateau = []
    for ratio in PLATEAU:
        section = plunge_reading(BASE, max(ratio, 1e-4))
        plateau.append((ratio, *vf(section, 0.123), *vf(section, 0.702)))
    sweep = np.array([vf(plunge_reading(BASE), m, "p", speeds=P_SPEEDS_FROM_1) for m in MACHS])
    return {"rows": rows, "plateau": np.array(plateau), "sweep": sweep}


RFA_VARIANTS: list[tuple[str, dict[str, Any]]] = [
    ("paper: γ = 0.025, 0.15, 0.6, 1.2; 0 ≤ k ≤ 1.3 (27 k)", {}),
    ("2 lags: 0.15, 0.6", {"lags": [0.15, 0.6]}),
    ("1 lag: 0.3", {"lags": [0.3]}),
    ("6 lags: 0.025 … 1.2", {"lags": [0.025, 0.075, 0.15, 0.3, 0.6, 1.2]}),
    ("8 lags: 0.01 … 1.6", {"lags": [0.01, 0.025, 0.05, 0.1, 0.2, 0.4, 0.8, 1.6]}),
    ("lags × 2 (s̄ per chord)", {"lags": [0.05, 0.3, 1.2, 2.4]}),
    ("lags × ½", {"lags": [0.0125, 0.075, 0.3, 0.6]}),
    ("k ≤ 0.8", {"max_reduced_frequency": 0.8}),
    ("k ≤ 3.0", {"max_reduced_frequency": 3.0}),
    ("6 k points", {"frequency_count": 6}),
    ("200 k points", {"frequency_count": 200}),
    ("C₀ not held at Q(0)", {"constrain_steady": False}),
]


def rfa_study() -> list[dict[str, Any]]:
    out = []
    for name, kw in RFA_VARIANTS:
        approx = roger(**kw)
        sys_ = system(BASE, approx=approx)
        err = max(float(sys_.rfa(m).fit_error.max()) for m in (0.123, 0.702))
        row: dict[str, Any] = {"name": name, "fit_error": err}
        for key, mach in (("gsm", 0.123), ("full", 0.702)):
            row[key] = vf(BASE, mach, "p", approx=approx)
            row[key + "_bt"] = vf(BASE, mach, "p", approx=approx, speeds=P_SPEEDS_FROM_1)

        def matched_speed(m: float, a: Any = approx) -> float:
            return vf(BASE, m, "p", approx=a, speeds=P_SPEEDS_FROM_1)[0]

        row["matched"] = matched(matched_speed, slope("full"))
        out.append(row)
    pk = {"name": "p-k (exact loads, no RFA)", "fit_error": 0.0}
    for key, mach in (("gsm", 0.123), ("full", 0.702)):
        pk[key] = vf(BASE, mach, "pk")
    out.append(pk)
    return out


# --------------------------------------------------------------------------------------------
