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
from functools import lru_cache
from typing import Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from aeroscale import hookimpl
from aeroscale.errors import Problem
from aeroscale.model.section import AeroGeometry
from aeroscale.providers import AerodynamicsProvider, CaseContext
from aeroscale.settings import Settings
from aeroscale_aero._dlm_influence import (
    LEVINSON_MIN_PANELS,
    SHIFT_SPAN,
    lattice_loads,
    richardson,
    two_block_kernel,
)
from aeroscale_aero._dlm_lattice import (
    HINGE_TOLERANCE,
    MIN_FLAP_PANELS,
    UNIFORM_SLACK,
    WIDTH_MISMATCH,
    DoubletLatticeSettings,
    Lattice,
    plan_lattices,
    two_block_split,
)

__all__ = [
    "HINGE_TOLERANCE",
    "LEVINSON_MIN_PANELS",
    "MIN_FLAP_PANELS",
    "SHIFT_SPAN",
    "UNIFORM_SLACK",
    "WIDTH_MISMATCH",
    "DoubletLatticeAerodynamics",
    "DoubletLatticeSettings",
    "Lattice",
    "aeroscale_providers",
    "lattice_loads",
    "plan_lattices",
    "richardson",
    "two_block_kernel",
    "two_block_split",
]

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]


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
