"""Open loop: Table 2 against aeroscale, the Mach sweeps, the root loci and an independent k-method
check.
"""

from __future__ import annotations

import dataclasses
import time
from typing import Any

import numpy as np
import scipy.linalg

from aeroscale.validation.adapter import TypicalSection, open_loop, st
from aeroscale.validation.open_loop_setup import (
    BASE,
    CASE,
    FT,
    P_SPEEDS_FROM_1,
    PAPER,
    THEODORSEN,
    divergence,
    flutter,
    replaced_case,
    slope,
    system,
    vf,
)

# --------------------------------------------------------------------------------------------
# 1. Table 2: paper against aeroscale
# --------------------------------------------------------------------------------------------


def dimensional(model: str, speed: float, ratio: float) -> dict[str, Any]:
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


def critical_row(model: str, ol: Any) -> dict[str, Any]:
    """The flutter and divergence points of an open loop of ``model``, as a table row."""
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
    )
    return row


def table2() -> dict[Any, Any]:
    rows: dict[Any, Any] = {}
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
            row = critical_row(model, ol)
            assert ol.flutter is not None  # checked by critical_row; narrows the type
            row.update(matched=ol.flutter.matched, seconds=time.perf_counter() - t0)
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
        for i in map(int, np.flatnonzero(np.diff(np.sign(g[:, j])) != 0)):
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
        # The flutter root is oscillatory: a real (lag-like) root can have the larger real part
        # on the p-k locus, and σ/ω of it is meaningless (it printed "+inf").
        roots = roots[roots.imag > 1e-9]
        j = int(np.argmax(roots.real))
        out[name] = roots[j]
    return out


# --------------------------------------------------------------------------------------------
