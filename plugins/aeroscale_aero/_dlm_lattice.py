"""Lattice planning of the doublet lattice (:mod:`aeroscale_aero.dlm`): settings, panel counts.

Per reduced frequency, how many panels the coarsest lattice needs (the wake and acoustic
phase limits), and where the flap hinge falls: on an edge of a uniform lattice, or between two
uniform blocks of matched widths (:func:`two_block_split`). Finer lattices double every block.
Derivation: docs/theory.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

import numpy as np
from numpy.typing import NDArray

from aeroscale.settings import Settings, setting

FloatArray = NDArray[np.float64]

#: Fewest panels the flap must have on the coarsest lattice.
MIN_FLAP_PANELS = 4
#: A hinge counts as lying on a panel edge when it is within this distance (semichords).
HINGE_TOLERANCE = 1e-9
#: Largest relative mismatch |h_flap/h_main − 1| of the panel widths of a two-block lattice
#: that the planner accepts without searching further (docs/theory.md: at 0.08–0.5 % the
#: extrapolated error and its order are those of a uniform lattice; at 3 % the order drops).
WIDTH_MISMATCH = 0.005
#: A uniform lattice with the hinge on an edge is preferred to a two-block one unless it needs
#: more than this many times the two-block panel count (the two-block lattice evaluates about
#: four times the kernel values of a uniform one with as many panels: docs/theory.md).
UNIFORM_SLACK = 2.0


class DoubletLatticeSettings(Settings):
    """Keys of ``[aerodynamics] kind = "dlm"``."""

    panels: int = setting(
        40,
        ge=4,
        le=4096,
        description=(
            "Chordwise panels of the coarsest lattice; raised so that the flap hinge lies on a "
            "panel edge with at least four flap panels: of a uniform lattice where one has at "
            "most twice the panels, otherwise of two uniform blocks meeting at the hinge "
            "(widths within 0.5 %)."
        ),
    )
    richardson_levels: int = setting(
        3,
        ge=1,
        le=5,
        description=(
            "Lattices of panels·2^j panels (j < levels) combined by Richardson extrapolation "
            "in the panel width; 1 turns extrapolation off."
        ),
    )
    max_phase_per_panel: float = setting(
        0.1,
        gt=0.0,
        le=3.0,
        unit="rad",
        description=(
            "Largest phase change k·Δx of the convected wake wave across one panel of the "
            "coarsest lattice (Δx in semichords); at higher k the lattice is refined to keep it."
        ),
    )
    max_acoustic_phase_per_panel: float = setting(
        0.5,
        gt=0.0,
        le=6.0,
        unit="rad",
        description=(
            "Largest phase change kM/β²·Δx of the acoustic waves (β² = 1 − M²) across one panel "
            "of the coarsest lattice; near M = 1 the lattice is refined to keep it."
        ),
    )
    convergence_study: bool = setting(
        False,
        description=(
            "Add the panel-convergence study at the flutter k to the results' extras (and the "
            "recording): lattices N₀, 2N₀, 4N₀ with 1–3 Richardson levels against 8N₀. Off by "
            "default: it costs more than the analysis itself."
        ),
    )
    max_panels: int = setting(
        2560,
        ge=16,
        le=20000,
        description=(
            "Largest panel count of the finest lattice; a request needing more is an error "
            "rather than a silently less accurate table."
        ),
    )


@dataclass(frozen=True)
class Lattice:
    """Panel counts for one reduced frequency.

    Attributes
    ----------
    panels : tuple of int
        Panel count of each lattice, coarsest first (panels·2^j).
    hinge_panel : tuple of int or None
        Index of the first flap panel on each lattice (n₁, the panels ahead of the hinge);
        ``None`` without a flap. The lattice is uniform when the hinge is the edge
        −1 + 2 n₁/N, otherwise two uniform blocks of n₁ and N − n₁ panels meeting at the hinge.
    """

    panels: tuple[int, ...]
    hinge_panel: tuple[int, ...] | None


def _hinge_fraction(hinge: float, max_denominator: int) -> Fraction | None:
    """(1 + c)/2 as p/q when the hinge lies on an edge of some lattice with ≤ max panels."""
    target = 0.5 * (1.0 + hinge)
    frac = Fraction(target).limit_denominator(max(1, max_denominator))
    if abs(2.0 * (float(frac) - target)) > HINGE_TOLERANCE:
        return None
    return frac


def two_block_split(hinge: float, needed: int) -> tuple[int, int]:
    """Panels (n₁, n₂) ahead of and behind the hinge, n₁ + n₂ ≥ ``needed``, widths matched.

    The widths h₁ = (1 + c)/n₁ and h₂ = (1 − c)/n₂ are made as equal as the counts allow: the
    smallest total from the start up whose best split has |h₂/h₁ − 1| ≤ ``WIDTH_MISMATCH``,
    else the best split up to twice the start. The start is ``needed`` or, if more, the fewest
    panels giving each block ``MIN_FLAP_PANELS`` panels of equal width.
    """
    start = max(
        needed,
        math.ceil(2.0 * MIN_FLAP_PANELS / (1.0 - hinge) - 1e-9),
        math.ceil(2.0 * MIN_FLAP_PANELS / (1.0 + hinge) - 1e-9),
    )
    best: tuple[float, int, int] | None = None
    for total in range(start, 2 * start + 1):
        ideal = total * (1.0 - hinge) / 2.0
        for n2 in {math.floor(ideal), math.ceil(ideal)}:
            n2 = max(n2, MIN_FLAP_PANELS)
            n1 = total - n2
            if n1 < MIN_FLAP_PANELS:
                continue
            mismatch = abs((1.0 - hinge) * n1 / ((1.0 + hinge) * n2) - 1.0)
            if best is None or mismatch < best[0]:
                best = (mismatch, n1, n2)
        if best is not None and best[0] <= WIDTH_MISMATCH:
            break
    assert best is not None
    return best[1], best[2]


def _needed_panels(k: float, mach: float, settings: DoubletLatticeSettings) -> int:
    acoustic = k * mach / (1.0 - mach * mach)  # wavenumber kM/β² of H₀⁽²⁾(kM|x|/β²)
    return max(
        settings.panels,
        math.ceil(2.0 * k / settings.max_phase_per_panel - 1e-9),
        math.ceil(2.0 * acoustic / settings.max_acoustic_phase_per_panel - 1e-9),
    )


def plan_lattices(
    reduced_frequencies: FloatArray,
    mach: float,
    hinge: float | None,
    settings: DoubletLatticeSettings,
) -> list[Lattice]:
    """The lattices used at each reduced frequency.

    The coarsest lattice has at least ``settings.panels`` panels, and more where the wake or
    acoustic phase per panel would exceed its limit. With a flap, the hinge lies on a panel
    edge: of a uniform lattice where the hinge falls on an edge of one with at most
    ``UNIFORM_SLACK`` times the panels of the two-block lattice (:func:`two_block_split`),
    otherwise of that two-block lattice. Finer lattices double every block.

    Parameters
    ----------
    reduced_frequencies : ndarray, shape (nk,)
    mach : float
    hinge : float or None
        c, semichords aft of midchord.
    settings : DoubletLatticeSettings

    Returns
    -------
    list of Lattice, length nk

    Raises
    ------
    ValueError
        If a lattice would exceed ``max_panels``.
    """
    levels = settings.richardson_levels
    scale = 2 ** (levels - 1)
    coarse_max = settings.max_panels // scale
    frac = None if hinge is None else _hinge_fraction(hinge, coarse_max)
    out = []
    plans: dict[int, tuple[int, int | None]] = {}
    for k in reduced_frequencies:
        needed = _needed_panels(float(k), mach, settings)
        if needed not in plans:
            plans[needed] = _plan_coarsest(needed, hinge, frac)
        n, first_flap = plans[needed]
        if n * scale > settings.max_panels:
            if first_flap is not None and needed <= coarse_max:
                raise ValueError(
                    f"flap hinge c = {hinge:g} needs {n * scale} panels on the finest lattice "
                    f"for {MIN_FLAP_PANELS} flap panels as wide as the others, more than "
                    f"max_panels = {settings.max_panels} allows with {levels} Richardson levels"
                )
            raise ValueError(
                f"reduced frequency k = {float(k):g} at M = {mach:g} needs {n * scale} panels on "
                f"the finest lattice (> max_panels = {settings.max_panels}); raise max_panels, "
                f"max_phase_per_panel or max_acoustic_phase_per_panel, or lower the largest k"
            )
        counts = tuple(n * 2**j for j in range(levels))
        hinge_panel = (
            None if first_flap is None else tuple(first_flap * 2**j for j in range(levels))
        )
        out.append(Lattice(counts, hinge_panel))
    return out


def _plan_coarsest(
    needed: int, hinge: float | None, frac: Fraction | None
) -> tuple[int, int | None]:
    """(N, n₁) of the coarsest lattice with at least ``needed`` panels (n₁ ``None``: no flap)."""
    if hinge is None:
        return needed, None
    n1, n2 = two_block_split(hinge, needed)
    if frac is not None:
        step = frac.denominator
        n = step * math.ceil(needed / step)
        n = max(n, step * math.ceil(MIN_FLAP_PANELS / (step - frac.numerator)))
        if n <= UNIFORM_SLACK * (n1 + n2):
            return n, n * frac.numerator // step
    return n1 + n2, n1
