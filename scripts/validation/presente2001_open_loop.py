#!/usr/bin/env python
"""Open-loop results of Presente & Friedmann (Tables 1–2) against aeroscale.

Computes every number and figure of ``docs/validation/presente2001.md`` and writes that file
and ``docs/validation/figures/presente2001_*.png``. One command, from the repository root:

    .venv/bin/python scripts/validation/presente2001_open_loop.py

Nothing here changes the model: the cases in ``cases/presente2001`` are loaded as they are,
and every alternative reading of the paper is a modified *copy* of a section (or a wrapper
around the loads) built in this script, to explain differences, never to match the paper.
Runtime about one minute on the 2-core reference machine.
"""

from __future__ import annotations

import dataclasses
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import scipy.linalg
from aeroscale_aero.dlm import DoubletLatticeAerodynamics
from aeroscale_approx.roger import RogerApproximation, RogerSettings
from scipy.optimize import brentq

from aeroscale.case.load import load_case
from aeroscale.engine import Aeroelastic, aeroelastic_system, flutter_at, open_loop
from aeroscale.model import stability as st
from aeroscale.model.section import TypicalSection

ROOT = Path(__file__).resolve().parents[2]
CASES = ROOT / "cases" / "presente2001"
DOC = ROOT / "docs" / "validation" / "presente2001.md"
FIGURES = ROOT / "docs" / "validation" / "figures"
COMMAND = ".venv/bin/python scripts/validation/presente2001_open_loop.py"

FT = 0.3048  # m per ft
TOL = 1e-6
P_SPEEDS = np.linspace(0.1, 5.0, 200)  # the cases' [stability] sweep
# p-k with dlm starts at V̄ = 1: the engine's p-k table reaches k = 1.5 ω_max/V̄_min, and from
# V̄ = 0.1 that is k ≈ 33, beyond the doublet lattice's max_panels (see the document).
PK_SPEEDS = np.linspace(1.0, 5.0, 81)

# Table 2 of the paper (ω_F as printed, "Hz"), and the Mach numbers it states.
PAPER: dict[str, dict[str, float]] = {
    "full": {"vf": 2.441, "vf_fts": 783.2, "wf": 46.89, "mf": 0.702, "vd": 2.636},
    "gsm": {"vf": 2.579, "vf_fts": 137.9, "wf": 55.84, "mf": 0.123, "vd": 3.244},
    "asm": {"vf": 2.441, "vf_fts": 783.2, "wf": 46.89, "mf": 0.702, "vd": 2.636},
}
LABEL = {"full": "Full scale", "gsm": "GSM", "asm": "ASM"}

CHECKS: list[str] = []


def check(condition: bool, statement: str) -> None:
    """A statement the document makes in words; recorded if the numbers stop supporting it."""
    if not condition:
        CHECKS.append(statement)


# --------------------------------------------------------------------------------------------
# Set-up
# --------------------------------------------------------------------------------------------

CASE = {
    "full": load_case(CASES / "full_scale.toml"),
    "gsm": load_case(CASES / "gsm.toml"),
    "asm": load_case(CASES / "asm.toml"),
}
INCOMPRESSIBLE = load_case(CASES / "incompressible.toml")
_SYSTEM = aeroelastic_system(CASE["full"])
DLM = _SYSTEM.aerodynamics
ROGER = _SYSTEM.approximation
THEODORSEN = aeroelastic_system(INCOMPRESSIBLE).aerodynamics
BASE: TypicalSection = CASE["full"].section  # the nondimensional section of full scale and GSM


def slope(model: str) -> float:
    """dM/dV̄ = ω_α b / a of a model: the matched-point line is M = slope · V̄."""
    s = CASE[model].scales
    return s.pitch_frequency * s.semichord / s.speed_of_sound


def system(section: TypicalSection, aero: Any = None, approx: Any = None) -> Aeroelastic:
    return Aeroelastic(section, aero or DLM, approx or ROGER)


def flutter(
    section: TypicalSection,
    mach: float,
    method: str = "p",
    aero: Any = None,
    approx: Any = None,
    speeds: np.ndarray | None = None,
) -> st.FlutterPoint | None:
    if speeds is None:
        speeds = P_SPEEDS if method == "p" else PK_SPEEDS
    return flutter_at(system(section, aero, approx), mach, speeds, method, TOL)[1]


def vf(
    section: TypicalSection, mach: float, method: str = "p", aero: Any = None, **kw: Any
) -> tuple[float, float]:
    """(V̄_F, ω_F/ω_α) of the first crossing; NaN if none."""
    point = flutter(section, mach, method, aero, **kw)
    return (np.nan, np.nan) if point is None else (point.speed, point.frequency_ratio)


P_SPEEDS_FROM_1 = np.linspace(1.0, 5.0, 161)


def divergence(section: TypicalSection, mach: float, aero: Any = None) -> float:
    found = st.divergence(section, system(section, aero).steady_loads(mach), (0.1, 20.0))
    return np.nan if found is None else found.speed


def matched(speed_of_mach: Callable[[float], float], k: float) -> tuple[float, float]:
    """(M, V̄) with M = k·V̄(M): secant iteration from M = 0, like the engine's."""
    m0, v0 = 0.0, speed_of_mach(0.0)
    h0 = k * v0
    m1 = min(k * v0, 0.95)
    for _ in range(40):
        v1 = speed_of_mach(m1)
        h1 = k * v1 - m1
        if abs(h1) < 1e-7:
            return m1, v1
        step = -h1 * (m1 - m0) / (h1 - h0)
        m0, h0 = m1, h1
        m1 = float(np.clip(m1 + step, 0.0, 0.95))
    return m1, v1


def matched_divergence(section: TypicalSection, model: str, aero: Any = None) -> float:
    return matched(lambda m: divergence(section, m, aero), slope(model))[1]


@dataclass(frozen=True)
class Reading(TypicalSection):
    """A copy of a section with some matrix entries read differently (for this study only)."""

    mass_entries: tuple[tuple[int, int, float], ...] = ()
    stiffness_entries: tuple[tuple[int, int, float], ...] = ()
    damping_diagonal: tuple[float, ...] | None = None

    def mass_matrix(self) -> np.ndarray:
        m = super().mass_matrix()
        for i, j, v in self.mass_entries:
            m[i, j] = m[j, i] = v
        return m

    def stiffness_matrix(self) -> np.ndarray:
        k = super().stiffness_matrix()
        for i, j, v in self.stiffness_entries:
            k[i, j] = k[j, i] = v
        return k

    def damping_matrix(self) -> np.ndarray:
        if self.damping_diagonal is None:
            return super().damping_matrix()
        return np.diag(np.asarray(self.damping_diagonal, dtype=float))


def reading(section: TypicalSection, **kw: Any) -> Reading:
    fields = {f.name: getattr(section, f.name) for f in dataclasses.fields(TypicalSection)}
    return Reading(**fields, **kw)


def with_flap(section: TypicalSection, **kw: Any) -> TypicalSection:
    assert section.flap is not None
    return dataclasses.replace(section, flap=dataclasses.replace(section.flap, **kw))


class TransformedLoads:
    """Q(k; M) of the doublet lattice passed through ``transform(k, loads_at)`` (a reading)."""

    section = "aerodynamics"
    kind = "transformed-dlm"
    mach_dependent = True

    def __init__(self, transform: Callable[[np.ndarray, Callable[[np.ndarray], Any]], Any]):
        self.transform = transform

    def loads(self, k: np.ndarray, mach: float, geometry: Any) -> np.ndarray:
        def at(kk: np.ndarray) -> np.ndarray:
            return np.array(DLM.loads(np.asarray(kk, dtype=float), mach, geometry))

        return np.asarray(self.transform(np.asarray(k, dtype=float), at))


def lift_row(factor: float) -> TransformedLoads:
    def t(k: np.ndarray, at: Callable[[np.ndarray], np.ndarray]) -> np.ndarray:
        q = at(k)
        q[:, 0, :] *= factor
        return q

    return TransformedLoads(t)


COARSE_DLM = DoubletLatticeAerodynamics(
    DoubletLatticeAerodynamics.Settings(panels=40, richardson_levels=1)
)


def roger(**kw: Any) -> RogerApproximation:
    return RogerApproximation(RogerSettings(**kw))


def replaced_case(model: str, method: str, section: TypicalSection | None = None) -> Any:
    case = CASE[model]
    low = 0.1 if method == "p" else 1.0
    stability = case.stability.model_copy(update={"method": method, "speeds": [low, 5.0]})
    return dataclasses.replace(case, stability=stability, section=section or case.section)


def pct(value: float, reference: float) -> float:
    return 100.0 * (value / reference - 1.0)


#: The one reading found that reproduces both flutter speeds (§5.5 of the document): the plunge
#: frequency ratio 0.25 divided by 2π, as if ω_h = 0.25 ω_α were taken in Hz against ω_α in rad/s.
PLUNGE_READING = 0.25 / (2.0 * np.pi)


def plunge_reading(section: TypicalSection, ratio: float = PLUNGE_READING) -> TypicalSection:
    return dataclasses.replace(section, plunge_frequency_ratio=ratio)


# --------------------------------------------------------------------------------------------
# 1. Table 2: paper against aeroscale
# --------------------------------------------------------------------------------------------


def dimensional(model: str, speed: float, ratio: float) -> dict[str, float]:
    s = CASE[model].scales
    return {
        "v_ms": s.speed(speed),
        "v_fts": s.speed(speed) / FT,
        "w_rads": ratio * s.pitch_frequency,
        "w_hz": ratio * s.pitch_frequency / (2 * np.pi),
        "ratio": ratio,
        "k": ratio / speed,
        "flight_mach": s.mach(speed),
    }


def table2() -> dict[str, Any]:
    rows: dict[str, Any] = {}
    for model in ("full", "gsm", "asm"):
        case = CASE[model]
        w_a = case.scales.pitch_frequency
        paper = PAPER[model]
        rows[(model, "paper")] = {
            "vf": paper["vf"],
            "v_fts": paper["vf_fts"],
            "v_ms": paper["vf_fts"] * FT,
            "wf": paper["wf"],
            "ratio_rad": paper["wf"] / w_a,
            "ratio_hz": 2 * np.pi * paper["wf"] / w_a,
            "mf": paper["mf"],
            "vd": paper["vd"],
            "md": paper["vd"] * slope(model),
            "v_check": paper["vf"] * case.scales.speed(1.0) / FT,
            "m_check": paper["vf"] * slope(model),
        }
        for method in ("p", "pk"):
            t0 = time.perf_counter()
            ol = open_loop(replaced_case(model, method))
            assert ol.flutter is not None and ol.flutter.flutter is not None
            assert ol.divergence is not None
            f = ol.flutter.flutter
            row = dimensional(model, f.speed, f.frequency_ratio)
            row.update(
                vf=f.speed,
                mach=ol.flutter.aerodynamic_mach,
                matched=ol.flutter.matched,
                vd=ol.divergence.speed,
                md=ol.divergence.aerodynamic_mach,
                mode=f.mode_shape,
                seconds=time.perf_counter() - t0,
            )
            rows[(model, "matched", method)] = row
            mach = paper["mf"]
            point = flutter(case.section, mach, method)
            assert point is not None
            row = dimensional(model, point.speed, point.frequency_ratio)
            row.update(
                vf=point.speed,
                mach=mach,
                vd=divergence(case.section, mach),
                md=mach,
                mode=point.mode_shape,
            )
            rows[(model, "fixed", method)] = row
    return rows


# --------------------------------------------------------------------------------------------
# 2. Mach sweeps
# --------------------------------------------------------------------------------------------

MACHS = np.round(np.arange(0.0, 0.8001, 0.05), 3)


def mach_sweep() -> dict[str, np.ndarray]:
    out: dict[str, np.ndarray] = {"mach": MACHS}
    for name, section in (("base", BASE), ("asm", CASE["asm"].section)):
        for method in ("p", "pk"):
            values = np.array([vf(section, m, method) for m in MACHS])
            out[f"{name}_{method}_v"], out[f"{name}_{method}_w"] = values[:, 0], values[:, 1]
        # The p method's first crossing over the cases' sweep [0.1, 5] can be a low-speed root
        # of the RFA far outside its k range; the bending–torsion crossing is found from V̄ = 1.
        values = np.array([vf(section, m, "p", speeds=P_SPEEDS_FROM_1) for m in MACHS])
        out[f"{name}_p1_v"], out[f"{name}_p1_w"] = values[:, 0], values[:, 1]
        out[f"{name}_div"] = np.array([divergence(section, m) for m in MACHS])
    # Exact loads from V̄ = 0.3 where the ASM's p method found low-speed roots.
    spurious = np.flatnonzero(out["asm_p_v"] < 1.0)
    out["asm_spurious"] = MACHS[spurious]
    out["asm_pk03"] = np.array(
        [
            vf(CASE["asm"].section, m, "pk", speeds=np.linspace(0.3, 3.0, 55))
            for m in MACHS[spurious]
        ]
    )
    return out


# --------------------------------------------------------------------------------------------
# 3. The flutter mode, root loci, an independent k-method check
# --------------------------------------------------------------------------------------------


def in_vacuo(section: TypicalSection) -> np.ndarray:
    values = scipy.linalg.eigvals(section.stiffness_matrix(), section.mass_matrix())
    return np.sort(np.sqrt(np.abs(values.real)))


def pk_kmax(section: TypicalSection, low: float) -> float:
    return float(max(2.0, 1.5 * in_vacuo(section).max() / low))


def loci(mach: float) -> dict[str, Any]:
    sys_ = system(BASE)
    speeds = np.linspace(0.1, 3.2, 311)
    p_locus = st.p_root_locus(sys_.model(mach), speeds)
    pk_speeds = np.linspace(1.0, 3.2, 45)
    q = sys_.interpolant(mach, pk_kmax(BASE, 1.0))
    pk_locus = st.pk_root_locus(BASE, q, pk_speeds)
    first = p_locus.eigenvalues[0]
    structural = np.flatnonzero(first.imag > 0.05)
    return {"p": p_locus, "pk": pk_locus, "structural": structural, "mach": mach}


def kmethod_2dof() -> dict[str, float]:
    """Classical k (V-g) method, Theodorsen, pitch–plunge, g = 0, against the engine's p-k."""
    section = dataclasses.replace(BASE, flap=None, damping_ratio=0.0)
    mass, stiffness, mu = section.mass_matrix(), section.stiffness_matrix(), section.mass_ratio
    k = np.geomspace(0.05, 2.0, 4000)
    loads = THEODORSEN.loads(k, 0.0, section.geometry)
    lam = np.empty((k.size, 2))
    g = np.empty((k.size, 2))
    for i, (kk, qq) in enumerate(zip(k, loads, strict=True)):
        omega = scipy.linalg.eigvals(mass + qq / (np.pi * mu * kk**2), stiffness)
        order = np.argsort(omega.real)[::-1]
        omega = omega[order]
        lam[i] = 1.0 / np.sqrt(omega.real)
        g[i] = omega.imag / omega.real
    best = (np.inf, np.nan)
    for j in range(2):
        for i in np.flatnonzero(np.diff(np.sign(g[:, j])) != 0):
            t = g[i, j] / (g[i, j] - g[i + 1, j])
            kf = k[i] + t * (k[i + 1] - k[i])
            lf = lam[i, j] + t * (lam[i + 1, j] - lam[i, j])
            if g[i, j] > 0.0 > g[i + 1, j] and lf / kf < best[0]:
                best = (lf / kf, lf)
    pk = flutter(section, 0.0, "pk", THEODORSEN, speeds=np.linspace(0.5, 5.0, 181))
    p = flutter(section, 0.0, "p", THEODORSEN)
    three = flutter(BASE, 0.0, "pk", THEODORSEN, speeds=np.linspace(0.5, 5.0, 181))
    assert pk is not None and p is not None and three is not None
    return {
        "k_v": best[0],
        "k_w": best[1],
        "pk_v": pk.speed,
        "pk_w": pk.frequency_ratio,
        "p_v": p.speed,
        "three_pk_v": three.speed,
    }


def paper_point_growth() -> dict[str, float]:
    """aeroscale's flutter root (p-k, exact loads) at the paper's flutter points."""
    out = {}
    for name, mach, speed in (("full", 0.702, 2.441), ("gsm", 0.123, 2.579)):
        sys_ = system(BASE)
        q = sys_.interpolant(mach, pk_kmax(BASE, 1.0))
        locus = st.pk_root_locus(BASE, q, np.linspace(1.0, speed, 60))
        roots = locus.eigenvalues[-1]
        j = int(np.argmax(roots.real))
        out[name] = roots[j]
    return out


# --------------------------------------------------------------------------------------------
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
        ol = open_loop(replaced_case(model, method, section))
        assert ol.flutter is not None and ol.flutter.flutter is not None
        assert ol.divergence is not None
        f = ol.flutter.flutter
        row = dimensional(model, f.speed, f.frequency_ratio)
        row.update(
            vf=f.speed,
            mach=ol.flutter.aerodynamic_mach,
            vd=ol.divergence.speed,
            md=ol.divergence.aerodynamic_mach,
            mode=f.mode_shape,
            mu=section.mass_ratio,
        )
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
        row["matched"] = matched(
            lambda m, a=approx: vf(BASE, m, "p", approx=a, speeds=P_SPEEDS_FROM_1)[0],
            slope("full"),
        )
        out.append(row)
    pk = {"name": "p-k (exact loads, no RFA)", "fit_error": 0.0}
    for key, mach in (("gsm", 0.123), ("full", 0.702)):
        pk[key] = vf(BASE, mach, "pk")
    out.append(pk)
    return out


# --------------------------------------------------------------------------------------------
# 5. The ASM, damping and the flap-mode boundary
# --------------------------------------------------------------------------------------------


def asm_study() -> dict[str, Any]:
    s = CASE["asm"].section
    variants = [
        ("Table 1: μ = 20.241, ζ = 0.000333", s),
        ("μ = 25.6, ζ = 0.000333", dataclasses.replace(s, mass_ratio=25.6)),
        (
            "μ = 25.6, ζ = 0.002 (= full scale)",
            dataclasses.replace(s, mass_ratio=25.6, damping_ratio=0.002),
        ),
        ("μ = 20.241, ζ = 0.002", dataclasses.replace(s, damping_ratio=0.002)),
    ]
    rows = []
    for name, section in variants:
        ol = open_loop(replaced_case("asm", "p", section))
        assert ol.flutter is not None and ol.flutter.flutter is not None
        assert ol.divergence is not None
        f = ol.flutter.flutter
        row = dimensional("asm", f.speed, f.frequency_ratio)
        row.update(
            name=name,
            vf=f.speed,
            mach=ol.flutter.aerodynamic_mach,
            vd=ol.divergence.speed,
            md=ol.divergence.aerodynamic_mach,
        )
        rows.append(row)
    ratio_fixed = divergence(s, 0.702) / divergence(BASE, 0.702)
    return {
        "rows": rows,
        "ratio_fixed": ratio_fixed,
        "sqrt_mu": np.sqrt(20.241 / 25.6),
        "density_ratio": (1 + 0.2 * 0.702**2) ** 2.5,
        "mu_ratio": 25.6 / 20.241,
    }


def flap_onset(section: TypicalSection, mach: float) -> float:
    """Lowest V̄ ≥ 1 at which the flap branch (|Im λ| > 1.5) of the p method is unstable."""
    model = system(section).model(mach)

    def growth(v: float) -> float:
        roots = np.linalg.eigvals(model.system_matrix(v))
        return float(roots.real[np.abs(roots.imag) > 1.5].max())

    values = np.array([growth(v) for v in P_SPEEDS_FROM_1])
    i = np.flatnonzero(values > 0)
    if i.size == 0:
        return np.nan
    return float(brentq(growth, P_SPEEDS_FROM_1[i[0] - 1], P_SPEEDS_FROM_1[i[0]], xtol=1e-6))


@dataclasses.dataclass(frozen=True)
class LowSpeedRoot:
    speed: float
    frequency_ratio: float


def low_speed_instability(section: TypicalSection, mach: float) -> LowSpeedRoot | None:
    """The first sweep speed below V̄ = 1 with an unstable oscillatory p-method root."""
    speeds = P_SPEEDS[P_SPEEDS < 1.0]
    locus = st.p_root_locus(system(section).model(mach), speeds)
    roots = locus.eigenvalues
    bad = (roots.real > 0.0) & (roots.imag > st.OSCILLATORY)
    rows = np.flatnonzero(bad.any(axis=1))
    if rows.size == 0:
        return None
    i = int(rows[0])
    return LowSpeedRoot(float(speeds[i]), float(roots[i][bad[i]].imag.max()))


def flutter_is_flap(section: TypicalSection, mach: float, method: str, aero: Any) -> bool:
    speeds = P_SPEEDS if method == "p" else np.linspace(0.3, 3.0, 55)
    point = flutter(section, mach, method, aero, speeds=speeds)
    return point is not None and point.frequency_ratio > 1.5


def boundary(predicate: Callable[[float], bool], lo: float, hi: float) -> float:
    """ζ at which ``predicate`` turns False (True at lo, False at hi), by bisection."""
    assert predicate(lo) and not predicate(hi)
    for _ in range(24):
        mid = np.sqrt(lo * hi) if lo > 0 else hi / 64
        if predicate(mid):
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def damping_study() -> dict[str, Any]:
    s = BASE
    assert s.flap is not None
    c = np.diag(s.damping_matrix())
    w = np.array([s.plunge_frequency_ratio, 1.0, s.flap.frequency_ratio])
    modal = c / (2 * w * np.diag(s.mass_matrix()))  # ζ of each uncoupled mode
    out: dict[str, Any] = {"modal_zeta": modal}

    def flap_first(z: float, mach: float, method: str, aero: Any, mu: float = 25.6) -> bool:
        section = dataclasses.replace(s, damping_ratio=z, mass_ratio=mu)
        return flutter_is_flap(section, mach, method, aero)

    out["zeta0_p"] = flutter(dataclasses.replace(s, damping_ratio=0.0), 0.0, "p", THEODORSEN)
    out["zeta0_pk"] = flutter(
        dataclasses.replace(s, damping_ratio=0.0),
        0.0,
        "pk",
        THEODORSEN,
        speeds=np.linspace(0.3, 3, 55),
    )
    out["flap_p_M0"] = boundary(lambda z: flap_first(z, 0.0, "p", THEODORSEN), 0.0, 2e-3)
    out["flap_pk_M0"] = boundary(lambda z: flap_first(z, 0.0, "pk", THEODORSEN), 0.0, 2e-3)
    out["flap_M0702"] = flap_first(0.0, 0.702, "p", DLM)
    out["flap_onset_M0702"] = flap_onset(dataclasses.replace(s, damping_ratio=0.0), 0.702)
    out["flap_onset_asm"] = flap_onset(
        dataclasses.replace(s, damping_ratio=0.0, mass_ratio=20.241), 0.6076
    )
    out["bt_M0702"] = vf(dataclasses.replace(s, damping_ratio=0.0), 0.702, speeds=P_SPEEDS_FROM_1)
    out["bt_asm"] = vf(
        dataclasses.replace(s, damping_ratio=0.0, mass_ratio=20.241),
        0.6076,
        speeds=P_SPEEDS_FROM_1,
    )
    # Low-speed pitch-branch root of the RFA at M = 0.702 (k = ω/V̄ ≈ 10, far beyond k ≤ 1.3).
    # aeroscale does not report a root unstable from the bottom of the sweep as flutter (it
    # notes it), so the low-speed root is looked for on the locus itself.
    zero = low_speed_instability(dataclasses.replace(s, damping_ratio=0.0), 0.702)
    assert zero is not None
    out["spurious"] = zero

    def spurious(z: float) -> bool:
        return low_speed_instability(dataclasses.replace(s, damping_ratio=z), 0.702) is not None

    out["spurious_boundary"] = boundary(spurious, 0.0, 2e-3)
    rfa = system(s).rfa(0.702)
    k = np.array([1.3, 5.0, 1.0598 / 0.1])
    out["spurious_q22"] = (
        DLM.loads(k, 0.702, s.geometry)[:, 1, 1],
        rfa.evaluate(1j * k)[:, 1, 1],
        k,
    )
    out["asm_flap_first_zeta0"] = flap_first(0.0, 0.6076, "p", DLM, mu=20.241)
    return out


# --------------------------------------------------------------------------------------------
# Figures
# --------------------------------------------------------------------------------------------


def figure_mach(sweep: dict[str, np.ndarray], t2: dict[Any, Any], plunge: dict[str, Any]) -> str:
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(13, 7.4))
    m = sweep["mach"]
    ax.plot(
        m, sweep["base_p1_v"], "-o", color="C0", ms=4, label="flutter μ = 25.6 (full scale, GSM), p"
    )
    ax.plot(
        m, sweep["base_pk_v"], "--s", color="C0", ms=4, mfc="none", label="flutter μ = 25.6, p-k"
    )
    ax.plot(m, sweep["asm_p1_v"], "-o", color="C2", ms=4, label="flutter ASM (μ = 20.241), p")
    ax.plot(m, sweep["asm_pk_v"], "--s", color="C2", ms=4, mfc="none", label="flutter ASM, p-k")
    ax.plot(
        m,
        plunge["sweep"][:, 0],
        "-.",
        color="C3",
        lw=1.5,
        label="flutter μ = 25.6, ω_h/ω_α = 0.25/2π (§5.5), p",
    )
    ax.plot(m, sweep["base_div"], ":", color="C0", label="divergence μ = 25.6")
    ax.plot(m, sweep["asm_div"], ":", color="C2", label="divergence μ = 20.241")
    v = np.linspace(0.0, 4.0, 50)
    for model, at, text in (
        ("full", 2.75, "M = V/a: full scale, ASM"),
        ("gsm", 3.45, "M = V/a: GSM"),
    ):
        ax.plot(slope(model) * v, v, "-", color="0.45", lw=1)
        offset = (-128, -3) if model == "full" else (6, -4)
        ax.annotate(
            text,
            (slope(model) * at, at),
            xytext=offset,
            textcoords="offset points",
            fontsize=8,
            color="0.3",
        )
    for model, marker in (("full", "*"), ("gsm", "P")):
        p = PAPER[model]
        extra = " (= ASM)" if model == "full" else ""
        ax.plot(
            p["mf"], p["vf"], marker, color="C3", ms=14, label=f"paper V̄_F {LABEL[model]}{extra}"
        )
        ax.plot(
            p["vd"] * slope(model),
            p["vd"],
            marker,
            color="C1",
            ms=12,
            mfc="none",
            label=f"paper V̄_D {LABEL[model]}, at M = V̄_D ω_α b/a",
        )
    for key in (("full", "matched", "p"), ("gsm", "matched", "p"), ("asm", "matched", "p")):
        r = t2[key]
        ax.plot(
            r["mach"],
            r["vf"],
            "o",
            color="k",
            ms=8,
            mfc="none",
            label="aeroscale matched (p)" if key[0] == "asm" else None,
        )
    ax.set_xlim(0, 0.82)
    ax.set_ylim(1.8, 3.6)
    ax.set_xlabel("Mach number of the aerodynamics")
    ax.set_ylabel("V̄ = V/(ω_α b)")
    ax.set_title("Flutter and divergence speed at fixed Mach (dlm)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.11), ncol=2)
    bx.plot(m, sweep["base_p1_w"], "-o", color="C0", ms=4, label="μ = 25.6, p")
    bx.plot(m, sweep["base_pk_w"], "--s", color="C0", ms=4, mfc="none", label="μ = 25.6, p-k")
    bx.plot(m, sweep["asm_p1_w"], "-o", color="C2", ms=4, label="ASM, p")
    bx.plot(m, sweep["asm_pk_w"], "--s", color="C2", ms=4, mfc="none", label="ASM, p-k")
    bx.plot(m, plunge["sweep"][:, 1], "-.", color="C3", lw=1.5, label="ω_h/ω_α = 0.25/2π, p")
    for model, marker in (("full", "*"), ("gsm", "P")):
        p = PAPER[model]
        bx.plot(
            p["mf"],
            p["wf"] / 110.0,
            marker,
            color="C3",
            ms=14,
            label=f"paper {LABEL[model]}: printed value as rad/s, ω_α = 110",
        )
        bx.plot(
            p["mf"],
            2 * np.pi * p["wf"] / 660.0,
            marker,
            color="C4",
            ms=12,
            mfc="none",
            label=f"paper {LABEL[model]}: as Hz with the ASM's ω_α = 660",
        )
    bx.set_xlabel("Mach number of the aerodynamics")
    bx.set_ylabel("ω_F/ω_α")
    bx.set_title(
        "Flutter frequency (read as Hz with ω_α = 110: 2.68 and 3.19, off scale)", fontsize=10
    )
    bx.grid(alpha=0.3)
    bx.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.11), ncol=2)
    fig.tight_layout()
    name = "presente2001_flutter_vs_mach.png"
    fig.savefig(FIGURES / name, dpi=130)
    plt.close(fig)
    return name


def figure_locus(lc: dict[str, Any], flutter_point: Any) -> str:
    p, pk, cols = lc["p"], lc["pk"], lc["structural"]
    fig = plt.figure(figsize=(12, 5.4))
    ax = fig.add_subplot(1, 2, 1)
    ev = p.eigenvalues
    sc = None
    for j in range(ev.shape[1]):
        branch = ev[:, j]
        keep = branch.imag >= -1e-9
        sc = ax.scatter(
            branch.real[keep],
            branch.imag[keep],
            c=p.speeds[keep],
            s=5,
            cmap="viridis",
            vmin=0.1,
            vmax=3.2,
        )
    ax.plot(
        0,
        flutter_point.frequency_ratio,
        "r*",
        ms=14,
        label=f"flutter V̄ = {flutter_point.speed:.4f}, ω/ω_α = {flutter_point.frequency_ratio:.4f}",
    )
    for w in in_vacuo(BASE):
        ax.plot(0, w, "k+", ms=10)
    ax.axvline(0, color="k", lw=0.7)
    ax.set_xlim(-1.2, 0.15)
    ax.set_ylim(-0.05, 2.5)
    ax.set_xlabel("Re λ (t̄ units)")
    ax.set_ylabel("Im λ = ω/ω_α")
    ax.set_title(f"Open-loop root locus, full scale, M = {lc['mach']:.4f} (matched), p method")
    ax.legend(fontsize=8, loc="upper left")
    fig.colorbar(sc, ax=ax, label="V̄")
    bx = fig.add_subplot(2, 2, 2)
    cx = fig.add_subplot(2, 2, 4)
    names = ["plunge branch", "pitch branch", "flap branch"]
    order = cols[np.argsort(ev[0, cols].imag)]
    for n, j in enumerate(order):
        branch = ev[:, j]
        bx.plot(p.speeds, branch.real, color=f"C{n}", label=f"{names[n]} (p)")
        cx.plot(p.speeds, np.abs(branch.imag), color=f"C{n}")
        bx.plot(
            pk.speeds,
            pk.eigenvalues[:, n].real,
            "o",
            color=f"C{n}",
            ms=3,
            mfc="none",
            label=f"{names[n]} (p-k)",
        )
        cx.plot(pk.speeds, np.abs(pk.eigenvalues[:, n].imag), "o", color=f"C{n}", ms=3, mfc="none")
    for axis in (bx, cx):
        axis.axvline(flutter_point.speed, color="r", lw=0.8)
        axis.axvline(2.441, color="C3", lw=0.8, ls="--")
        axis.grid(alpha=0.3)
    bx.axhline(0, color="k", lw=0.7)
    bx.set_ylim(-0.35, 0.1)
    bx.set_ylabel("Re λ")
    bx.legend(fontsize=7, ncol=2)
    bx.set_title("red: aeroscale flutter; dashed: paper V̄_F = 2.441")
    cx.set_xlabel("V̄")
    cx.set_ylabel("ω/ω_α")
    fig.tight_layout()
    name = "presente2001_root_locus_full_scale.png"
    fig.savefig(FIGURES / name, dpi=130)
    plt.close(fig)
    return name


def figure_readings(fits: list[dict[str, Any]], rds: list[dict[str, Any]]) -> str:
    fig, ax = plt.subplots(figsize=(8, 6.6))
    for n, fit in enumerate(fits):
        fam = fit["family"]
        ax.plot(fam[:, 1], fam[:, 2], "-", color=f"C{n}", label=f"{fit['name']} varied alone")
        ax.plot(fit["gsm"][0], fit["full"][0], "o", color=f"C{n}", ms=6)
    for number, r in enumerate(rds):
        g, f = r["gsm"][0], r["full"][0]
        if np.isfinite(g) and np.isfinite(f) and 2.3 < g < 2.8 and 2.15 < f < 2.65 and number:
            ax.plot(g, f, "x", color="0.3", ms=6)
            ax.annotate(str(number), (g, f), xytext=(3, 3), textcoords="offset points", fontsize=7)
    ax.plot(
        PAPER["gsm"]["vf"],
        PAPER["full"]["vf"],
        "*",
        color="C3",
        ms=18,
        mfc="none",
        mew=1.5,
        label="paper (2.579, 2.441)",
    )
    base = rds[0]
    ax.plot(base["gsm"][0], base["full"][0], "ks", ms=8, label="Table 1 as written")
    ax.axvline(PAPER["gsm"]["vf"], color="C3", lw=0.6, ls="--")
    ax.axhline(PAPER["full"]["vf"], color="C3", lw=0.6, ls="--")
    ax.set_xlim(2.3, 2.8)
    ax.set_ylim(2.15, 2.65)
    ax.set_xlabel("V̄_F at M = 0.123 (GSM)")
    ax.set_ylabel("V̄_F at M = 0.702 (full scale)")
    ax.set_title("One parameter at a time (p, dlm); × n: reading n of §5.3")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    name = "presente2001_readings.png"
    fig.savefig(FIGURES / name, dpi=130)
    plt.close(fig)
    return name


# --------------------------------------------------------------------------------------------
# Main
# --------------------------------------------------------------------------------------------


def main() -> int:
    t0 = time.perf_counter()
    FIGURES.mkdir(parents=True, exist_ok=True)
    timings = {}

    def timed(name: str, fn: Callable[[], Any]) -> Any:
        t = time.perf_counter()
        value = fn()
        timings[name] = time.perf_counter() - t
        print(f"{name}: {timings[name]:.1f} s", file=sys.stderr)
        return value

    results: dict[str, Any] = {}
    results["t2"] = timed("table 2", table2)
    results["sweep"] = timed("mach sweep", mach_sweep)
    fs_mach = results["t2"][("full", "matched", "p")]["mach"]
    results["loci"] = timed("root loci", lambda: loci(fs_mach))
    results["fs_point"] = flutter(BASE, fs_mach, "p")
    results["fs_pk_point"] = flutter(BASE, fs_mach, "pk")
    results["kmethod"] = timed("k method", kmethod_2dof)
    results["growth"] = timed("paper points", paper_point_growth)
    results["sens"] = timed("sensitivities", sensitivities)
    results["readings"] = timed("readings", readings)
    results["fits"] = timed("fits", one_parameter_fits)
    results["plunge"] = timed("plunge reading", plunge_study)
    results["rfa"] = timed("rfa", rfa_study)
    results["asm"] = timed("asm", asm_study)
    results["damping"] = timed("damping", damping_study)
    results["vacuo"] = in_vacuo(BASE)
    results["fig_mach"] = figure_mach(results["sweep"], results["t2"], results["plunge"])
    results["fig_locus"] = figure_locus(results["loci"], results["fs_point"])
    results["fig_readings"] = figure_readings(results["fits"], results["readings"])
    results["runtime"] = time.perf_counter() - t0
    DOC.write_text(render(results), encoding="utf-8")
    print(f"wrote {DOC.relative_to(ROOT)} in {results['runtime']:.0f} s", file=sys.stderr)
    if CHECKS:
        print("statements no longer supported by the numbers:", file=sys.stderr)
        for c in CHECKS:
            print(f"  - {c}", file=sys.stderr)
        return 1
    return 0


def f(x: float, n: int = 4) -> str:
    return "—" if x is None or not np.isfinite(x) else f"{x:.{n}f}"


def d(x: float, ref: float, n: int = 1) -> str:
    return f"{pct(x, ref):+.{n}f} %"


def shape(mode: np.ndarray) -> str:
    parts = []
    for name, c in zip(("ξ", "α", "β"), mode, strict=False):
        parts.append(f"{name} {abs(c):.3f}∠{np.degrees(np.angle(c)):+.0f}°")
    return ", ".join(parts)


def render(r: dict[str, Any]) -> str:
    t2, sw, dm, asm, pl = r["t2"], r["sweep"], r["damping"], r["asm"], r["plunge"]
    fm, fk = t2[("full", "matched", "p")], t2[("full", "matched", "pk")]
    ff, ffk = t2[("full", "fixed", "p")], t2[("full", "fixed", "pk")]
    gm, gk = t2[("gsm", "matched", "p")], t2[("gsm", "matched", "pk")]
    gf, gfk = t2[("gsm", "fixed", "p")], t2[("gsm", "fixed", "pk")]
    am = t2[("asm", "matched", "p")]
    pf, pg, pa = t2[("full", "paper")], t2[("gsm", "paper")], t2[("asm", "paper")]
    rf, rfk = pl["rows"][("full", "p", None)], pl["rows"][("full", "pk", None)]
    rg, rgk = pl["rows"][("gsm", "p", None)], pl["rows"][("gsm", "pk", None)]
    ra25, ra = pl["rows"][("asm", "p", 25.6)], pl["rows"][("asm", "p", None)]
    km = r["kmethod"]
    rds = r["readings"]
    base_reading = rds[0]
    noflap = next(x for x in rds if x["name"].startswith("no flap"))
    coarse = next(x for x in rds if x["name"].startswith("dlm without"))
    rfa = r["rfa"]
    rfa_gsm = [x["gsm_bt"][0] for x in rfa if "gsm_bt" in x]
    p_vs_pk_gsm = pct(gf["vf"], gfk["vf"])
    p_vs_pk_full = pct(ff["vf"], ffk["vf"])
    m0, m0_pk = float(sw["base_p_v"][0]), float(sw["base_pk_v"][0])
    theod = km["three_pk_v"]
    growth = r["growth"]
    fits = {x["name"]: x for x in r["fits"]}
    ratio_paper = PAPER["full"]["vf"] / PAPER["gsm"]["vf"]
    ratio_p, ratio_pk = ff["vf"] / gf["vf"], ffk["vf"] / gfk["vf"]
    gsm_over_full = PAPER["gsm"]["vf"] / PAPER["full"]["vf"]
    vac = r["vacuo"]
    fs_pk = r["fs_pk_point"]
    branch = ["plunge", "pitch", "flap"][fs_pk.mode]
    flap_ratio = abs(fm["mode"][2]) / abs(fm["mode"][1])
    flap_sens = max(
        abs(x[k])
        for x in r["sens"]
        if x["name"] in ("c_β", "x_β", "r_β²", "ω_β/ω_α")
        for k in ("gsm", "full")
    )
    plat = pl["plateau"]
    low = plat[plat[:, 0] <= 0.0625 + 1e-9]
    hz660 = {m: 2 * np.pi * PAPER[m]["wf"] / 660.0 for m in PAPER}
    damp_rad = next(x for x in rds if "rad/s]" in x["name"])

    def close(x: dict[str, Any], tol: float = 1.0) -> bool:
        return (
            abs(pct(x["gsm"][0], 2.579)) < tol
            and abs(pct(x["full"][0], 2.441)) < tol
            and abs(pct(x["vd_full"], 2.636)) < 0.1
        )

    matches = [n for n, x in enumerate(rds) if close(x)]
    worst = max(
        abs(pct(rf["vf"], 2.441)),
        abs(pct(rg["vf"], 2.579)),
        abs(pct(rfk["vf"], 2.441)),
        abs(pct(rgk["vf"], 2.579)),
    )

    # --- statements the text makes, checked against the numbers ---
    check(abs(pct(fm["vd"], 2.636)) < 0.05, "V̄_D full scale reproduces to < 0.05 %")
    check(abs(pct(gm["vd"], 3.244)) < 0.05, "V̄_D GSM reproduces to < 0.05 %")
    check(abs(pct(ff["vd"], 2.636)) > 3, "V̄_D at M = 0.702 does not reproduce")
    check(pct(fm["vf"], 2.441) < -4 and pct(gm["vf"], 2.579) < -4, "flutter ≈ 5 % low")
    check(abs(p_vs_pk_gsm) < 0.2 and abs(p_vs_pk_full) < 0.6, "p vs p-k small")
    check(abs(pct(noflap["gsm"][0], base_reading["gsm"][0])) < 0.2, "flap does not matter")
    check(flap_sens < 0.02, "flap parameters move V̄_F < 0.02 % per step")
    check(abs(km["k_v"] - km["pk_v"]) < 1e-4, "k method = p-k")
    check(max(rfa_gsm) < 2.579 * 0.96, "no RFA variant closes the GSM gap")
    check(abs(pct(m0, theod)) < 0.2, "dlm at M = 0 = Theodorsen")
    check(
        all(rds[n]["group"] == "ω_h" for n in matches) and len(matches) == 2,
        "only the two ω_h readings reproduce both flutter speeds and divergence",
    )
    check(
        abs(pct(rf["vf"], 2.441)) < 0.2 and abs(pct(rg["vf"], 2.579)) < 0.2,
        "the plunge reading reproduces both matched flutter speeds to 0.2 %",
    )
    check(abs(pct(rf["mach"], 0.702)) < 0.2 and abs(pct(rg["mach"], 0.123)) < 1, "and M_F")
    check(abs(pct(rg["w_rads"], 55.84)) < 2, "GSM ω_F (rad/s) within 2 % under the reading")
    check(pct(rf["w_rads"], 46.89) < -10, "full-scale ω_F contradicts the reading")
    check(np.ptp(low[:, 1]) / low[0, 1] < 0.005, "V̄_F flat in ω_h/ω_α below 0.0625")
    check(abs(asm["ratio_fixed"] - asm["sqrt_mu"]) < 1e-9, "V̄_D ∝ √μ at fixed M")
    check(
        dm["flap_onset_M0702"] > dm["bt_M0702"][0] and dm["flap_onset_asm"] > dm["bt_asm"][0],
        "flap branch not first at M = 0.702 and at the ASM point, ζ = 0",
    )

    L: list[str] = []
    a = L.append
    a("# Validation: Presente & Friedmann, open-loop results (Tables 1–2)")
    a("")
    a(f"> **Generated** by `{COMMAND}` (one command, {r['runtime']:.0f} s on this machine).")
    a("> Every number and figure in this file is computed by that script; change the script, not")
    a("> this file. The cases `cases/presente2001/{full_scale,gsm,asm}.toml` (dlm + Roger,")
    a('> `mach = "matched"`) and `incompressible.toml` (Theodorsen) are used **unchanged**. Every')
    a("> alternative reading of the paper below is a modified copy of the section, or a wrapper")
    a("> around the loads, made inside the script to explain a difference. aeroscale's defaults")
    a("> stay the paper's parameters as printed (docs/architecture.md §7: never tune to a")
    a("> published number).")
    a("")
    a("Paper: E. Presente and P. P. Friedmann, *Active Control of Flutter in Compressible Flow and")
    a("Its Aeroelastic Scaling* (Table 1: parameters; Table 2: open-loop results; text: a = −0.2,")
    a("c_β = 0.8, x_α = 0.2, x_β = −0.008, r_α² = 0.25, r_β² = 0.036, ω_h/ω_α = 0.25,")
    a("ω_β/ω_α = 2, ζ = 0.002, μ = 25.6, b = 35 in, ω_α = 110 rad/s, DLM + Roger with lags 0.025,")
    a("0.15, 0.6, 1.2 on 0 ≤ k ≤ 1.3). Eigenvalues are in t̄ = ω_α t units, V̄ = V/(ω_α b),")
    a(f"ISA sea level (a = {CASE['full'].scales.speed_of_sound:.3f} m/s).")
    a("")
    a("## 1. Summary")
    a("")
    a("| Published (Table 2) | aeroscale, Table 1 as printed | Verdict |")
    a("|---|---|---|")
    a(
        f"| V̄_D full scale 2.636 | {f(fm['vd'])} at M_D = {f(fm['md'], 3)} (matched) | "
        f"**reproduced**, {d(fm['vd'], 2.636, 2)}. At M = 0.702 it would be {f(ff['vd'])} "
        f"({d(ff['vd'], 2.636)}): the paper's V̄_D is a matched-point divergence. |"
    )
    a(
        f"| V̄_D GSM 3.244 | {f(gm['vd'])} at M_D = {f(gm['md'], 3)} | **reproduced**, "
        f"{d(gm['vd'], 3.244, 2)} |"
    )
    a(
        f"| V_F 783.2 / 137.9 ft/s, M_F 0.702 / 0.123 | from the paper's own V̄_F: "
        f"{pf['v_check']:.1f} / {pg['v_check']:.1f} ft/s, M {pf['m_check']:.4f} / "
        f"{pg['m_check']:.4f} | **consistent**: V = V̄ ω_α b, M = V/a at ISA sea level. These "
        "columns carry no information beyond V̄_F. |"
    )
    a(
        f"| V̄_F full scale 2.441 at M_F = 0.702 | {f(fm['vf'])} p / {f(fk['vf'])} p-k, matched at "
        f"M = {f(fm['mach'], 3)}; {f(ff['vf'])} / {f(ffk['vf'])} at M = 0.702 | **not reproduced** "
        f"as printed ({d(fm['vf'], 2.441)}); **reproduced** with ω_h/ω_α = 0.25/2π: "
        f"{f(rf['vf'])} / {f(rfk['vf'])} at M = {f(rf['mach'], 4)} ({d(rf['vf'], 2.441, 2)}) |"
    )
    a(
        f"| V̄_F GSM 2.579 at M_F = 0.123 | {f(gm['vf'])} / {f(gk['vf'])} matched at "
        f"M = {f(gm['mach'], 3)} | **not reproduced** as printed ({d(gm['vf'], 2.579)}); "
        f"**reproduced** with ω_h/ω_α = 0.25/2π: {f(rg['vf'])} / {f(rgk['vf'])} at "
        f"M = {f(rg['mach'], 4)} ({d(rg['vf'], 2.579, 2)}) |"
    )
    a(
        f'| ω_F 46.89 / 55.84 "Hz" | {fm["ratio"]:.4f} / {gm["ratio"]:.4f} ω_α = '
        f"{fm['w_rads']:.2f} / {gm['w_rads']:.2f} rad/s | **not Hz** with ω_α = 110 "
        f"({pf['ratio_hz']:.2f}, {pg['ratio_hz']:.2f} ω_α: no mode there). As rad/s "
        f"({pf['ratio_rad']:.4f} / {pg['ratio_rad']:.4f} ω_α): {d(fm['ratio'], pf['ratio_rad'])} / "
        f"{d(gm['ratio'], pg['ratio_rad'])} as printed; {d(rf['ratio'], pf['ratio_rad'])} / "
        f"{d(rg['ratio'], pg['ratio_rad'])} with ω_h/ω_α = 0.25/2π. No reading fits both (§4). |"
    )
    a(
        f"| ASM row = full-scale row | Table 1 ASM (μ = 20.241): V̄_F {f(am['vf'])}, "
        f"V̄_D {f(am['vd'])}; with μ = 25.6: V̄_F {f(asm['rows'][1]['vf'])}, "
        f"V̄_D {f(asm['rows'][1]['vd'])} | **reproduced only with μ = 25.6**, contradicting "
        "Table 1 (25.6/20.241 is an isentropic density ratio that has no place in μ); its ω_F "
        "should be 6× the full scale's (§6) |"
    )
    a(
        f"| GSM flutters at a higher V̄ than full scale: 2.579/2.441 = {gsm_over_full:.4f} | "
        f"{gm['vf'] / fm['vf']:.4f} (p), {gk['vf'] / fk['vf']:.4f} (p-k); "
        f"{rg['vf'] / rf['vf']:.4f} with ω_h/ω_α = 0.25/2π | **the scaling conclusion "
        "reproduces**: a geometrically scaled model flies at a lower Mach and misses the full "
        "scale's V̄_F |"
    )
    a("")
    a("**The flutter gap, as printed.** aeroscale's flutter speeds are about 5 % below the")
    a(
        f"paper's at both Mach numbers ({d(gf['vf'], 2.579)} at M = 0.123, {d(ff['vf'], 2.441)} "
        "at M = 0.702, p method) while divergence agrees to 4 digits. It is not "
        f"compressibility (the GSM is practically incompressible: Theodorsen {f(theod)}, dlm at "
        f"M = 0 {f(m0)}), not the RFA (p against p-k: {p_vs_pk_gsm:+.2f} % at M = 0.123, "
        f"{p_vs_pk_full:+.2f} % at M = 0.702), not the flutter solver (an independent k-method "
        f"gives the p-k speed to {abs(km['k_v'] - km['pk_v']):.0e}), not the flap (without it "
        f"V̄_F changes by {pct(noflap['gsm'][0], base_reading['gsm'][0]):+.2f} %). At the "
        f"paper's flutter points aeroscale's flutter root is well inside the unstable half plane "
        f"(σ/ω = {growth['full'].real / growth['full'].imag:+.3f} at M = 0.702, V̄ = 2.441; "
        f"{growth['gsm'].real / growth['gsm'].imag:+.3f} at M = 0.123, V̄ = 2.579)."
    )
    a("")
    a(
        "**One reading reproduces both flutter speeds without touching divergence: a plunge "
        "frequency ratio of 0.25/2π = 0.0398** instead of 0.25 — what one gets if ω_h = 0.25 ω_α "
        "is formed with ω_α in Hz (17.5) and then used as rad/s against ω_α = 110 rad/s. "
        f"Matched: full scale V̄_F = {f(rf['vf'])} at M = {f(rf['mach'], 4)} "
        f"(V_F = {rf['v_fts']:.1f} ft/s; paper 2.441, 0.702, 783.2), GSM {f(rg['vf'])} at "
        f"M = {f(rg['mach'], 4)} ({rg['v_fts']:.1f} ft/s; paper 2.579, 0.123, 137.9); p-k "
        f"{f(rfk['vf'])} and {f(rgk['vf'])}; V̄_D unchanged (divergence does not involve the "
        "plunge spring). It also gives the GSM's ω_F = 55.84 (as rad/s) to "
        f"{d(rg['w_rads'], 55.84)}. Two things stop it from being a proof: (i) V̄_F is flat in "
        f"ω_h/ω_α below ≈ 0.06 (GSM {low[:, 1].min():.4f}–{low[:, 1].max():.4f}, full scale "
        f"{low[:, 3].min():.4f}–{low[:, 3].max():.4f} for 0 ≤ ω_h/ω_α ≤ 0.0625), so the paper's "
        'speeds say "the plunge spring is almost absent", not "÷2π" (0.25² = 0.0625 fits as '
        f"well); (ii) the full scale's ω_F then comes out {rf['w_rads']:.2f} rad/s against the "
        f"printed 46.89 ({d(rf['w_rads'], 46.89)}), where the printed parameters give "
        f"{fm['w_rads']:.2f} ({d(fm['w_rads'], 46.89)}). The full-scale ω_F is the entry Table 2 "
        "repeats, digit for digit, for an ASM whose ω_α is six times larger, so it is the least "
        f"trustworthy number of the table. Of the {len(rds) - 1} readings tried (§5.3), only the "
        "two plunge readings reproduce both speeds within 1 % with V̄_D intact."
    )
    a("")
    a(
        "**Most likely cause of the flutter difference:** the paper's computation had (almost) no "
        "plunge stiffness — plausibly ω_h/ω_α = 0.25/2π from a Hz/rad s⁻¹ slip, the kind of slip "
        'Table 2\'s "Hz" column shows. For it: it is the only single change found that raises '
        "both flutter speeds by the observed 5–6 % at once while keeping both divergence speeds "
        "(which cannot see the plunge spring), and it lands the GSM frequency; every alternative "
        "with a physical reading (signs, axes, flap data, damping models, frequency basis, load "
        "normalisation, RFA, lattice) misses by more than 1 %. Against it: the full-scale ω_F, "
        f"which the printed parameters match to {d(ffk['ratio'], pf['ratio_rad'])} at M = 0.702 "
        f"(so also the GSM/full-scale frequency ratio, {55.84 / 46.89:.3f} printed against "
        f"{rg['ratio'] / rf['ratio']:.3f}), and the physics: ω_h/ω_α = 0.04 would be odd for the "
        "executive-jet wing described (ω_h = 0.7 Hz against ω_α = 17.5 Hz). aeroscale keeps "
        "0.25 as printed; the reading is reported, not adopted."
    )
    a("")

    # ---------------------------------------------------------------- 2. table
    a("## 2. Table 2 against aeroscale (parameters as printed)")
    a("")
    a('"matched": flutter (divergence) found where the aerodynamics\' Mach equals V/a (the')
    a('cases as they are). "at M": aerodynamics at the paper\'s stated flutter Mach, V̄ free (so')
    a("V/a differs from that M). p: eigenvalues of the Roger state space; p-k: exact dlm loads")
    a("(swept from V̄ = 1, see §8). Percentages are against the paper.")
    a("")
    for model in ("full", "gsm", "asm"):
        case = CASE[model]
        w_a = case.scales.pitch_frequency
        pp = t2[(model, "paper")]
        a(
            f"**{LABEL[model]}** (b = {case.scales.semichord / 0.0254:.4f} in, ω_α = {w_a:g} rad/s,"
            f" μ = {case.section.mass_ratio:g}, ζ = {case.section.damping_ratio:g})"
        )
        a("")
        a(
            "| source | M of loads | V̄_F | V_F ft/s (m/s) | ω_F rad/s (Hz) | ω_F/ω_α | k_F | "
            "V_F/a | V̄_D (M_D) |"
        )
        a("|---|---|---|---|---|---|---|---|---|")
        a(
            f"| paper | {pp['mf']:.3f} | {pp['vf']:.3f} | {pp['v_fts']:.1f} ({pp['v_ms']:.1f}) | "
            f'printed {pp["wf"]:.2f} "Hz" | {pp["ratio_rad"]:.4f} if rad/s, '
            f"{pp['ratio_hz']:.4f} if Hz | {pp['ratio_rad'] / pp['vf']:.4f} if rad/s | "
            f"{pp['mf']:.3f} | {pp['vd']:.3f} ({pp['md']:.3f} if matched) |"
        )
        for kind, label in (("matched", "matched"), ("fixed", f"at M = {pp['mf']:.3f}")):
            for method in ("p", "pk"):
                x = t2[(model, kind, method)]
                a(
                    f"| aeroscale {label}, {'p' if method == 'p' else 'p-k'} | {x['mach']:.4f} | "
                    f"{x['vf']:.4f} ({d(x['vf'], pp['vf'])}) | "
                    f"{x['v_fts']:.1f} ({x['v_ms']:.1f}) | "
                    f"{x['w_rads']:.2f} ({x['w_hz']:.2f}) | {x['ratio']:.4f} | {x['k']:.4f} | "
                    f"{x['flight_mach']:.4f} | {x['vd']:.4f} ({x['md']:.4f}) "
                    f"{d(x['vd'], pp['vd'], 2)} |"
                )
        a("")
    a(
        f"Matched p-k costs {fk['seconds']:.1f} s per model against {fm['seconds']:.2f} s for p "
        "(a new dlm table at every iterate)."
    )
    a("")

    # ---------------------------------------------------------------- 3. figures
    a("## 3. Flutter speed against Mach, and the root locus")
    a("")
    a(f"![V̄_F and V̄_D against Mach](figures/{r['fig_mach']})")
    a("")
    a("Fixed-Mach sweeps, M = 0 … 0.8 (dlm). Full scale and GSM have identical nondimensional")
    a("parameters, so they share one V̄_F(M) curve; only their matched-point lines M = V̄ ω_α b/a")
    a(
        f"differ (slopes {slope('full'):.5f} and {slope('gsm'):.5f}); the ASM's line is the full "
        "scale's (same ω_α b). The matched point is where a curve meets its line. The paper's "
        "flutter points (filled) lie ≈ 5 % above the blue curve at both ends and on the red "
        "dash-dotted one (ω_h/ω_α = 0.25/2π); its V̄_D points (open) lie on aeroscale's "
        "divergence curve where it meets the line."
    )
    a("")
    L.append("| M | " + " | ".join(f"{m:.2f}" for m in sw["mach"][::2]) + " |")
    L.append("|---|" + "---|" * len(sw["mach"][::2]))
    series = (
        (sw["base_p1_v"], "V̄_F p (μ = 25.6)"),
        (sw["base_pk_v"], "V̄_F p-k"),
        (sw["base_p1_w"], "ω_F/ω_α p"),
        (sw["base_div"], "V̄_D"),
        (pl["sweep"][:, 0], "V̄_F p, ω_h/ω_α = 0.25/2π"),
        (pl["sweep"][:, 1], "ω_F/ω_α p, ω_h/ω_α = 0.25/2π"),
        (sw["asm_p1_v"], "V̄_F p, ASM"),
        (sw["asm_pk_v"], "V̄_F p-k, ASM"),
        (sw["asm_div"], "V̄_D, ASM"),
    )
    for values, label in series:
        L.append(f"| {label} | " + " | ".join(f"{v:.4f}" for v in values[::2]) + " |")
    a("")
    a(
        f"Compressibility lowers V̄_F from M = 0.123 to 0.702 by {-pct(ratio_p, 1):.2f} % (p) and "
        f"{-pct(ratio_pk, 1):.2f} % (p-k) as printed, by {-pct(rf['vf'] / rg['vf'], 1):.2f} % with "
        f"ω_h/ω_α = 0.25/2π (matched points), and by {-pct(ratio_paper, 1):.2f} % in the paper."
    )
    bad = sw["asm_p_v"] < 1
    spur = ", ".join(
        f"M = {m:.2f}: V̄ = {v:.3f}, ω/ω_α = {w:.3f}"
        for m, v, w in zip(sw["asm_spurious"], sw["asm_p_v"][bad], sw["asm_p_w"][bad], strict=True)
    )
    pk03 = ", ".join(f"{v:.4f}" for v, _ in sw["asm_pk03"])
    if spur:
        a(
            f"The p curves sweep from V̄ = 1: over the cases' sweep [0.1, 5] the ASM "
            f"(ζ = 0.000333) has low-speed roots at high Mach ({spur}), at k = ω/V̄ far beyond "
            f"the fit's k ≤ 1.3; with the exact loads (p-k from V̄ = 0.3) there are none, the "
            f"first crossing is the bending–torsion one ({pk03}). They are RFA artifacts (§7)."
        )
    a("")
    a(f"![Root locus, full scale, matched Mach](figures/{r['fig_locus']})")
    a("")
    fp = r["fs_point"]
    a(
        f"Open loop, full scale at its matched Mach M = {fm['mach']:.4f}, p method, V̄ = 0.1 … 3.2 "
        f"(left; + marks the still-air frequencies {vac[0]:.4f}, {vac[1]:.4f}, {vac[2]:.4f} ω_α "
        "of M̄, K̄; lag roots and, beyond V̄_D at this Mach, the divergence root lie on the real "
        "axis) and the three structural branches against V̄ (right; circles: p-k with exact "
        f"loads). The unstable root is the **{branch} branch** (it starts at {vac[fs_pk.mode]:.4f} "
        "ω_α); its frequency rises while the pitch branch's falls, and it crosses at "
        f"V̄_F = {fp.speed:.4f}, ω_F = {fp.frequency_ratio:.4f} ω_α (k_F = "
        f"{fp.reduced_frequency:.4f}). Flutter mode (largest component 1): {shape(fp.mode_shape)}"
        f" — classical plunge–pitch (bending–torsion) flutter; the flap moves {flap_ratio:.3f} "
        f"of the pitch amplitude. At the GSM point: {shape(gm['mode'])}. With "
        f"ω_h/ω_α = 0.25/2π: full scale {shape(rf['mode'])}, GSM {shape(rg['mode'])}."
    )
    a("")

    # ---------------------------------------------------------------- 4. frequency
    a('## 4. The flutter frequency and its "Hz" label')
    a("")
    a(
        "| model | printed | as rad/s (ω_α of the row) | as Hz (ω_α of the row) | as Hz with "
        "ω_α = 660 | aeroscale as printed, matched p (p-k) | ω_h/ω_α = 0.25/2π, matched p |"
    )
    a("|---|---|---|---|---|---|---|")
    reading_rows = {"full": rf, "gsm": rg, "asm": ra}
    for model in ("full", "gsm", "asm"):
        pp = t2[(model, "paper")]
        x, y = t2[(model, "matched", "p")], t2[(model, "matched", "pk")]
        a(
            f"| {LABEL[model]} (ω_α = {CASE[model].scales.pitch_frequency:g} rad/s) | "
            f"{pp['wf']:.2f} | {pp['ratio_rad']:.4f} ω_α | {pp['ratio_hz']:.4f} ω_α | "
            f"{hz660[model]:.4f} ω_α | {x['ratio']:.4f} ({y['ratio']:.4f}) ω_α | "
            f"{reading_rows[model]['ratio']:.4f} ω_α"
            + (f" (μ = 25.6: {ra25['ratio']:.4f})" if model == "asm" else "")
            + " |"
        )
    a("")
    a(
        f"* Read as Hz, full scale and GSM would flutter at {pf['ratio_hz']:.2f} and "
        f"{pg['ratio_hz']:.2f} ω_α, above every still-air mode (the highest, the flap, is "
        f"{vac[-1]:.3f}) and above the flap branch at flutter; no root of the model is there. "
        f"Read as rad/s they are {pf['ratio_rad']:.3f} and {pg['ratio_rad']:.3f} ω_α, in the "
        'bending–torsion range: the label "Hz" is a slip for these two rows.'
    )
    a(
        "* The ASM (ω_α = 660 rad/s) flutters, if similar, at the full scale's ω_F/ω_α, i.e. "
        f"at six times its dimensional frequency ({6 * 46.89:.1f} rad/s if the full-scale "
        "46.89 is rad/s). "
        "The identical 46.89 is not that. Read as Hz it is "
        f"{pa['ratio_hz']:.4f} ω_α,ASM, near the full scale's {pf['ratio_rad']:.4f} only because "
        f"660/2π = {660 / (2 * np.pi):.2f} ≈ 110; the column is not in one unit throughout."
    )
    a(
        "* Against the two plausible readings: as printed, aeroscale (matched) is "
        f"{d(fm['ratio'], pf['ratio_rad'])} "
        f"(full scale) and {d(gm['ratio'], pg['ratio_rad'])} (GSM) from the rad/s values; with "
        f"ω_h/ω_α = 0.25/2π, {d(rf['ratio'], pf['ratio_rad'])} and "
        f"{d(rg['ratio'], pg['ratio_rad'])}. At the paper's Mach 0.702 the printed parameters "
        f"give {ff['ratio']:.4f} (p) and {ffk['ratio']:.4f} (p-k) for full scale, "
        f"{d(ff['ratio'], pf['ratio_rad'])} and {d(ffk['ratio'], pf['ratio_rad'])}: the printed "
        "full-scale ω_F agrees with Table 1 as printed, the GSM's with the plunge reading. "
        "The unit-free ratio GSM/full scale is "
        f"{55.84 / 46.89:.4f} in the paper, {gm['ratio'] / fm['ratio']:.4f} (p) and "
        f"{gk['ratio'] / fk['ratio']:.4f} (p-k) as printed, {rg['ratio'] / rf['ratio']:.4f} with "
        "the plunge reading: no reading reproduces both frequencies, and the full-scale entry, the "
        "one duplicated into the ASM row, is the one that disagrees with the reading that fits "
        "every speed."
    )
    a("")

    # ---------------------------------------------------------------- 5. gap
    a("## 5. The flutter-speed gap")
    a("")
    a("### 5.1 What it is not")
    a("")
    a(
        f"* **Compressibility.** V̄_F at M = 0 is {f(m0)} (dlm, p), {f(m0_pk)} (dlm, p-k), "
        f"{f(theod)} (Theodorsen, p-k): the gap at M = 0.123 ({d(gf['vf'], 2.579)}) is already "
        "the incompressible problem's."
    )
    a(
        f"* **The solver.** Pitch–plunge, Theodorsen, no damping: classical k-method (V-g, g = 0) "
        f"V̄_F = {km['k_v']:.6f} at ω/ω_α = {km['k_w']:.6f}; the engine's p-k {km['pk_v']:.6f} "
        f"({km['pk_w']:.6f}); p {km['p_v']:.6f}."
    )
    a(
        f"* **The RFA.** p against p-k: {p_vs_pk_gsm:+.2f} % (M = 0.123), {p_vs_pk_full:+.2f} % "
        f"(M = 0.702), {pct(fm['vf'], fk['vf']):+.2f} % (matched full scale) — the RFA's whole "
        "share. The other fits of §5.6 keep V̄_F at M = 0.123 within "
        f"[{min(rfa_gsm):.4f}, {max(rfa_gsm):.4f}]: cruder fits *lower* it."
    )
    a(
        f"* **The flap.** Dropping it gives {f(noflap['gsm'][0])} / {f(noflap['full'][0])} "
        f"against {f(base_reading['gsm'][0])} / {f(base_reading['full'][0])}; each flap "
        f"parameter moves V̄_F by at most {flap_sens:.3f} % per step (§5.2). No flap reading "
        "(x_β sign, r_β² axis, c_β, ω_β) can make 5 %."
    )
    a(
        f"* **Lattice resolution.** One 40-panel lattice without Richardson extrapolation: "
        f"{f(coarse['gsm'][0])} / {f(coarse['full'][0])}."
    )
    a("")
    a("### 5.2 Sensitivities")
    a("")
    a("Central differences, p method: change of V̄_F, and of V̄_D at M = 0.758 (the full scale's")
    a("divergence Mach), in % for the step shown (for a: |a| ± 5 %, i.e. a = ∓0.01 about −0.2).")
    a("")
    a("| parameter | step | V̄_F, M = 0.123 | V̄_F, M = 0.702 | V̄_D, M = 0.758 |")
    a("|---|---|---|---|---|")
    for x in r["sens"]:
        a(f"| {x['name']} | {x['step']} | {x['gsm']:+.3f} | {x['full']:+.3f} | {x['div']:+.3f} |")
    a("")
    a("Divergence is the static problem K̄ v = (V̄²/πμ) Q(0) v. Q(0) has no plunge column, so")
    a("the plunge spring drops out; for the pitch–plunge part V̄_D² = μ r_α² β_PG/(1 + 2a),")
    a("β_PG = √(1 − M²), and the flap adds < 0.1 %. Divergence therefore fixes μ r_α²/(1 + 2a) and")
    a("the steady loads, and cannot see x_α, x_β, ω_h/ω_α, the inertia terms, ζ, or anything at")
    a("k > 0: the only places a reading can hide without spoiling V̄_D.")
    a("")
    a("### 5.3 Readings")
    a("")
    a("Each row is one alternative reading of the paper (p method, dlm), numbered as in the")
    a("third figure. V̄_D at the matched point (paper: 2.636 and 3.244). **Bold**: within 1 % of")
    a("both flutter speeds with V̄_D intact.")
    a("")
    a(
        "| # | reading | V̄_F GSM, M = 0.123 (ω/ω_α) | V̄_F full, M = 0.702 (ω/ω_α) "
        "| V̄_D full | V̄_D GSM |"
    )
    a("|---|---|---|---|---|---|")
    a(
        "| | **paper** | **2.579** (0.5076 if rad/s) | **2.441** (0.4263 if rad/s) "
        "| **2.636** | **3.244** |"
    )
    for n, x in enumerate(rds):
        g, fu = x["gsm"], x["full"]
        name = f"**{x['name']}**" if n in matches else x["name"]
        a(
            f"| {n} | {name} | {f(g[0])} ({f(g[1])}) | {f(fu[0])} ({f(fu[1])}) | "
            f"{f(x['vd_full'])} | {f(x['vd_gsm'])} |"
        )
    a("")
    a('Remarks: x_α = −0.2 leaves the section flutter-free below V̄ = 5 at M = 0.123 ("—") and')
    a("changes the mode; ζ = 0 and the modal damping reading let the flap branch (ω ≈ 2.1 ω_α) go")
    a('unstable first (§7); the damping "× ω_α[rad/s]" reading, the one under which the paper\'s')
    a(
        f"Eq. (26) would be a similarity law, puts V̄_F {d(damp_rad['gsm'][0], 2.579, 0)} and "
        f"{d(damp_rad['full'][0], 2.441, 0)} off."
    )
    a("")
    a("### 5.4 One parameter at a time")
    a("")
    a("Each parameter alone, solved so that the GSM's V̄_F = 2.579 at M = 0.123; then full scale")
    a("at M = 0.702 with the same value.")
    a("")
    a(
        "| parameter | Table 1 | needed | GSM ω/ω_α (paper 0.5076) | full V̄_F (2.441) "
        "| full ω/ω_α (0.4263) | V̄_D full | V̄_D GSM |"
    )
    a("|---|---|---|---|---|---|---|---|")
    for x in r["fits"]:
        a(
            f"| {x['name']} | {x['base']:g} | {x['value']:.4f} | {x['gsm'][1]:.4f} | "
            f"{x['full'][0]:.4f} ({d(x['full'][0], 2.441, 2)}) | {x['full'][1]:.4f} | "
            f"{x['vd_full']:.4f} | {x['vd_gsm']:.4f} |"
        )
    a("")
    a(f"![One-parameter families](figures/{r['fig_readings']})")
    a("")
    a("Each curve varies one parameter through Table 1's value and the value that matches the")
    a("GSM (dot); the open star is the paper, the square Table 1 as printed. Curves that reach")
    a(
        f"the star: r_α² (changes V̄_D by {d(fits['r_α²']['vd_full'], 2.636, 0)} and "
        f"{d(fits['r_α²']['vd_gsm'], 3.244, 0)}) and ω_h/ω_α (leaves V̄_D alone; it gets there "
        f"at ω_h/ω_α ≈ {fits['ω_h/ω_α']['value']:.2f}, the flat end of its curve, where "
        "readings 14 and 15 also sit)."
    )
    a("")
    a("### 5.5 The reading that fits: ω_h/ω_α = 0.25/2π")
    a("")
    a("V̄_F against the plunge frequency ratio (p method, parameters otherwise as printed):")
    a("")
    a("| ω_h/ω_α | V̄_F, M = 0.123 | ω/ω_α | V̄_F, M = 0.702 | ω/ω_α |")
    a("|---|---|---|---|---|")
    for row in plat:
        a(f"| {row[0]:.4f} | {row[1]:.4f} | {row[2]:.4f} | {row[3]:.4f} | {row[4]:.4f} |")
    a("")
    a("Table 2 under the reading (matched points; V_F, ω_F with each model's b and ω_α):")
    a("")
    a("| model | method | V̄_F | M_F | V_F ft/s | ω_F rad/s (Hz) | ω_F/ω_α | V̄_D (M_D) |")
    a("|---|---|---|---|---|---|---|---|")
    for (model, method, mu), x in pl["rows"].items():
        pp = PAPER[model]
        label = LABEL[model] + ("" if mu is None else f", μ = {mu:g}")
        a(
            f"| {label} | {'p' if method == 'p' else 'p-k'} | {x['vf']:.4f} "
            f"({d(x['vf'], pp['vf'], 2)}) | {x['mach']:.4f} | {x['v_fts']:.1f} "
            f"({d(x['v_fts'], pp['vf_fts'], 2)}) | {x['w_rads']:.2f} ({x['w_hz']:.2f}) | "
            f"{x['ratio']:.4f} | {x['vd']:.4f} ({x['md']:.4f}) |"
        )
    a("")
    a(
        "Under this reading every speed in Table 2 for full scale and GSM is reproduced to "
        f"≤ {worst:.2f} %, "
        "the Mach numbers to the printed digits, V̄_D exactly, the GSM's ω_F (rad/s) to "
        f"{d(rg['w_rads'], 55.84)}; the full scale's ω_F is {d(rf['w_rads'], 46.89)} off. The "
        "ASM with Table 1's μ still misses (it needs μ = 25.6, §6)."
    )
    a("")
    a("### 5.6 Rational approximation")
    a("")
    a("p method with other Roger fits (BT: the bending–torsion crossing, sweep from V̄ = 1).")
    a("")
    a(
        "| fit | max fit error | V̄_F M = 0.123 | V̄_F M = 0.702 | BT at 0.702 "
        "| matched full scale (M) |"
    )
    a("|---|---|---|---|---|---|")
    for x in rfa:
        if "matched" in x:
            mm = x["matched"]
            a(
                f"| {x['name']} | {x['fit_error']:.3f} | {f(x['gsm'][0])} | {f(x['full'][0])} | "
                f"{f(x['full_bt'][0])} | {f(mm[1])} ({f(mm[0], 3)}) |"
            )
        else:
            a(
                f"| {x['name']} | — | {f(x['gsm'][0])} | {f(x['full'][0])} | — | "
                f"{f(fk['vf'])} ({f(fk['mach'], 3)}) |"
            )
    a("")
    a(
        "A root already unstable at the bottom of the sweep (the low-speed RFA root of §7) "
        "is noted, not reported as flutter."
    )
    a("")

    # ---------------------------------------------------------------- 6. ASM
    rows = asm["rows"]
    a("## 6. The aeroelastically scaled model")
    a("")
    a(
        "| ASM variant (parameters as printed otherwise) | V̄_F (M_F) | ω_F rad/s (Hz) "
        "| ω_F/ω_α | V̄_D (M_D) |"
    )
    a("|---|---|---|---|---|")
    a('| paper Table 2 | 2.441 (0.702) | 46.89 "Hz" | — | 2.636 |')
    for x in rows:
        a(
            f"| {x['name']} | {x['vf']:.4f} ({x['mach']:.4f}) | "
            f"{x['w_rads']:.1f} ({x['w_hz']:.2f}) | "
            f"{x['ratio']:.4f} | {x['vd']:.4f} ({x['md']:.4f}) |"
        )
    a("")
    a(
        "* In the nondimensional Eq. (1) the ASM differs from full scale only in μ and ζ. V̄_D "
        f"∝ √μ exactly at fixed Mach: at M = 0.702 the ratio is {asm['ratio_fixed']:.6f}, "
        f"√(20.241/25.6) = {asm['sqrt_mu']:.6f}. At the matched point the ASM diverges at a "
        f"lower Mach ({rows[0]['md']:.3f}), so V̄_D = {rows[0]['vd']:.4f} rather than "
        f"{fm['vd']:.4f}·{asm['sqrt_mu']:.4f} = {fm['vd'] * asm['sqrt_mu']:.4f}. Either way **the "
        "ASM cannot have the full scale's V̄_F and V̄_D with μ = 20.241** (under either plunge "
        f"reading: {ra['vf']:.4f} with ω_h/ω_α = 0.25/2π): Table 2's ASM row is reproduced "
        f"(V̄_D exactly, V̄_F to {pct(rows[1]['vf'], rows[2]['vf']):+.2f} %) only with μ = 25.6."
    )
    a(
        f"* 25.6/20.241 = {asm['mu_ratio']:.5f}, and (1 + 0.2·0.702²)^2.5 = "
        f"{asm['density_ratio']:.5f}: the isentropic stagnation-to-static density ratio at "
        "M = 0.702. That is not a density the section sees in linear theory: μ uses the "
        "free-stream (static) density, and compressibility is carried by the Mach number of the "
        "loads, which the ASM matches by flying at the same M. Similarity needs μ_ASM = 25.6."
    )
    a(
        "* Eq. (26), ζ_m/ζ_w = b_m/b_w, is not a similarity condition of Eqs. (1)–(2): C̄ there "
        "holds only ζ and frequency *ratios*, so similarity needs ζ_m = ζ_w. Eq. (26) would hold "
        f"if the damping were dimensional (C̄ × ω_α), a reading that gives V̄_F = "
        f"{damp_rad['gsm'][0]:.2f} and {damp_rad['full'][0]:.2f} (§5.3). In aeroscale the ASM's "
        f"smaller ζ moves V̄_F by {pct(rows[1]['vf'], rows[2]['vf']):+.2f} % (μ = 25.6) and not "
        "V̄_D — enough to change the fourth digit that Table 2 repeats."
    )
    a(
        "* A similar ASM's ω_F is ω_F/ω_α × 660 rad/s: with μ = 25.6, "
        f"{rows[1]['w_rads']:.1f} rad/s = {rows[1]['w_hz']:.2f} Hz as printed "
        f"({ra25['w_rads']:.1f} rad/s = {ra25['w_hz']:.2f} Hz with ω_h/ω_α = 0.25/2π); §4."
    )
    a("")

    # ---------------------------------------------------------------- 7. damping
    mz = dm["modal_zeta"]
    q_ex, q_fit, q_k = dm["spurious_q22"]
    a("## 7. Damping model, the flap mode and low-speed RFA roots")
    a("")
    a(
        "aeroscale implements Eq. (2) exactly: C̄ = 2 diag((ω_h/ω_α)ζ, ζ, (ω_β/ω_α)ζ). It is not "
        "modal damping 2ζω_i·(generalized mass): the mass-matrix diagonal is 1, r_α², r_β², so the "
        f"uncoupled modes get ζ_i = C̄_ii/(2ω_i M̄_ii) = {mz[0]:.4f}, {mz[1]:.4f}, {mz[2]:.4f} "
        f"(plunge, pitch, flap) for ζ = 0.002 — the flap is damped {mz[2] / mz[0]:.1f} times "
        "(1/r_β²) more than the printed ζ says. With modal damping the flap branch becomes the "
        "flutter mode in incompressible flow (§5.3, GSM column)."
    )
    z0p, z0k = dm["zeta0_p"], dm["zeta0_pk"]
    a(
        f"* **ζ = 0.** The flap branch is unstable from V̄ = {z0k.speed:.4f} (ω = "
        f"{z0k.frequency_ratio:.4f} ω_α; Theodorsen, p-k, exact loads) — a weak flap instability "
        f"of the potential-flow model itself — and from {z0p.speed:.4f} in the p method "
        f"(k = {z0p.frequency_ratio / z0p.speed:.1f}, outside the fit's k ≤ 1.3)."
    )
    a(
        f"* **Boundary.** In incompressible flow the flap branch goes unstable before "
        f"bending–torsion flutter for ζ < {dm['flap_p_M0']:.4g} (p) and {dm['flap_pk_M0']:.4g} "
        "(p-k; they agree because at V̄ ≈ 2.45 the flap root has k ≈ 0.9, inside the fit range). "
        f"The ASM's ζ = 0.000333 is {0.000333 / dm['flap_pk_M0']:.1f} times that. At M = 0.702 "
        f"(full scale) the flap branch, even with ζ = 0, turns unstable only at V̄ = "
        f"{dm['flap_onset_M0702']:.3f}, above the bending–torsion {dm['bt_M0702'][0]:.3f}; at the "
        f"ASM's matched point (μ = 20.241, M = 0.6076) at {dm['flap_onset_asm']:.3f} against "
        f"{dm['bt_asm'][0]:.3f}."
    )
    sp0 = dm["spurious"]
    a(
        f"* **Low-speed RFA root.** At M = 0.702 with ζ = 0 the p method reports an instability at "
        f"the bottom of the sweep, V̄ = {sp0.speed:.2f}, ω = {sp0.frequency_ratio:.4f} ω_α (pitch "
        f"branch, k ≈ {sp0.frequency_ratio / sp0.speed:.0f}). There the fitted pitch damping has "
        f"the wrong sign: Im Q₂₂ = {q_fit[-1].imag:+.2f} (RFA) against {q_ex[-1].imag:+.2f} "
        f"(dlm) at k = {q_k[-1]:.1f} (at k = 1.3: {q_fit[0].imag:+.2f} against "
        f"{q_ex[0].imag:+.2f}) — compressible loads grow like k, not k², and a C₂s̄² fit on "
        f"k ≤ 1.3 extrapolates badly. It disappears for ζ > {dm['spurious_boundary']:.3g}; the "
        f"ASM's ζ is {0.000333 / dm['spurious_boundary']:.1f} times that at M = 0.702 and too "
        "small at M ≥ 0.75 (§3). With the cases' ζ = 0.002 nothing of this shows."
    )
    a("")

    # ---------------------------------------------------------------- 8. notes
    a("## 8. Notes for the engine")
    a("")
    a('* `method = "pk"` with `dlm` and the cases\' `speeds = [0.1, 5.0]` fails: the p-k table')
    a("  runs to k = 1.5 ω_max/V̄_min ≈ 33, beyond `max_panels`. This study sweeps p-k from V̄ = 1")
    a("  (0.3 where lower speeds matter); the cases (p method) are unaffected.")
    a("* The p method's first crossing over [0.1, 5] can be an RFA root far outside the fit's k")
    a("  range when ζ is small and M high (§7). A check of k = ω/V̄ against the fit range would")
    a("  flag it.")
    a("")
    if CHECKS:
        a("**Warning: statements above no longer supported by the numbers:** " + "; ".join(CHECKS))
        a("")
    return "\n".join(L)


if __name__ == "__main__":
    sys.exit(main())
