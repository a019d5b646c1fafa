"""Compressible oscillatory loads of a typical section by a 2-D doublet lattice (Possio).

The chord −1 ≤ x ≤ 1 (semichords) is cut into N equal panels. Each panel carries a lumped
pressure doublet (its share P_j = ∫Δp̄ dx of the lift, in units of ρV²b) at its quarter point
ξ_j, and the downwash of the motion is imposed at its three-quarter point x_i through Possio's
integral equation (see :mod:`aeroscale_aero._possio`):

    w̄(x_i) = −(1/β) Σ_j P_j K(x_i − ξ_j; k, M).

Where the panels are equal, K depends on i − j only and the influence matrix is Toeplitz:
2N − 1 kernel values per reduced frequency. The flap hinge lies on a panel edge: of a uniform
lattice where one with about the panels asked for exists, otherwise of a two-block lattice
(n₁ equal panels on [−1, c], n₂ on [c, 1], widths within 0.5 %), whose off-diagonal blocks
are expanded in the width-mismatch shift. Lift, moment about the elastic axis and hinge moment
are sums over the panels. The lattice error is a power
series in the panel width h (leading term O(h), from the hinge and the edges); by default three
lattices N, 2N, 4N are combined by Richardson extrapolation, leaving O(h³).

Derivation, numerical treatment and convergence study: docs/theory.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction
from functools import lru_cache
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view
from numpy.typing import NDArray
from scipy.linalg import solve_toeplitz

from aeroscale import hookimpl
from aeroscale.errors import Problem
from aeroscale.providers import AerodynamicsProvider, CaseContext
from aeroscale.settings import Settings, setting
from aeroscale_aero._possio import kernel, kernel_slopes

if TYPE_CHECKING:
    from aeroscale.model.section import AeroGeometry

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]

#: Fewest panels the flap must have on the coarsest lattice.
MIN_FLAP_PANELS = 4
#: A hinge counts as lying on a panel edge when it is within this distance (semichords).
HINGE_TOLERANCE = 1e-9
#: Lattices with more panels than this are solved by Levinson recursion instead of LU.
LEVINSON_MIN_PANELS = 64
#: Largest relative mismatch |h_flap/h_main − 1| of the panel widths of a two-block lattice
#: that the planner accepts without searching further (docs/theory.md: at 0.08–0.5 % the
#: extrapolated error and its order are those of a uniform lattice; at 3 % the order drops).
WIDTH_MISMATCH = 0.005
#: A uniform lattice with the hinge on an edge is preferred to a two-block one unless it needs
#: more than this many times the two-block panel count (the two-block lattice evaluates about
#: four times the kernel values of a uniform one with as many panels: docs/theory.md).
UNIFORM_SLACK = 2.0
#: Largest half-spread δ of the width-mismatch shifts along one diagonal, relative to the
#: separation x̄ and to the wake wavelength β²/k, for which the kernel is expanded in the shift
#: (one exact value per diagonal, relative error ≤ ratio³/6 ≈ 2·10⁻⁸); beyond it every value
#: is evaluated. Planned lattices (widths within 0.5 %) at k ≤ 2 stay near 0.0025.
SHIFT_SPAN = 0.005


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


def _validate_frequencies(reduced_frequencies: object) -> FloatArray:
    k = np.atleast_1d(np.asarray(reduced_frequencies, dtype=float))
    if k.ndim != 1:
        raise ValueError(f"reduced_frequencies must be a 1-D array, got shape {k.shape}")
    if not np.all(np.isfinite(k)):
        raise ValueError("reduced_frequencies must be finite numbers (got NaN or inf)")
    if np.any(k < 0.0):
        raise ValueError(f"reduced_frequencies must be ≥ 0, got min {k.min():g}")
    return k


def _validate_mach(mach: object) -> float:
    if isinstance(mach, str | bool):
        raise ValueError(f"mach must be a number, got {mach!r}")
    try:
        value = float(mach)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise ValueError(f"mach must be a number, got {mach!r}") from None
    if not math.isfinite(value) or value < 0.0 or value >= 1.0:
        raise ValueError(
            f"the doublet lattice (Possio kernel) is subsonic only: need 0 ≤ M < 1, got M = "
            f"{value:g}"
        )
    return value


def _validate_geometry(elastic_axis: float, hinge: float | None) -> None:
    if not math.isfinite(elastic_axis):
        raise ValueError(f"elastic axis must be finite, got {elastic_axis!r}")
    if hinge is not None and not (-1.0 < hinge < 1.0):
        raise ValueError(f"flap hinge must lie on the chord, −1 < c < 1; got c = {hinge:g}")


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


def _solve_toeplitz(diagonals: ComplexArray, n_pan: int, rhs: ComplexArray) -> ComplexArray:
    """Solve A x = rhs for Toeplitz A with A[i, j] = diagonals[:, i − j + N − 1].

    Parameters
    ----------
    diagonals : ndarray, shape (nk, 2N − 1)
    n_pan : int
        N.
    rhs : ndarray, shape (nk, N, n)

    Returns
    -------
    ndarray, shape (nk, N, n)

    Notes
    -----
    Small lattices use one batched LU (LAPACK); larger ones Levinson recursion, O(N²) instead
    of O(N³). Levinson needs every leading principal block to be well conditioned: here the
    leading m × m block is the lattice of the same panels on the forward part of the chord,
    itself a well-posed lifting problem (condition numbers 4–25 for 0 ≤ M ≤ 0.9).
    """
    if n_pan <= LEVINSON_MIN_PANELS:
        j = np.arange(n_pan)
        matrix = diagonals[:, (j[:, None] - j[None, :]) + n_pan - 1]
        return np.asarray(np.linalg.solve(matrix, rhs), dtype=np.complex128)
    out = np.empty(rhs.shape, dtype=complex)
    for i in range(diagonals.shape[0]):
        first_column = diagonals[i, n_pan - 1 :]
        first_row = diagonals[i, n_pan - 1 :: -1]
        out[i] = solve_toeplitz((first_column, first_row), rhs[i], check_finite=False)
    return out


def lattice_loads(
    reduced_frequencies: FloatArray,
    mach: float,
    elastic_axis: float,
    hinge: float | None,
    panels: int,
    hinge_panel: int | None,
) -> ComplexArray:
    """Loads of one lattice (no extrapolation).

    Parameters
    ----------
    reduced_frequencies : ndarray, shape (nk,)
        k ≥ 0.
    mach : float
        0 ≤ M < 1.
    elastic_axis, hinge : float
        a and c (``hinge`` ``None`` without flap), semichords aft of midchord.
    panels : int
        N.
    hinge_panel : int or None
        n₁, the index of the first flap panel (the hinge is its leading edge). If the hinge is
        the uniform lattice's edge −1 + 2n₁/N the lattice is uniform; otherwise it is two
        uniform blocks, n₁ panels on [−1, c] and N − n₁ on [c, 1].

    Returns
    -------
    ndarray, shape (nk, n, n), complex
        {−C_l, 2C_m, 2C_h} per unit {ξ, α, β}.
    """
    k = np.asarray(reduced_frequencies, dtype=float)
    n_pan = panels
    beta = math.sqrt(1.0 - mach * mach)
    j = np.arange(n_pan)
    uniform = hinge is None or hinge_panel is None
    uniform = uniform or abs(-1.0 + 2.0 * hinge_panel / n_pan - hinge) <= HINGE_TOLERANCE  # type: ignore[operator]
    if uniform:
        h = 2.0 / n_pan
        doublet = -1.0 + (j + 0.25) * h
        colloc = -1.0 + (j + 0.75) * h
        separations = ((np.arange(-(n_pan - 1), n_pan) + 0.5) * h).astype(np.float64)
        kern = kernel(k, separations, mach)  # (nk, 2N − 1)
    else:
        assert hinge is not None and hinge_panel is not None
        n1, n2 = hinge_panel, n_pan - hinge_panel
        h1, h2 = (1.0 + hinge) / n1, (1.0 - hinge) / n2
        width = np.where(j < n1, h1, h2)
        edge = np.where(j < n1, -1.0 + j * h1, hinge + (j - n1) * h2)
        doublet = edge + 0.25 * width
        colloc = edge + 0.75 * width
        influence = two_block_kernel(k, mach, hinge, n1, n2)

    a = elastic_axis
    ik = 1j * k[:, None]
    columns = [np.broadcast_to(-ik, (k.size, n_pan)), -1.0 - ik * (colloc - a)]
    rows = [-np.ones(n_pan), -(doublet - a)]
    if hinge is not None and hinge_panel is not None:
        on_flap = j >= hinge_panel
        columns.append(np.where(on_flap, -1.0 - ik * (colloc - hinge), 0.0))
        rows.append(np.where(on_flap, -(doublet - hinge), 0.0))
    downwash = np.stack(columns, axis=-1)  # (nk, N, n)
    if uniform:
        strengths = _solve_toeplitz(kern * (-1.0 / beta), n_pan, downwash)  # (nk, N, n)
    else:
        with _single_threaded_blas():
            strengths = np.asarray(np.linalg.solve(influence * (-1.0 / beta), downwash), complex)
    return np.einsum("rj,kjc->krc", np.array(rows), strengths)


@lru_cache(maxsize=1)
def _blas_controller() -> Any:
    from threadpoolctl import ThreadpoolController  # 12 ms import + 22 ms to find the libraries

    return ThreadpoolController()


def _single_threaded_blas() -> Any:
    """Context in which BLAS/LAPACK run on one thread.

    The two-block lattice is solved as a batch of independent dense systems (44–400 unknowns),
    one LAPACK call each. OpenBLAS splits each call over every core, which on a shared machine
    made a 176-panel batch 3–60 ms per system against 1.5–3 ms on one thread (measured with
    two cores loaded by other work; docs/performance.md): the batch gains nothing from threads
    inside a small factorisation.
    """
    return _blas_controller().limit(limits=1, user_api="blas")


def two_block_kernel(k: FloatArray, mach: float, hinge: float, n1: int, n2: int) -> ComplexArray:
    """K(x_i − ξ_j) of the two-block lattice: n₁ panels of width h₁ on [−1, c], n₂ of h₂ after.

    The diagonal blocks are Toeplitz (separations (m + ½)h₁ and (m + ½)h₂). In the off-diagonal
    blocks the separation is a Toeplitz one shifted by a multiple of d = h₂ − h₁:

        flap row i, main column j:   x_i − ξ_j = (n₁ + i − j + ½) h₁ + (i + ¾) d,
        main row i, flap column j:   x_i − ξ_j = (i − j − n₁ + ½) h₁ − (j + ¼) d.

    Along diagonal m the shifts spread over less than |d|/h₁ = |h₂/h₁ − 1| times the
    separation itself, so K is evaluated once per diagonal and expanded to second order in the
    shift (:func:`_shifted_toeplitz`): n₁ + n₂ kernel values per block instead of n₁n₂.

    Returns
    -------
    ndarray, shape (nk, n₁ + n₂, n₁ + n₂), complex
    """
    h1, h2 = (1.0 + hinge) / n1, (1.0 - hinge) / n2
    d = h2 - h1
    n = n1 + n2
    out = np.empty((k.size, n, n), dtype=complex)
    for rows, cols, h in ((slice(0, n1), slice(0, n1), h1), (slice(n1, n), slice(n1, n), h2)):
        m = rows.stop - rows.start
        sep = ((np.arange(-(m - 1), m) + 0.5) * h).astype(np.float64)
        # T[i, j] = v[i − j + m − 1] = w[m − 1 − i + j] with w = v reversed: a strided view.
        reverse = kernel(k, sep, mach)[:, ::-1]
        out[:, rows, cols] = sliding_window_view(reverse, m, axis=-1)[:, ::-1, :]
    i2, j1 = np.arange(n2)[:, None], np.arange(n1)[None, :]
    out[:, n1:, :n1] = _shifted_toeplitz(
        k, mach, h1, n1 + i2 - j1, ((i2 + 0.75) * d + 0 * j1).astype(np.float64)
    )
    i1, j2 = np.arange(n1)[:, None], np.arange(n2)[None, :]
    out[:, :n1, n1:] = _shifted_toeplitz(
        k, mach, h1, i1 - j2 - n1, (-(j2 + 0.25) * d + 0 * i1).astype(np.float64)
    )
    return out


def _shifted_toeplitz(
    k: FloatArray, mach: float, h: float, diagonal: NDArray[np.intp], shift: FloatArray
) -> ComplexArray:
    """K((m + ½)h + s) for every entry (m = ``diagonal``, s = ``shift``).

    Per diagonal, K is evaluated once, at the middle s̄ of the shifts it needs, and expanded to
    second order: K(x̄ + δ) ≈ K + K′δ + K″δ²/2 with K′, K″ from :func:`kernel_slopes` (no
    further wake integral). The error is K‴δ³/6: relative (δ/x̄)³/6 from the 1/x₀ singularity
    and (kδ/β²)³/6 from the wake's oscillation. Where either ratio exceeds ``SHIFT_SPAN`` for
    some diagonal, every value is evaluated instead.

    Parameters
    ----------
    diagonal : ndarray of int, shape (r, c)
    shift : ndarray, shape (r, c)

    Returns
    -------
    ndarray, shape (nk, r, c), complex
    """
    low, high = int(diagonal.min()), int(diagonal.max())
    index = (diagonal - low).ravel()
    flat = shift.ravel()
    lo = np.full(high - low + 1, np.inf)
    hi = np.full(high - low + 1, -np.inf)
    np.minimum.at(lo, index, flat)
    np.maximum.at(hi, index, flat)
    present = np.isfinite(lo)
    lo, hi = np.where(present, lo, 0.0), np.where(present, hi, 0.0)
    base = (np.arange(low, high + 1) + 0.5) * h
    half = 0.5 * (hi - lo)[present]
    wavenumber = float(np.max(k, initial=0.0)) / (1.0 - mach * mach)  # of e^{iu}, u = kx/β²
    spread = np.maximum(half / np.abs(base + 0.5 * (lo + hi))[present], half * wavenumber)
    if np.max(spread) > SHIFT_SPAN:
        # Widths too unequal for the expansion (not planned by default): every value.
        separation = (diagonal + 0.5) * h + shift
        unique, inverse = np.unique(separation, return_inverse=True)
        return kernel(k, unique, mach)[:, inverse.reshape(separation.shape)]
    centre = base + 0.5 * (lo + hi)
    values = kernel(k, centre, mach)  # (nk, diagonals); centres ascend with the diagonal
    slope, curvature = kernel_slopes(k, centre, mach, values)
    offset = flat - 0.5 * (lo + hi)[index]
    out = values[:, index] + offset * (slope[:, index] + 0.5 * offset * curvature[:, index])
    return np.asarray(out, dtype=np.complex128).reshape(k.size, *diagonal.shape)


def richardson(tables: list[ComplexArray]) -> ComplexArray:
    """Extrapolate tables on lattices N, 2N, 4N, … to zero panel width.

    The error of the lumped-doublet lattice is c₁h + c₂h² + …, so the Neville table
    T_{l,m} = T_{l,m−1} + (T_{l,m−1} − T_{l−1,m−1})/(2^m − 1) removes one power per column.

    Parameters
    ----------
    tables : list of ndarray, each of the same shape, coarsest first

    Returns
    -------
    ndarray
        The most extrapolated entry T_{L−1,L−1}.
    """
    column = list(tables)
    for m in range(1, len(tables)):
        factor = 2.0**m - 1.0
        column = [column[i] + (column[i] - column[i - 1]) / factor for i in range(1, len(column))]
    return column[-1]


@lru_cache(maxsize=128)
def _cached_table(
    mach: float,
    k_bytes: bytes,
    elastic_axis: float,
    hinge: float | None,
    settings: DoubletLatticeSettings,
) -> ComplexArray:
    k = np.frombuffer(k_bytes, dtype=np.float64)
    return _compute_table(k, mach, elastic_axis, hinge, settings)


def _compute_table(
    k: FloatArray,
    mach: float,
    elastic_axis: float,
    hinge: float | None,
    settings: DoubletLatticeSettings,
) -> ComplexArray:
    plans = plan_lattices(k, mach, hinge, settings)
    n = 2 if hinge is None else 3
    table = np.empty((k.size, n, n), dtype=complex)
    groups: dict[Lattice, list[int]] = {}
    for index, plan in enumerate(plans):
        groups.setdefault(plan, []).append(index)
    for plan, indices in groups.items():
        sel = np.asarray(indices)
        levels = [
            lattice_loads(
                k[sel],
                mach,
                elastic_axis,
                hinge,
                count,
                None if plan.hinge_panel is None else plan.hinge_panel[level],
            )
            for level, count in enumerate(plan.panels)
        ]
        table[sel] = richardson(levels)
    table.flags.writeable = False
    return table


class DoubletLatticeAerodynamics(AerodynamicsProvider):
    """Subsonic compressible loads from Possio's kernel on a 2-D doublet lattice.

    Attributes
    ----------
    effective_panels : int or None
        Coarsest-lattice panel count of the last :meth:`loads` call at its lowest reduced
        frequency (``settings.panels`` raised so the hinge lies on a panel edge); ``None``
        before the first call.
    """

    kind: ClassVar[str] = "dlm"
    mach_dependent: ClassVar[bool] = True
    Settings: ClassVar[type[Settings]] = DoubletLatticeSettings
    summary: ClassVar[str] = (
        "2-D doublet lattice on Possio's compressible kernel (subsonic), Richardson-extrapolated"
    )

    settings: DoubletLatticeSettings
    effective_panels: int | None = None

    def lattices(
        self, reduced_frequencies: FloatArray, mach: float, geometry: AeroGeometry
    ) -> list[Lattice]:
        """The lattices :meth:`loads` uses at each reduced frequency (see :func:`plan_lattices`)."""
        k = _validate_frequencies(reduced_frequencies)
        m = _validate_mach(mach)
        _validate_geometry(float(geometry.elastic_axis), geometry.hinge)
        return plan_lattices(k, m, geometry.hinge, self.settings)

    def loads(
        self, reduced_frequencies: FloatArray, mach: float, geometry: AeroGeometry
    ) -> ComplexArray:
        """Generalized loads Q(k; M).

        Parameters
        ----------
        reduced_frequencies : ndarray, shape (nk,)
            k = ωb/V ≥ 0; k = 0 is the steady (Prandtl–Glauert) solution.
        mach : float
            0 ≤ M < 1.
        geometry : AeroGeometry
            Elastic axis a and hinge c (semichords aft of midchord).

        Returns
        -------
        ndarray, shape (nk, n, n), complex, read-only
            Q[j] maps {ξ, α, β} to {−C_l, 2C_m, 2C_h} at k = reduced_frequencies[j]. Tables are
            cached by (M, k grid, geometry, settings): the same call returns the same array.

        Raises
        ------
        ValueError
            For M outside [0, 1), negative or NaN k, a hinge off the chord or one that cannot
            lie on a panel edge, or a lattice larger than ``max_panels``.
        """
        k = _validate_frequencies(reduced_frequencies)
        m = _validate_mach(mach)
        a = float(geometry.elastic_axis)
        c = None if geometry.hinge is None else float(geometry.hinge)
        _validate_geometry(a, c)
        k = np.ascontiguousarray(k, dtype=np.float64)
        if k.size:
            plans = plan_lattices(k[[int(np.argmin(k))]], m, c, self.settings)
            self.effective_panels = plans[0].panels[0]
        return _cached_table(m, k.tobytes(), a, c, self.settings)

    def check(self, context: CaseContext) -> list[Problem]:
        """Report a supersonic or negative Mach number, and a flap too short for max_panels."""
        problems = []
        mach = context.mach
        if isinstance(mach, int | float) and not isinstance(mach, bool):
            if not math.isfinite(mach) or mach >= 1.0 or mach < 0.0:
                problems.append(
                    Problem(
                        message=f"the doublet lattice (dlm) is subsonic only, got M = {mach:g}",
                        section="flow",
                        key="mach",
                        hint="subsonic only: 0 ≤ M < 1",
                    )
                )
        flap = context.section.flap
        if flap is not None and -1.0 < flap.hinge < 1.0:
            try:
                plan_lattices(np.zeros(1), 0.0, flap.hinge, self.settings)
            except ValueError as exc:
                problems.append(
                    Problem(
                        message=str(exc),
                        section="section.flap",
                        key="hinge",
                        hint="raise [aerodynamics] max_panels or move the hinge forward",
                    )
                )
        return problems

    def diagnostics(
        self, reduced_frequencies: FloatArray, mach: float, geometry: AeroGeometry
    ) -> dict[str, Any]:
        """Panel convergence at ``reduced_frequencies`` (e.g. the flutter k) and ``mach``.

        For the coarsest lattices N₀, 2N₀, 4N₀ (N₀ the effective default) and 1–3 Richardson
        levels, the worst relative entry error against N₀ = 8·N₀ with three levels.

        Returns
        -------
        dict
            ``panels`` (3,), ``error_levels_<j>`` (3,) for j = 1, 2, 3, ``reduced_frequencies``
            and ``mach``; empty unless the ``convergence_study`` setting is on.
        """
        if not self.settings.convergence_study:
            return {}
        k = _validate_frequencies(reduced_frequencies)
        base = plan_lattices(k[[0]], _validate_mach(mach), geometry.hinge, self.settings)
        coarsest = base[0].panels[0]
        panels = np.array([coarsest, 2 * coarsest, 4 * coarsest])
        variant = self.settings.model_copy(
            update={
                "max_phase_per_panel": 3.0,
                "max_acoustic_phase_per_panel": 6.0,
                "max_panels": 20000,
            }
        )

        def table(count: int, levels: int) -> ComplexArray:
            settings = variant.model_copy(
                update={
                    "panels": int(count),
                    "richardson_levels": levels,
                    "convergence_study": False,
                }
            )
            a, c = float(geometry.elastic_axis), geometry.hinge
            return _cached_table(float(mach), np.ascontiguousarray(k).tobytes(), a, c, settings)

        reference = table(8 * coarsest, 3)
        scale = np.maximum(np.abs(reference), 0.01 * np.abs(reference).max(axis=2, keepdims=True))
        out: dict[str, Any] = {"panels": panels, "reduced_frequencies": k, "mach": float(mach)}
        for levels in (1, 2, 3):
            out[f"error_levels_{levels}"] = np.array(
                [float(np.max(np.abs(table(int(n), levels) - reference) / scale)) for n in panels]
            )
        return out

    @staticmethod
    def cache_clear() -> None:
        """Forget every cached table."""
        _cached_table.cache_clear()

    @staticmethod
    def cache_info() -> object:
        """Hits and misses of the table cache (``functools.lru_cache`` statistics)."""
        return _cached_table.cache_info()


@hookimpl
def aeroscale_providers() -> list[type[AerodynamicsProvider]]:
    return [DoubletLatticeAerodynamics]
