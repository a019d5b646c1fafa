"""An independent k method (ζ = 0) and random typical sections, for the flutter tests.

k method: with C̄ = 0 and p = iω = ikV̄ on the imaginary axis, the flutter equation
M̄p² + K̄ − (V̄²/πμ)Q(k) = 0 divided by V̄² is the generalized eigenproblem

    Λ K̄ v = (k² M̄ + Q(k)/πμ) v,    Λ = 1/V̄²,

so a neutral point is a k where an eigenvalue Λ_j(k) is real and positive: V̄ = Λ^(−1/2),
ω = kV̄. It needs no iteration on k and no tracking in V̄, so it checks the p-k search where
it is exact (ζ = 0). Branches are followed over a dense k grid by least-distance pairing and
each sign change of Im Λ_j is refined by bisection.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from scipy.optimize import brentq, linear_sum_assignment

from aeroscale.model.section import FlapProperties, TypicalSection


def _lambdas(section: TypicalSection, loads: Callable, k: np.ndarray) -> np.ndarray:
    q = np.asarray(loads(k), dtype=complex).reshape(k.size, section.dof, section.dof)
    rhs = k[:, None, None] ** 2 * section.mass_matrix() + q / (np.pi * section.mass_ratio)
    return np.linalg.eigvals(np.linalg.solve(section.stiffness_matrix(), rhs))


def k_method_neutral_points(
    section: TypicalSection,
    loads: Callable,
    k_range: tuple[float, float] = (1e-4, 10.0),
    points: int = 4000,
) -> list[tuple[float, float]]:
    """Every neutral point (V̄, ω/ω_α) of a ζ = 0 section over ``k_range``, by speed."""
    assert section.damping_ratio == 0.0
    k = np.geomspace(*k_range, points)
    values = _lambdas(section, loads, k)
    for i in range(1, k.size):
        _, cols = linear_sum_assignment(np.abs(values[i - 1][:, None] - values[i][None, :]))
        values[i] = values[i, cols]
    out = []
    for j in range(section.dof):
        im = values[:, j].imag
        for i in np.flatnonzero(np.sign(im[:-1]) * np.sign(im[1:]) < 0):

            def branch(kk: float, i: int = i, j: int = j) -> complex:
                found = _lambdas(section, loads, np.array([kk]))[0]
                guess = values[i, j] + (kk - k[i]) / (k[i + 1] - k[i]) * (
                    values[i + 1, j] - values[i, j]
                )
                return complex(found[np.argmin(np.abs(found - guess))])

            kc = brentq(lambda kk: branch(kk).imag, k[i], k[i + 1], xtol=1e-14, rtol=1e-13)
            lam = branch(kc).real
            if lam > 0.0:
                speed = 1.0 / np.sqrt(lam)
                out.append((float(speed), float(kc * speed)))
    return sorted(out)


def section(
    mass_ratio: float,
    elastic_axis: float,
    static_moment: float,
    radius_of_gyration_sq: float,
    plunge_frequency_ratio: float,
    damping_ratio: float = 0.0,
    flap: tuple[float, float, float, float] | None = None,
) -> TypicalSection:
    """A section; ``flap`` = (hinge, static_moment, radius_of_gyration_sq, frequency_ratio)."""
    return TypicalSection(
        mass_ratio,
        elastic_axis,
        static_moment,
        radius_of_gyration_sq,
        plunge_frequency_ratio,
        damping_ratio,
        None if flap is None else FlapProperties(*flap),
    )
