"""Aeroelastic state space, Eqs. (5)–(9).

State x = {q, q', η_a} with q = {ξ, α, β}, primes d/dt̄ and η_a the n·n_lag aerodynamic lag
states of Eq. (5). With [M] = M̄ − C₂/(πμ), [C] = C̄ − (V̄/πμ) C₁, [K] = K̄ − (V̄²/πμ) C₀ and
[D] = (V̄²/πμ) D̄:

    A(V̄) = [[0, I, 0], [−M⁻¹K, −M⁻¹C, M⁻¹D], [0, E, V̄ R]]      (Eq. 7)
    B      = [[0], [M⁻¹ e], [0]]                                  (Eq. 9)

where e is the generalized-force direction of the control (e_β = {0, 0, 1} for a hinge
moment on the flap). Eigenvalues of A are in units of ω_α (t̄ time).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import NDArray

from aeroscale.contracts import RationalApproximation
from aeroscale.model.section import TypicalSection

Matrix = NDArray[np.float64]


@dataclass(frozen=True)
class AeroelasticModel:
    """The section and its rational aerodynamics; builds A(V̄) and B for any speed.

    Attributes
    ----------
    section : TypicalSection
    rfa : RationalApproximation
    """

    section: TypicalSection
    rfa: RationalApproximation

    @property
    def dof(self) -> int:
        return self.section.dof

    @property
    def n_states(self) -> int:
        return 2 * self.dof + self.rfa.n_lag_states

    def aerodynamic_mass_matrix(self) -> Matrix:
        """[M] = M̄ − C₂/(πμ), shape (n, n) (independent of speed)."""
        return self.section.mass_matrix() - self.rfa.c2 / (np.pi * self.section.mass_ratio)

    def system_matrix(self, speed: float) -> Matrix:
        """A(V̄) of Eq. (7), shape (n_states, n_states)."""
        a0, a1, a2 = self.speed_polynomial
        return a0 + speed * a1 + speed**2 * a2

    def system_matrices(self, speeds: NDArray[np.float64]) -> NDArray[np.float64]:
        """A(V̄) for many speeds, shape (ns, n_states, n_states)."""
        a0, a1, a2 = self.speed_polynomial
        v = np.asarray(speeds, dtype=float)[:, None, None]
        return np.asarray(a0 + v * a1 + v**2 * a2)

    @cached_property
    def speed_polynomial(self) -> tuple[Matrix, Matrix, Matrix]:
        """(A₀, A₁, A₂) with A(V̄) = A₀ + V̄ A₁ + V̄² A₂.

        [M] does not depend on V̄, [C] is affine in V̄, [K] and [D] are quadratic and the lag
        block is linear, so Eq. (7) is exactly a quadratic matrix polynomial in V̄.
        """
        n, n_lag, size = self.dof, self.rfa.n_lag_states, self.n_states
        q = 1.0 / (np.pi * self.section.mass_ratio)
        mass = self.aerodynamic_mass_matrix()
        a0, a1, a2 = (np.zeros((size, size)) for _ in range(3))
        a0[:n, n : 2 * n] = np.eye(n)
        a0[n : 2 * n, :n] = -np.linalg.solve(mass, self.section.stiffness_matrix())
        a2[n : 2 * n, :n] = np.linalg.solve(mass, q * self.rfa.c0)
        a0[n : 2 * n, n : 2 * n] = -np.linalg.solve(mass, self.section.damping_matrix())
        a1[n : 2 * n, n : 2 * n] = np.linalg.solve(mass, q * self.rfa.c1)
        if n_lag:
            a2[n : 2 * n, 2 * n :] = np.linalg.solve(mass, q * self.rfa.d)
            a0[2 * n :, n : 2 * n] = self.rfa.e
            a1[2 * n :, 2 * n :] = self.rfa.r
        return a0, a1, a2

    def input_matrix(self, force_directions: Matrix) -> Matrix:
        """B of Eq. (9) for generalized-force directions, shape (n_states, n_inputs).

        Parameters
        ----------
        force_directions : ndarray, shape (n, n_inputs)
            Column j is the nondimensional generalized force of unit input j on {ξ, α, β}
            (e.g. e_β for a hinge moment H̄ = H/(m b² ω_α²) on the flap).
        """
        n = self.dof
        directions = np.asarray(force_directions, dtype=float).reshape(n, -1)
        b = np.zeros((self.n_states, directions.shape[1]))
        b[n : 2 * n] = np.linalg.solve(self.aerodynamic_mass_matrix(), directions)
        return b
