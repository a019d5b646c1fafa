"""Open loop: the ASM, structural damping and the flap-mode boundary."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any

import numpy as np
from scipy.optimize import brentq

from aeroscale.validation.adapter import TypicalSection, open_loop, st
from aeroscale.validation.open_loop_setup import (
    BASE,
    CASE,
    DLM,
    P_SPEEDS,
    P_SPEEDS_FROM_1,
    THEODORSEN,
    divergence,
    flutter,
    replaced_case,
    system,
    vf,
)
from aeroscale.validation.open_loop_tables import dimensional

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
