"""Names for the columns of a root locus: the structural mode each one is, or an aerodynamic lag.

Plain numerics, no plotting: the report's figures colour and label roots with these names, so a
mode keeps one colour in the V-g, V-f and root-locus diagrams (open and closed loop).

A column of a tracked locus (:class:`~aeroscale.model.stability.RootLocus`) follows one root
over the speeds. At the lowest speed the aerodynamic coupling is weakest, so each oscillatory
root in the upper half plane is matched (one to one, nearest frequency) to an in-vacuo mode of
the section, M̄ q'' + K̄ q = 0; the mode is named after its dominant degree of freedom, the one
holding the largest share of its kinetic energy (v_i (M̄ v)_i). Roots in the lower half plane
are the conjugates (drawn nowhere: V-g and V-f use |Im λ|); real roots and oscillatory roots
left unmatched are the aerodynamic lag states' (and, at higher speeds, real structural roots).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from aeroscale.contracts import DOF_NAMES
from aeroscale.model.root_loci import assign  # SciPy's optimum without importing scipy.optimize
from aeroscale.model.section import TypicalSection

#: |Im λ|/ω_α below this at the naming speed: a real root (the lag states' roots are real).
REAL_ROOT = 1e-4

LAG = "aerodynamic lag"
CONJUGATE = "conjugate"


@dataclass(frozen=True)
class ModeNames:
    """What each column of a locus is.

    Attributes
    ----------
    names : tuple of str
        Per column: a DOF name (``"plunge"``, ``"pitch"``, ``"flap"``), :data:`LAG`, or
        :data:`CONJUGATE` (the lower-half-plane twin of another column).
    structural : tuple of str
        The structural mode names, in in-vacuo frequency order (this order sets the colours).
    """

    names: tuple[str, ...]
    structural: tuple[str, ...]

    def columns(self, name: str) -> list[int]:
        return [j for j, n in enumerate(self.names) if n == name]


def in_vacuo_modes(section: TypicalSection) -> tuple[NDArray[np.float64], tuple[str, ...]]:
    """In-vacuo frequencies ω/ω_α (ascending) and each mode's dominant DOF name.

    Two modes dominated by the same DOF keep distinct names (``"pitch"``, ``"pitch 2"``).
    """
    mass, stiffness = section.mass_matrix(), section.stiffness_matrix()
    # K v = ω² M v through M = L Lᵀ with NumPy (vectors M-orthonormal, as scipy.linalg.eigh
    # gives them): the report names modes from a stored run, and importing scipy.linalg for
    # a 3 × 3 problem would cost it 0.2–0.3 s of start-up (docs/report.md, "Cost")
    lower = np.linalg.cholesky(mass)
    inverse = np.linalg.inv(lower)
    squares, unit = np.linalg.eigh(inverse @ stiffness @ inverse.T)
    vectors = inverse.T @ unit
    frequencies = np.sqrt(np.maximum(squares, 0.0))
    names: list[str] = []
    for i in range(len(frequencies)):
        v = vectors[:, i]
        energy = np.abs(v * (mass @ v))
        name = DOF_NAMES[int(np.argmax(energy))]
        count = sum(1 for n in names if n.split(" ")[0] == name)
        names.append(name if count == 0 else f"{name} {count + 1}")
    return frequencies, tuple(names)


def name_columns(eigenvalues: NDArray[np.complex128], section: TypicalSection) -> ModeNames:
    """Name the columns of ``eigenvalues`` (shape (n_speeds, n_roots), t̄ units).

    The naming speed is the first row in which every root is finite.
    """
    frequencies, structural = in_vacuo_modes(section)
    rows = np.flatnonzero(np.all(np.isfinite(eigenvalues), axis=1))
    n_roots = eigenvalues.shape[1]
    if rows.size == 0:
        return ModeNames((LAG,) * n_roots, structural)
    roots = eigenvalues[rows[0]]
    names = [LAG if abs(r.imag) <= REAL_ROOT else CONJUGATE for r in roots]
    upper = [j for j, r in enumerate(roots) if r.imag > REAL_ROOT]
    if upper:
        cost = np.abs(roots[upper].imag[:, None] - frequencies[None, :])
        picked, modes = assign(cost)
        for p, m in zip(picked, modes, strict=True):
            names[upper[p]] = structural[m]
        for p in set(range(len(upper))) - set(picked.tolist()):
            names[upper[p]] = LAG
    return ModeNames(tuple(names), structural)


def match_columns(
    eigenvalues: NDArray[np.complex128], reference: NDArray[np.complex128], names: ModeNames
) -> ModeNames:
    """Names of another locus's columns (e.g. the closed loop's) by nearest root to a named
    reference locus (the open loop's) at the first speed both have finite.

    Columns beyond the reference's count (e.g. actuator states) are named :data:`LAG`.
    """
    rows = np.flatnonzero(
        np.all(np.isfinite(eigenvalues), axis=1) & np.all(np.isfinite(reference), axis=1)
    )
    n_roots = eigenvalues.shape[1]
    if rows.size == 0:
        return ModeNames((LAG,) * n_roots, names.structural)
    row = rows[0]
    cost = np.abs(eigenvalues[row][:, None] - reference[row][None, :])
    picked, ref = assign(cost)
    out = [LAG] * n_roots
    for p, r in zip(picked, ref, strict=True):
        out[p] = names.names[r]
    return ModeNames(tuple(out), names.structural)
