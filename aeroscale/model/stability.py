"""Open-loop stability: root loci over V̄, flutter and divergence, by the p and p-k methods.

Eigenvalues are in t̄ units (multiples of ω_α): a root λ = σ + iω has frequency ratio ω/ω_α = ω.

* **p method** — eigenvalues of the RFA state space A(V̄) (Eq. 7) on an adaptive sweep
  (:mod:`aeroscale.model.root_loci`). Every crossing of Re λ = 0 by an oscillatory root is
  bracketed on the sweep and refined by :func:`find_root` (false position with bisection
  safeguards); flutter is the first destabilising one.
* **p-k method** — every p-k root at every speed, det(M̄p² + C̄p + K̄ − (V̄²/πμ) Q(k)) = 0
  with k = Im(p)/V̄ and the exact Q(k), found independently of other speeds
  (:mod:`aeroscale.model.pk`), tracked from the still-air roots on an adaptive sweep.
* **Divergence** — static instability: det(K̄ − (V̄²/πμ) Q(0)) = 0, the generalized eigenvalue
  problem K̄ v = λ Q(0) v with V̄_D = √(πμλ) for the lowest real λ > 0. The RFA holds
  C₀ = Q(0), so both methods share this exact answer (the p method's real root through zero).
"""

from __future__ import annotations

import itertools
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from aeroscale.model import pk, root_loci
from aeroscale.model.section import TypicalSection
from aeroscale.model.statespace import AeroelasticModel

ComplexArray = NDArray[np.complex128]
FloatArray = NDArray[np.float64]
#: Q(k) for an array of k, shape (nk, n, n).
LoadsFunction = Callable[[FloatArray], ComplexArray]

#: |Im λ| below this (in units of ω_α) counts as a real root.
OSCILLATORY = 1e-6
#: Points of the p-k loads table (LoadsInterpolant), and where it turns sparser.
POINTS = 160
K_DENSE = 2.0


@dataclass(frozen=True)
class RootLocus:
    """Eigenvalues against speed, tracked so that column j follows one root.

    Attributes
    ----------
    speeds : ndarray, shape (ns,)
        V̄.
    eigenvalues : ndarray, shape (ns, n_roots), complex
        In t̄ units.
    method : str
        ``"p"`` or ``"pk"``.
    """

    speeds: FloatArray
    eigenvalues: ComplexArray
    method: str

    @property
    def damping(self) -> FloatArray:
        """g = 2σ/|ω| per root (the V-g diagram), shape (ns, n_roots); NaN for real roots."""
        omega = np.abs(self.eigenvalues.imag)
        with np.errstate(divide="ignore", invalid="ignore"):
            g = np.where(omega > OSCILLATORY, 2.0 * self.eigenvalues.real / omega, np.nan)
        return np.asarray(g)

    @property
    def frequency(self) -> FloatArray:
        """ω/ω_α per root (the V-f diagram), shape (ns, n_roots)."""
        return np.abs(self.eigenvalues.imag)


@dataclass(frozen=True)
class FlutterPoint:
    """The lowest-speed flutter crossing.

    Attributes
    ----------
    speed : float
        V̄_F.
    frequency_ratio : float
        ω_F/ω_α.
    eigenvalue : complex
        The crossing root at V̄_F (real part ≈ 0).
    mode_shape : ndarray, shape (n,), complex
        {ξ, α, β} of the flutter mode, scaled so its largest component is 1.
    mode : int
        Index of the crossing root (column of the root locus; for p-k the still-air root
        index, ascending frequency).
    direction : str
        ``"destabilising"`` (Re λ goes from ≤ 0 to > 0 as V̄ grows) or ``"re-stabilising"``.
    """

    speed: float
    frequency_ratio: float
    eigenvalue: complex
    mode_shape: ComplexArray
    mode: int
    direction: str = "destabilising"

    @property
    def reduced_frequency(self) -> float:
        return self.frequency_ratio / self.speed


@dataclass(frozen=True)
class DivergencePoint:
    """The lowest divergence speed.

    Attributes
    ----------
    speed : float
        V̄_D.
    mode_shape : ndarray, shape (n,)
        Static mode {ξ, α, β}, largest component 1.
    """

    speed: float
    mode_shape: FloatArray


def _normalise(vector: NDArray[np.complexfloating] | NDArray[np.floating]) -> ComplexArray:
    v = np.asarray(vector, dtype=complex)
    return np.asarray(v / v[np.argmax(np.abs(v))])


def track(previous: ComplexArray, current: ComplexArray) -> NDArray[np.intp]:
    """Permutation of ``current`` that continues ``previous``: the least-total-distance
    pairing (:func:`aeroscale.model.root_loci.assign`)."""
    cost = np.abs(previous[:, None] - current[None, :])
    rows, cols = root_loci.assign(np.where(np.isfinite(cost), cost, np.inf))
    permutation = np.empty(previous.size, dtype=np.intp)
    permutation[rows] = cols
    return permutation


def find_root(
    f: Callable[[float], float], low: float, high: float, xtol: float, smooth: bool = False
) -> float:
    """A root of ``f`` bracketed by [low, high], to within ``xtol``.

    False position with the Illinois modification, falling back to a bisection step whenever
    a step fails to halve the bracket, so convergence is never slower than bisection.
    (SciPy's ``brentq`` would do; this avoids importing ``scipy.optimize`` at start-up.)

    ``smooth``: for an ``f`` that is smooth across the bracket (a root's real part along a
    continued branch), bisect only after two steps that together failed to halve the
    bracket, and stop at an evaluated point as soon as the secant estimate of its distance
    to the zero, |f(x)| divided by the bracket's slope, is below ``xtol``; every other step
    bisects otherwise. Both keep the zero inside the bracket at every step.
    """
    f_low, f_high = f(low), f(high)
    if f_low == 0.0:
        return low
    if f_high == 0.0:
        return high
    if (f_low > 0.0) == (f_high > 0.0):
        raise ValueError(f"no sign change in [{low}, {high}]")
    side = 0
    widths = [np.inf, np.inf, high - low]  # the bracket's widths, last three steps
    for step in range(400):
        width = high - low
        if width <= xtol:
            break
        # smooth: bisect when the last two steps together failed to halve the bracket.
        bisect = width > 0.5 * widths[-3] if smooth else bool(step % 2)
        if bisect:
            x = 0.5 * (low + high)
        else:
            x = (low * f_high - high * f_low) / (f_high - f_low)
            if not low < x < high:
                x = 0.5 * (low + high)
        slope = abs((f_high - f_low) / width)
        fx = f(x)
        if fx == 0.0 or (smooth and abs(fx) <= xtol * slope):
            return x
        if (fx > 0.0) == (f_high > 0.0):
            high, f_high = x, fx
            if side == -1:
                f_low *= 0.5
            side = -1
        else:
            low, f_low = x, fx
            if side == 1:
                f_high *= 0.5
            side = 1
        widths = [widths[-2], widths[-1], high - low]
    return 0.5 * (low + high)


def p_root_locus(model: AeroelasticModel, speeds: FloatArray) -> RootLocus:
    """Eigenvalues of A(V̄) at exactly ``speeds`` (ns,), tracked root by root."""
    speeds = np.asarray(speeds, dtype=float)
    sets = _p_roots(model)(speeds)
    first = sets[0]
    sets[0] = first[np.lexsort((first.real, -np.abs(first.imag)))]
    eigenvalues, _ = root_loci.track_sets(speeds, sets)
    return RootLocus(speeds, eigenvalues, "p")


def _p_roots(model: AeroelasticModel, upper: bool = False) -> root_loci.RootsAt:
    def roots(speeds: FloatArray) -> list[ComplexArray]:
        values = np.linalg.eigvals(model.system_matrices(speeds)).astype(complex)
        if upper:
            return [v[v.imag > OSCILLATORY] for v in values]
        return list(values)

    return roots


def p_sweep(
    model: AeroelasticModel, low: float, high: float, steps: int = 0, upper: bool = False
) -> RootLocus:
    """Root locus of A(V̄) on an adaptive grid over [low, high] (``steps`` equal steps merged
    with a geometric grid, then refined where roots move fast or near Re λ = 0).

    ``upper``: only the oscillatory roots of the upper half-plane (enough for crossings, and
    free of the repeated real lag roots that make the pairing contested).
    """
    roots = _p_roots(model, upper)
    speeds, sets, _ = root_loci.adaptive(roots, root_loci.initial_grid(low, high, steps))
    first = sets[0]
    sets[0] = first[np.lexsort((first.real, -np.abs(first.imag)))]
    eigenvalues, _ = root_loci.track_sets(speeds, sets)
    return RootLocus(speeds, eigenvalues, "p")


#: :func:`p_flutter_near` sweeps the starting grid's steps over near/NEAR_SPAN … near·NEAR_SPAN
#: (between the shipped cases' matched-point iterates V̄_F moves by 6.4 % at most, from M = 0
#: to the first estimate).
NEAR_SPAN = 1.1


def p_flutter_near(
    model: AeroelasticModel,
    low: float,
    high: float,
    near: float,
    tolerance: float = 1e-6,
    steps: int = 0,
) -> FlutterPoint | None:
    """The first destabilising crossing that :func:`p_sweep` ``(model, low, high, steps)`` and
    :func:`p_crossings` would find, if it lies near ``near``, at a fraction of their cost.

    Only the starting grid's steps over near/NEAR_SPAN … near·NEAR_SPAN and one step either
    side are swept. Each step is halved by a rule of its two ends alone
    (:func:`root_loci.adaptive`), so these steps are refined exactly as in the full sweep
    (short of its MAX_SPEEDS cap), the crossing's bracket is the same grid
    step with the same roots at its ends, and its refinement (the same :func:`p_crossings`)
    gives the same speed, to the last bit. What the window cannot see is a crossing below it:
    ``None`` when an oscillatory root is already unstable at the window's first speed or none
    crosses inside it (the caller then sweeps in full), and a caller that must be sure
    compares with the full search (:func:`aeroscale.analysis.matched.matched_flutter` does at
    the matched Mach number).
    """
    grid = root_loci.initial_grid(low, high, steps)
    start = int(np.searchsorted(grid, near / NEAR_SPAN)) - 1
    stop = int(np.searchsorted(grid, near * NEAR_SPAN)) + 1
    window = grid[max(start, 0) : stop + 1]
    if window.size < 2:
        return None
    speeds, sets, _ = root_loci.adaptive(_p_roots(model), window)
    first = sets[0]
    if np.any((first.imag > OSCILLATORY) & (first.real > 0.0)):
        return None
    sets[0] = first[np.lexsort((first.real, -np.abs(first.imag)))]
    eigenvalues, _ = root_loci.track_sets(speeds, sets)
    return first_flutter(p_crossings(model, RootLocus(speeds, eigenvalues, "p"), tolerance))


def _max_oscillatory_real(model: AeroelasticModel, speed: float) -> float:
    roots = np.linalg.eigvals(model.system_matrix(speed))
    oscillatory = roots[np.abs(roots.imag) > OSCILLATORY]
    return float(oscillatory.real.max()) if oscillatory.size else -np.inf


def _refine(
    locus: RootLocus,
    step: int,
    column: int,
    direction: str,
    solve: Callable[[float, complex], complex | None],
    tolerance: float,
    smooth: bool = False,
) -> tuple[float, complex] | None:
    """Refine the crossing of ``column`` between sweep speeds ``step`` and ``step + 1``.

    ``solve(v, guess)`` returns the root at v continuing ``guess`` (the chord between the
    bracket's roots); the crossing is where its real part is zero, to ``tolerance``/10
    (``smooth``: :func:`find_root`'s mode for a smooth real part).
    """
    low, high = float(locus.speeds[step]), float(locus.speeds[step + 1])
    start = complex(locus.eigenvalues[step, column])
    end = complex(locus.eigenvalues[step + 1, column])
    solved: dict[float, complex] = {}

    def root(v: float) -> complex:
        if v in solved:
            return solved[v]
        guess = start + (v - low) / (high - low) * (end - start)
        found = solve(v, guess)
        if found is None:
            raise ValueError("root lost")
        solved[v] = found
        return found

    def growth(v: float) -> float:
        if v <= low:
            return start.real
        if v >= high:
            return end.real
        return root(v).real

    try:
        speed = find_root(growth, low, high, tolerance * 0.1, smooth)
        value = root(speed) if low < speed < high else (start if speed <= low else end)
    except ValueError:
        return None
    return speed, value


def p_crossings(
    model: AeroelasticModel, locus: RootLocus, tolerance: float = 1e-6
) -> list[FlutterPoint]:
    """Every crossing of Re λ = 0 by an oscillatory root of a p-method locus, by speed."""

    def solve(v: float, guess: complex) -> complex:
        found = np.linalg.eigvals(model.system_matrix(v))
        return complex(found[np.argmin(np.abs(found - guess))])

    out = []
    for step, column, direction in root_loci.brackets(locus.eigenvalues):
        refined = _refine(locus, step, column, direction, solve, tolerance)
        if refined is None:
            continue
        speed, root = refined
        values, vectors = np.linalg.eig(model.system_matrix(speed))
        k = int(np.argmin(np.abs(values - (root if root.imag > 0 else root.conjugate()))))
        out.append(
            FlutterPoint(
                speed=speed,
                frequency_ratio=float(abs(values[k].imag)),
                eigenvalue=complex(values[k]),
                mode_shape=_normalise(vectors[: model.dof, k]),
                mode=int(column),
                direction=direction,
            )
        )
    return sorted(out, key=lambda c: c.speed)


def first_flutter(crossings: list[FlutterPoint]) -> FlutterPoint | None:
    """The lowest-speed destabilising crossing, or ``None``."""
    up = [c for c in crossings if c.direction == "destabilising"]
    return min(up, key=lambda c: c.speed) if up else None


def p_flutter(
    model: AeroelasticModel, locus: RootLocus, tolerance: float = 1e-6
) -> FlutterPoint | None:
    """Lowest flutter crossing on a p-method root locus, refined to ``tolerance`` in V̄.

    A crossing is a tracked oscillatory root going from Re λ ≤ 0 at one sweep speed to
    Re λ > 0 at the next. A root that is already unstable at the first speed is not a
    crossing inside the interval (the engine notes it). Returns ``None`` if no root crosses.
    """
    return first_flutter(p_crossings(model, locus, tolerance))


def divergence(
    section: TypicalSection, steady_loads: FloatArray, speeds: tuple[float, float]
) -> DivergencePoint | None:
    """Lowest divergence speed in ``speeds`` = (V̄_min, V̄_max), exactly.

    Parameters
    ----------
    section : TypicalSection
    steady_loads : ndarray, shape (n, n)
        Q(0), real.
    speeds : tuple
        The interval searched.
    """
    import scipy.linalg  # lazy: a stored run's report uses the result types only

    stiffness = section.stiffness_matrix()
    values, vectors = scipy.linalg.eig(stiffness, np.asarray(steady_loads, dtype=float))
    found = []
    for value, vector in zip(values, vectors.T, strict=True):
        if not np.isfinite(value) or abs(value.imag) > 1e-9 * max(abs(value.real), 1.0):
            continue
        if value.real <= 0.0:
            continue
        speed = float(np.sqrt(np.pi * section.mass_ratio * value.real))
        if speeds[0] <= speed <= speeds[1]:
            found.append((speed, vector))
    if not found:
        return None
    speed, vector = min(found, key=lambda item: item[0])
    shape = _normalise(vector)
    return DivergencePoint(speed=speed, mode_shape=np.asarray(shape.real))


class LoadsInterpolant:
    """Q(k) on a grid, interpolated by not-a-knot cubic splines in k (for the p-k method).

    The grid is k = 0, four points from 10⁻⁵ and a geometric grid from 10⁻³ to ``k_max``: the
    k log k behaviour of the circulatory loads near zero is resolved.
    Beyond ``k_max`` the end value is held. The spline's second derivatives are solved here
    (one small dense system) rather than by ``scipy.interpolate``, whose import alone costs
    0.3 s of every p-k run. The ends are not-a-knot, as ``CubicSpline`` defaults to: a
    natural end would force Q″ = 0 where Q ≈ −k²C₂ has Q″ = −2C₂ (5·10⁻³ relative error
    near k_max, tests/test_stability.py).
    """

    def __init__(
        self,
        loads: LoadsFunction,
        k_max: float,
        points: int = POINTS,
        k_min: float = 0.0,
        grid: FloatArray | None = None,
    ):
        if grid is not None:  # a given grid (e.g. an RFA's fit table), ascending
            grid = np.asarray(grid, dtype=float)
        elif k_min > 0.0:  # a local table, geometric over [k_min, k_max]
            grid = np.geomspace(k_min, k_max, points)
        else:
            grid = _table_grid(k_max, points)
        self.k_min = float(grid[0])
        table = np.asarray(loads(grid), dtype=complex)
        self.k_max = float(k_max)
        self.grid = grid
        self.table = table
        m = grid.size
        y = table.reshape(m, -1)
        h = np.diff(grid)
        # Second derivatives s_i: continuity of the slope at the interior knots; continuity
        # of the third derivative at the second and the second-to-last knots (not-a-knot).
        # The matrix is pentadiagonal (the not-a-knot rows reach two off the diagonal), stored
        # as LAPACK bands: banded[2 + r − c, c] = A[r, c]. A banded solve is O(m); the dense
        # one it replaces was O(m³) and, as a multithreaded LAPACK call, 10–50 ms on a loaded
        # machine (docs/performance.md).
        banded = np.zeros((5, m))
        rhs = np.zeros_like(y)
        i = np.arange(1, m - 1)
        banded[3, i - 1] = h[:-1]  # A[i, i − 1]
        banded[2, i] = 2.0 * (h[:-1] + h[1:])  # A[i, i]
        banded[1, i + 1] = h[1:]  # A[i, i + 1]
        rhs[1:-1] = 6.0 * ((y[2:] - y[1:-1]) / h[1:, None] - (y[1:-1] - y[:-2]) / h[:-1, None])
        banded[2, 0], banded[1, 1], banded[0, 2] = h[1], -(h[0] + h[1]), h[0]  # A[0, :3]
        banded[4, m - 3], banded[3, m - 2] = h[-1], -(h[-2] + h[-1])  # A[m − 1, m − 3 : m − 1]
        banded[2, m - 1] = h[-2]  # A[m − 1, m − 1]
        import scipy.linalg  # lazy, as above

        self._second = scipy.linalg.solve_banded((2, 2), banded, rhs, check_finite=False)
        self._h = h
        self._values = y

    def __call__(self, k: float | FloatArray) -> ComplexArray:
        """Q at k (scalar: shape (n, n); array: shape (nk, n, n))."""
        # np.minimum/np.maximum, not np.clip: the same values at a fraction of the call
        # overhead (this runs once per batch of a p-k sweep's eigenproblems).
        kk = np.minimum(np.maximum(np.asarray(k, dtype=float), self.k_min), self.k_max)
        scalar = kk.ndim == 0
        kk = np.atleast_1d(kk)
        i = np.searchsorted(self.grid, kk, side="right") - 1
        i = np.minimum(np.maximum(i, 0), self.grid.size - 2)
        h = self._h[i][:, None]
        a = (self.grid[i + 1][:, None] - kk[:, None]) / h
        b = 1.0 - a
        y, m2 = self._values, self._second
        out = a * y[i] + b * y[i + 1] + ((a**3 - a) * m2[i] + (b**3 - b) * m2[i + 1]) * h * h / 6.0
        shape = self.table.shape[1:]
        result = out.reshape(kk.size, *shape)
        return np.asarray(result[0] if scalar else result)

    def scaled(self, matrix: FloatArray) -> LoadsFunction:
        """k ↦ ``matrix`` · Q(k), shape (nk, n, n), for arrays of k: the same spline.

        Each interval's cubic is stored as matrix-premultiplied power coefficients in
        t = k − k_i (Horner), so an evaluation is four gathers and three multiply-adds,
        with no matrix product per call: what :meth:`aeroscale.model.pk.PkSystem.frozen`
        evaluates at every frozen-k eigenproblem batch.
        """
        matrix = np.asarray(matrix, dtype=float)
        n = matrix.shape[0]
        h = self._h[:, None]
        y, m2 = self._values, self._second
        # S = y_i + B t + C t² + D t³ on [k_i, k_i+1]: the form __call__ evaluates, expanded.
        powers = (
            y[:-1],
            (y[1:] - y[:-1]) / h - h * (2.0 * m2[:-1] + m2[1:]) / 6.0,
            0.5 * m2[:-1],
            (m2[1:] - m2[:-1]) / (6.0 * h),
        )
        coefficients = np.stack(
            [np.ascontiguousarray(np.matmul(matrix, c.reshape(-1, n, n))) for c in powers]
        )
        return ScaledSpline(self.grid, coefficients, self.k_min, self.k_max)


class ScaledSpline:
    """k ↦ M·Q(k) as a piecewise cubic: what :meth:`LoadsInterpolant.scaled` returns.

    ``coefficients[m, i]`` (shape (4, pieces, n, n)) is the t^m coefficient of the piece
    [grid[i], grid[i+1]] in t = k − grid[i]; below ``k_min`` and above ``k_max`` the end
    values are held. The pieces are public so that :mod:`aeroscale.model.pk_enclosure` can
    expand the frozen-k companion exactly as a matrix polynomial in k.
    """

    def __init__(self, grid: FloatArray, coefficients: ComplexArray, k_min: float, k_max: float):
        self.grid = np.asarray(grid, dtype=float)
        self.coefficients = np.asarray(coefficients, dtype=complex)
        self.k_min = float(k_min)
        self.k_max = float(k_max)
        self._last = self.grid.size - 2

    def __call__(self, k: FloatArray) -> ComplexArray:
        c0, c1, c2, c3 = self.coefficients
        kk = np.minimum(np.maximum(np.asarray(k, dtype=float).ravel(), self.k_min), self.k_max)
        i = np.minimum(np.searchsorted(self.grid, kk, side="right") - 1, self._last)
        t = (kk - self.grid[i])[:, None, None]
        return np.asarray(c0[i] + t * (c1[i] + t * (c2[i] + t * c3[i])))


def _table_grid(k_max: float, points: int) -> FloatArray:
    """k = 0, four points in [10⁻⁵, 10⁻³), then geometric to K_DENSE and (a third as dense
    per decade, where the loads are smooth and, for a lattice, costly) on to ``k_max``."""
    low = [0.0, *np.geomspace(1e-5, 1e-3, 5)[:-1]]
    dense_top = min(K_DENSE, k_max)
    decades = np.log10(dense_top / 1e-3) + np.log10(k_max / dense_top) / 3.0
    per_decade = (points - len(low)) / decades
    n_dense = points - len(low)
    if k_max > dense_top:
        n_dense = max(2, min(n_dense - 1, round(per_decade * np.log10(dense_top / 1e-3)) + 1))
    dense = np.geomspace(1e-3, dense_top, n_dense)
    n_sparse = points - len(low) - n_dense
    sparse = np.geomspace(dense_top, k_max, n_sparse + 1)[1:] if k_max > dense_top else np.zeros(0)
    return np.concatenate([low, dense, sparse])


def _pk_system(
    section: TypicalSection, q_of_k: LoadsFunction, apparent_mass: FloatArray | None
) -> pk.PkSystem:
    def loads(k: FloatArray) -> ComplexArray:
        return np.asarray(q_of_k(k), dtype=complex).reshape(np.size(k), section.dof, section.dof)

    return pk.PkSystem.build(section, loads, apparent_mass)


def pk_root_locus(
    section: TypicalSection,
    q_of_k: LoadsFunction,
    speeds: FloatArray,
    apparent_mass: FloatArray | None = None,
) -> RootLocus:
    """Every p-k root at exactly ``speeds`` (ns,), tracked from the still-air roots."""
    system = _pk_system(section, q_of_k, apparent_mass)
    speeds = np.asarray(speeds, dtype=float)
    eigenvalues, _ = root_loci.track_sets(speeds, pk.roots_at(system, speeds), system.still_air)
    return RootLocus(speeds, eigenvalues, "pk")


def pk_sweep(system: pk.PkSystem, low: float, high: float) -> tuple[RootLocus, bool, int]:
    """p-k root locus on an adaptive grid over [low, high].

    Returns
    -------
    locus, complete, lost
        ``complete``: the refinement met its criteria everywhere; ``lost``: how many columns
        ended before ``high`` (a root that vanished between two speeds, e.g. at a fold).
    """
    speeds, sets, complete = root_loci.adaptive(
        lambda v: pk.roots_at(system, v),
        root_loci.initial_grid(low, high),
        lambda v, below, above: pk.roots_between(system, v, below, above),
    )
    eigenvalues, lost = root_loci.track_sets(speeds, sets, system.still_air)
    return RootLocus(speeds, eigenvalues, "pk"), complete, len(lost)


def pk_crossings(
    system: pk.PkSystem, locus: RootLocus, tolerance: float = 1e-6
) -> list[FlutterPoint]:
    """Every crossing of Re p = 0 by an oscillatory p-k root, by speed."""
    out = []
    for step, column, direction in root_loci.brackets(locus.eigenvalues):
        refined = _refine(
            locus,
            step,
            column,
            direction,
            lambda v, g: pk.root_near(system, v, g),
            tolerance,
            smooth=True,
        )
        if refined is None:
            continue
        speed, p = refined
        shape = pk_mode_shape(system, speed, p)
        out.append(FlutterPoint(speed, float(abs(p.imag)), p, shape, column, direction))
    return sorted(out, key=lambda c: c.speed)


def pk_flutter(
    section: TypicalSection,
    q_of_k: LoadsFunction,
    locus: RootLocus,
    tolerance: float = 1e-6,
    apparent_mass: FloatArray | None = None,
) -> FlutterPoint | None:
    """Lowest flutter crossing on a p-k root locus, refined to ``tolerance`` in V̄."""
    system = _pk_system(section, q_of_k, apparent_mass)
    return first_flutter(pk_crossings(system, locus, tolerance))


def pk_mode_shape(system: pk.PkSystem, speed: float, p: complex) -> ComplexArray:
    """{ξ, α, β} of the p-k root p at ``speed`` (null vector of the flutter matrix)."""
    n = system.dof
    q = system.loads(np.array([abs(p.imag) / speed]))[0]
    matrix = p * p * np.eye(n) + system.damping * p + system.stiffness - speed**2 * system.aero @ q
    _, _, vh = np.linalg.svd(matrix)
    return _normalise(vh[-1].conj())


def pk_confirm(
    system: pk.PkSystem,
    point: FlutterPoint,
    locus: RootLocus | None = None,
    tolerance: float = 1e-6,
    bounds: tuple[float, float] = (0.0, np.inf),
) -> FlutterPoint | None:
    """Look for a p-k crossing near a p-method one (``point``), continuing its root.

    The p-k root continuing the p-method root is followed over V̄_p·(1 ± 20%) from V̄_p
    outward (within ``bounds``); the first sign change of its real part is refined. Returns
    ``None`` if the
    root is lost or does not cross there. (Also used to follow a p-k flutter point to a
    nearby Mach number; the mode is then ``point.mode``, or the nearest ``locus`` column.)
    """
    centre = point.speed
    offsets = np.linspace(-0.2, 0.2, 17)
    inside = (centre * (1 + offsets) >= bounds[0]) & (centre * (1 + offsets) <= bounds[1])
    offsets = np.unique(np.concatenate([offsets[inside], [0.0]]))
    found: dict[int, complex] = {}
    middle = int(np.argmin(np.abs(offsets)))
    start = pk.root_near(system, centre, point.eigenvalue)
    if start is None:
        return None
    found[middle] = start
    for direction in (1, -1):
        guess = start
        i = middle + direction
        while 0 <= i < offsets.size:
            root = pk.root_near(system, centre * (1 + offsets[i]), guess)
            if root is None:
                break
            found[i] = guess = root
            i += direction
    indices = sorted(found)
    for a, b in itertools.pairwise(indices):
        if found[a].real <= 0.0 < found[b].real:
            low, high = centre * (1 + offsets[a]), centre * (1 + offsets[b])
            solve = _continuation(system, low, high, found[a], found[b])
            try:
                speed = find_root(_real_part(solve), low, high, tolerance * 0.1)
                p = solve(speed)
            except ValueError:
                return None
            column = point.mode if locus is None else _nearest_column(locus, speed, p)
            return FlutterPoint(speed, abs(p.imag), p, pk_mode_shape(system, speed, p), column)
    return None


def _real_part(solve: Callable[[float], complex]) -> Callable[[float], float]:
    return lambda v: solve(v).real


def _continuation(
    system: pk.PkSystem, low: float, high: float, at_low: complex, at_high: complex
) -> Callable[[float], complex]:
    """The p-k root at v ∈ [low, high] continuing the chord between the bracket's roots."""

    def solve(v: float) -> complex:
        guess = at_low + (v - low) / (high - low) * (at_high - at_low)
        value = pk.root_near(system, v, guess)
        if value is None:
            raise ValueError("root lost")
        return value

    return solve


def _nearest_column(locus: RootLocus, speed: float, root: complex) -> int:
    row = locus.eigenvalues[int(np.argmin(np.abs(locus.speeds - speed)))]
    distance = np.where(np.isfinite(row), np.abs(row - root), np.inf)
    return int(np.argmin(distance)) if distance.size else 0
