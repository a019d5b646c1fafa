"""Certified p-k roots at one speed: enclosures of the frozen-k eigenvalues over ω cells.

With the loads a cubic spline (:class:`aeroscale.model.stability.ScaledSpline`), the frozen-k
companion C(k) at a fixed speed V̄ is, on each spline piece, a cubic matrix polynomial in k.
On a cell [k_a, k_b] with centre k_c, C(k_c) = XΛX⁻¹ and

    X⁻¹ C(k) X = Λ + F + E(k),   E(k) = V̄² X⁻¹[:, n:] (S(k) − S(k_c)) X[:n, :],

F the computed decomposition's residual and S = M̄⁻¹Q/(πμ) the spline. E(k) is the centre
piece's cubic (exact, in t = k − k_c) plus, from each knot κ inside the cell, the jumps of the
Taylor coefficients at κ times powers of |k − κ| (the truncated-power form of a spline):
an entrywise bound B ≥ |F + E(k)| holds over the whole cell. Gershgorin's theorem on
D⁻¹(Λ + F + E)D, with D scaling row and column i by ε ∈ (0, 1], isolates disc i with radius
ε Σ_j B_ij, second order in the cell's width; when every disc is isolated, each holds exactly
one eigenvalue λ_i(k) and

    |λ_i(k) − (Λ_i + E_ii^poly(k))| ≤ ρ_i   for every k in the cell,

E_ii^poly the centre piece's cubic. Each branch's g_i(k) = Im λ_i(k) − V̄k is then within ρ_i
of an exact real cubic, which excludes zeros where that cubic stays beyond ±ρ_i, and brackets
the others in an interval Z where it is monotone. Uniqueness in Z: on one spline piece C(k) is
analytic in complex k, λ_i stays isolated on a complex disc of radius τ + δ about k_c (the same
bound, with |k − k_c| complex), so Cauchy's estimate bounds |λ_i′ − (E_ii^poly)′| by ρ/δ on
the real points within τ of k_c: g_i strictly monotone on Z (piece by piece, g_i being C¹)
has exactly one zero there when it changes sign across Z. Derivation, coverage and the
floating-point safety factor: docs/theory.md §6, "The certified scan".
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

ComplexArray = NDArray[np.complex128]
FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]

#: Relative enlargement of every entrywise bound, and the multiple of machine epsilon times
#: |X⁻¹||C(k_c)||X| added to it (docs/theory.md §6, "What the safety factor covers").
SAFETY_RELATIVE = 1e-6
SAFETY_ROUNDING = 64.0
#: Cauchy's circle: δ = CAUCHY_FRACTION × the cell's half-width.
CAUCHY_FRACTION = 0.5
EPS = float(np.finfo(float).eps)


@dataclass(frozen=True)
class SplinePieces:
    """The spline's pieces extended by the held end values, as Taylor coefficients.

    ``start[e]``: the expansion point of extended piece e; ``coefficients[m, e]``: its t^m
    coefficient (t = k − start[e]); pieces e = 0 (k < knots[0], constant) … P + 1
    (k ≥ knots[-1], constant). ``jumps[j]`` (shape (knots, 4, n, n), real): |the difference
    of the Taylor coefficients at knot j| between its two sides.
    """

    knots: FloatArray
    start: FloatArray
    coefficients: ComplexArray
    jumps: FloatArray

    @classmethod
    def of(cls, spline: object) -> SplinePieces | None:
        """From a :class:`~aeroscale.model.stability.ScaledSpline`; ``None`` for any other
        loads (a plain callable has no pieces to expand: the scan is used there)."""
        grid = getattr(spline, "grid", None)
        coefficients = getattr(spline, "coefficients", None)
        if grid is None or coefficients is None:
            return None
        grid = np.asarray(grid, dtype=float)
        if grid[0] != spline.k_min or grid[-1] != spline.k_max:  # type: ignore[attr-defined]
            return None
        c = np.asarray(coefficients, dtype=complex)  # (4, P, n, n)
        first = c[0, 0]
        h = grid[-1] - grid[-2]
        last = c[0, -1] + h * (c[1, -1] + h * (c[2, -1] + h * c[3, -1]))
        held = np.zeros((4, 1, *first.shape), dtype=complex)
        low, high = held.copy(), held.copy()
        low[0, 0], high[0, 0] = first, last
        ext = np.concatenate([low, c, high], axis=1)  # (4, P + 2, n, n)
        start = np.concatenate([[grid[0]], grid[:-1], [grid[-1]]])
        # Taylor coefficients at knot j of the pieces on its left (e = j) and right (e = j + 1).
        left = _taylor(ext[:, :-1], grid - start[:-1])
        right = _taylor(ext[:, 1:], grid - start[1:])
        jumps = np.abs(right - left).transpose(1, 0, 2, 3)  # (knots, 4, n, n)
        return cls(grid, start, ext, np.ascontiguousarray(jumps))

    def piece(self, k: FloatArray) -> IntArray:
        """The extended piece holding each k."""
        return np.asarray(np.searchsorted(self.knots, k, side="right"), dtype=np.intp)

    def about(self, pieces: IntArray, k: FloatArray) -> ComplexArray:
        """Taylor coefficients of extended ``pieces`` about ``k``: shape (4, m, n, n)."""
        return _taylor(self.coefficients[:, pieces], k - self.start[pieces])


def _taylor(c: ComplexArray, t: FloatArray) -> ComplexArray:
    """The coefficients c (4, m, n, n) of a cubic in t re-expanded about t: (4, m, n, n)."""
    t = np.asarray(t, dtype=float)[:, None, None]
    c0, c1, c2, c3 = c
    return np.stack(
        [
            c0 + t * (c1 + t * (c2 + t * c3)),
            c1 + t * (2.0 * c2 + 3.0 * t * c3),
            c2 + 3.0 * t * c3,
            c3,
        ]
    )


@dataclass(frozen=True)
class CellEnclosure:
    """One eigendecomposition's enclosures over a batch of cells [k_a, k_b] (m cells).

    ``values`` (m, 2n): Λ at the centres; ``radius`` (m, 2n): ρ_i; ``isolated`` (m, 2n);
    ``plain`` (m, 2n): the unscaled Gershgorin radius about Λ_i (the centre's motion included);
    ``poly`` (4, m, 2n): the complex coefficients of E_ii^poly in t = k − k_c, t^0 … t^3.
    """

    speed: FloatArray
    centre: FloatArray
    half: FloatArray
    values: ComplexArray
    radius: FloatArray
    isolated: NDArray[np.bool_]
    plain: FloatArray
    poly: ComplexArray
    # What the per-piece (Cauchy) enclosures reuse.
    left: ComplexArray
    right: ComplexArray
    floor: FloatArray

    def branch_cubic(self) -> FloatArray:
        """Real coefficients (4, m, 2n) of g̃_i(t) = Im(Λ_i + E_ii^poly(t)) − V̄(k_c + t)."""
        a = self.poly.imag.copy()
        a[0] += self.values.imag - (self.speed * self.centre)[:, None]
        a[1] -= self.speed[:, None]
        return a


def isolation(
    values: ComplexArray, bound: FloatArray, unknown: FloatArray
) -> tuple[FloatArray, NDArray[np.bool_]]:
    """Gershgorin radii after the scaling that isolates each disc in turn.

    ``values`` (m, N) the centres Λ_i, ``bound`` (m, N, N) entrywise bounds of |X⁻¹CX − Λ|
    over the cell (the diagonal bounds how far each centre moves), ``unknown`` (m, N) the
    part of the diagonal not in the exact centre polynomial. Disc i scaled by ε has radius
    ε r_i (r_i = Σ_j≠i B_ij); disc j's grows to r_j − B_ji + B_ji/ε. They are disjoint when
    ε r_i + B_ji/ε < G_ij = |Λ_i − Λ_j| − B_ii − B_jj − r_j + B_ji, i.e. ε above the lower
    root of r_i ε² − G_ij ε + B_ji. Returns (ρ_i = ε_i r_i + unknown_i, isolated_i), ε_i ≤ 1.
    """
    size = values.shape[1]
    diagonal = np.einsum("mii->mi", bound)
    off = bound.copy()
    idx = np.arange(size)
    off[:, idx, idx] = 0.0
    r = off.sum(axis=2)  # (m, N)
    gap = np.abs(values[:, :, None] - values[:, None, :])  # (m, i, j)
    b_ji = off.transpose(0, 2, 1)  # [m, i, j] = B_ji
    g = gap - diagonal[:, :, None] - diagonal[:, None, :] - r[:, None, :] + b_ji
    ri = r[:, :, None]
    disc = g * g - 4.0 * ri * b_ji
    root = np.sqrt(np.maximum(disc, 0.0))
    with np.errstate(divide="ignore", invalid="ignore"):
        lower = np.where(g + root > 0.0, 2.0 * b_ji / (g + root), np.inf)
        upper = np.where(ri > 0.0, (g + root) / (2.0 * ri), np.inf)
    feasible = (g > 0.0) & (disc > 0.0)
    feasible[:, idx, idx] = True
    lower[:, idx, idx] = 0.0
    upper[:, idx, idx] = np.inf
    eps = np.minimum(lower.max(axis=2) * (1.0 + 1e-9) + 1e-300, 1.0)
    ok = feasible.all(axis=2) & (eps < upper.min(axis=2)) & (lower.max(axis=2) < 1.0)
    return eps * r + unknown, ok


def plain_radius(bound: FloatArray) -> FloatArray:
    """Unscaled Gershgorin radii about Λ_i: Σ_j B_ij including the centre's own motion."""
    return np.asarray(bound.sum(axis=2))


def enclose(
    pieces: SplinePieces,
    template: ComplexArray,
    stiffness: FloatArray,
    speed: FloatArray,
    k_low: FloatArray,
    k_high: FloatArray,
) -> CellEnclosure:
    """The enclosures of every frozen-k eigenvalue over each cell [k_low, k_high] at ``speed``
    (one batched eigendecomposition at the cells' centres)."""
    v = np.asarray(speed, dtype=float)
    kc = 0.5 * (k_low + k_high)
    tau = 0.5 * (k_high - k_low)
    n = stiffness.shape[0]
    centre_piece = pieces.piece(kc)
    d = pieces.about(centre_piece, kc)  # (4, m, n, n); d[0] = S(k_c)
    v2 = (v * v)[:, None, None]
    companion = np.empty((v.size, 2 * n, 2 * n), dtype=complex)
    companion[:] = template
    companion[:, n:, :n] = v2 * d[0] - stiffness
    values, vectors = eigenpairs(companion)
    inverse = np.linalg.inv(vectors)
    left = v2 * inverse[:, :, n:]  # (m, 2n, n)
    right = vectors[:, :n, :]  # (m, n, 2n)
    residual = inverse @ companion @ vectors
    size = 2 * n
    residual[:, np.arange(size), np.arange(size)] -= values
    floor = SAFETY_ROUNDING * size * EPS * (
        np.abs(inverse) @ np.abs(companion) @ np.abs(vectors)
    ) + np.abs(residual)
    e = left[None] @ d[1:] @ right[None]  # (3, m, 2n, 2n): E's t, t², t³ coefficients
    t = tau[None, :, None, None] ** np.arange(1, 4)[:, None, None, None]
    bound = (np.abs(e) * t).sum(axis=0)
    # Knots strictly inside the cell: Taylor jumps times |k − κ|^q to the far end.
    first = np.searchsorted(pieces.knots, k_low, side="right")
    last = np.searchsorted(pieces.knots, k_high, side="left")
    count = np.maximum(last - first, 0)
    remainder = np.zeros((v.size, n, n))
    if count.sum():
        cell = np.repeat(np.arange(v.size), count)
        knot = np.arange(count.sum()) - np.repeat(np.cumsum(count) - count, count)
        knot = knot + first[cell]
        kappa = pieces.knots[knot]
        reach = np.where(kappa > kc[cell], k_high[cell] - kappa, kappa - k_low[cell])
        powers = reach[:, None] ** np.arange(4)[None, :]  # (K, 4)
        jumps = pieces.jumps[knot].reshape(knot.size, 4, n * n)
        terms = (powers[:, None, :] @ jumps).reshape(knot.size, n, n)
        has = np.flatnonzero(count)
        remainder[has] = np.add.reduceat(terms, (np.cumsum(count) - count)[has], axis=0)
        rem = np.zeros((v.size, 2 * n, 2 * n))
        rem[has] = np.abs(left[has]) @ remainder[has] @ np.abs(right[has])
    else:
        rem = np.zeros((v.size, 2 * n, 2 * n))
    total = (bound + rem + floor) * (1.0 + SAFETY_RELATIVE)
    unknown = np.einsum("mii->mi", (rem + floor) * (1.0 + SAFETY_RELATIVE))
    radius, isolated = isolation(values, total, unknown)
    poly = np.zeros((4, v.size, size), dtype=complex)
    poly[1:] = np.einsum("qmii->qmi", e)
    plain = plain_radius(total)
    return CellEnclosure(v, kc, tau, values, radius, isolated, plain, poly, left, right, floor)


def eigenpairs(companion: ComplexArray) -> tuple[ComplexArray, ComplexArray]:
    """Eigenvalues and unit eigenvectors of a batch of frozen-k companions (``np.linalg.eig``).

    The enclosure needs any well-conditioned X near the eigenvectors (it carries the residual
    X⁻¹CX − Λ exactly). ``eig``'s own vectors are used: computing them otherwise after
    ``eigvals`` measured no cheaper (docs/performance.md, "The certified p-k scan").
    """
    values, vectors = np.linalg.eig(companion)
    return np.asarray(values, dtype=complex), np.asarray(vectors, dtype=complex)


def piece_derivative_bound(
    pieces: SplinePieces,
    cells: CellEnclosure,
    cell: IntArray,
    branch: IntArray,
    piece: IntArray,
    t_low: FloatArray,
    t_high: FloatArray,
) -> tuple[FloatArray, FloatArray, NDArray[np.bool_]]:
    """The range of g_i′(k) = Im λ_i′(k) − V̄ over t ∈ [t_low, t_high] (t = k − k_c) on one
    spline piece, rigorously: (lowest, highest, certified) per (cell, branch, piece) triple.

    On piece q, C(k_c + s) is an exact cubic in complex s; the disc bounds with |s| ≤ τ' =
    max|t| + δ (no knot remainder) isolate λ_i there, so |λ_i − c_i| ≤ ρ on that complex
    disc with c_i = Λ_i + E_ii^(q)(s), and Cauchy's estimate gives |λ_i′ − c_i′| ≤ ρ/δ on the
    real t within max|t| of k_c.
    """
    kc = cells.centre[cell]
    delta = CAUCHY_FRACTION * cells.half[cell]
    reach = np.maximum(np.abs(t_low), np.abs(t_high)) + delta
    d = pieces.about(piece, kc)  # (4, m, n, n)
    # d[0] − S(k_c): P_q(k_c) minus the centre piece's value (zero when q is the centre piece).
    d0 = d[0] - pieces.about(pieces.piece(kc), kc)[0]
    d = np.concatenate([d0[None], d[1:]])
    left, right = cells.left[cell], cells.right[cell]
    e = left[None] @ d @ right[None]  # (4, m, 2n, 2n)
    powers = reach[None, :, None, None] ** np.arange(4)[:, None, None, None]
    floor = cells.floor[cell]
    total = ((np.abs(e) * powers).sum(axis=0) + floor) * (1.0 + SAFETY_RELATIVE)
    unknown = np.einsum("mii->mi", floor * (1.0 + SAFETY_RELATIVE))
    radius, isolated = isolation(cells.values[cell], total, unknown)
    rows = np.arange(cell.size)
    rho = radius[rows, branch]
    ok = isolated[rows, branch]
    # c_i′(t) = E_ii^(q)′(t): its imaginary part minus V̄, a quadratic in t.
    c = np.einsum("qmii->qmi", e)[:, rows, branch].imag  # (4, m)
    b0, b1, b2 = c[1] - cells.speed[cell], 2.0 * c[2], 3.0 * c[3]
    low, high = quadratic_range(b0, b1, b2, t_low, t_high)
    slack = rho / delta
    return low - slack, high + slack, ok


def quadratic_range(
    b0: FloatArray, b1: FloatArray, b2: FloatArray, lo: FloatArray, hi: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """min and max of b0 + b1 t + b2 t² over [lo, hi] (elementwise)."""
    ends = np.stack([lo, hi])
    vals = b0 + ends * (b1 + ends * b2)
    with np.errstate(divide="ignore", invalid="ignore"):
        vertex = np.where(b2 != 0.0, -b1 / (2.0 * b2), lo)
    vertex = np.minimum(np.maximum(vertex, lo), hi)
    at = b0 + vertex * (b1 + vertex * b2)
    return np.minimum(vals.min(axis=0), at), np.maximum(vals.max(axis=0), at)


def cubic_range(a: FloatArray, lo: FloatArray, hi: FloatArray) -> tuple[FloatArray, FloatArray]:
    """min and max of a[0] + a[1] t + a[2] t² + a[3] t³ over [lo, hi] (elementwise)."""
    a0, a1, a2, a3 = a
    pts = [lo, hi]
    # Critical points: a1 + 2 a2 t + 3 a3 t² = 0.
    qa, qb, qc = 3.0 * a3, 2.0 * a2, a1
    disc = qb * qb - 4.0 * qa * qc
    root = np.sqrt(np.maximum(disc, 0.0))
    with np.errstate(divide="ignore", invalid="ignore"):
        q = -0.5 * (qb + np.where(qb >= 0.0, root, -root))
        t1 = np.where(qa != 0.0, q / qa, np.where(qb != 0.0, -qc / qb, lo))
        t2 = np.where(q != 0.0, qc / q, lo)
    for t in (t1, t2):
        t = np.where(np.isfinite(t) & (disc >= 0.0), t, lo)
        pts.append(np.minimum(np.maximum(t, lo), hi))
    stack = np.stack(pts)
    vals = a0 + stack * (a1 + stack * (a2 + stack * a3))
    return vals.min(axis=0), vals.max(axis=0)


def cubic(a: FloatArray, t: FloatArray) -> FloatArray:
    a0, a1, a2, a3 = a
    return np.asarray(a0 + t * (a1 + t * (a2 + t * a3)))
