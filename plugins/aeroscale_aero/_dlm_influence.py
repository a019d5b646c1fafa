"""Influence and solve numerics of the doublet lattice (:mod:`aeroscale_aero.dlm`).

The kernel matrix of one lattice (Toeplitz for a uniform lattice; two Toeplitz blocks and
shift-expanded off-diagonal blocks for a two-block one), its solution for the panel doublets,
the loads they carry, and the Richardson extrapolation over lattices N, 2N, 4N.
Derivation: docs/theory.md.
"""

from __future__ import annotations

import math
from functools import lru_cache
from typing import Any

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view
from numpy.typing import NDArray
from scipy.linalg import solve_toeplitz

from aeroscale_aero._dlm_lattice import HINGE_TOLERANCE
from aeroscale_aero._possio import kernel, kernel_slopes

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]

#: Lattices with more panels than this are solved by Levinson recursion instead of LU.
LEVINSON_MIN_PANELS = 64
#: Largest half-spread δ of the width-mismatch shifts along one diagonal, relative to the
#: separation x̄ and to the wake wavelength β²/k, for which the kernel is expanded in the shift
#: (one exact value per diagonal, relative error ≤ ratio³/6 ≈ 2·10⁻⁸); beyond it every value
#: is evaluated. Planned lattices (widths within 0.5 %) at k ≤ 2 stay near 0.0025.
SHIFT_SPAN = 0.005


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
