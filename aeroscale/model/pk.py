"""The p-k method: every root at one speed, found independently of any other speed.

With Q(k) the exact loads, a p-k root at speed V̄ is an eigenvalue p (t̄ units) of the
frozen-k problem

    (M̄ p² + C̄ p + K̄ − (V̄²/πμ) Q(k)) v = 0    at    k = Im p / V̄,

i.e. a fixed point of ω ↦ Im λ(ω/V̄). Sort the 2n frozen-k eigenvalues at ω = kV̄ by Im λ and
keep the upper n (ranks j = 0 … n−1, ascending). Order statistics of continuous functions are
continuous, so each

    f_j(ω) = Im λ_(j)(ω/V̄) − ω

is continuous in ω, and the oscillatory p-k roots are exactly the zeros of the f_j with
ω > 0 (a root of any branch has some rank there, and conversely). At ω = 0, Q(0) is real, the
spectrum is conjugate-symmetric and f_j(0) ≥ 0; for large ω, Im λ tends to the bounded
still-air values, so f_j < 0. Every rank with f_j(0) > 0 therefore has an odd number of
zeros. With spline loads (every p-k run) :func:`roots_at` finds them by the certified scan
(:func:`certified_roots`, :mod:`aeroscale.model.pk_enclosure`): each ω cell is proved free of
zeros, or to hold exactly one in a bracket, from Gershgorin enclosures of the frozen-k
eigenvalues about the spline's exact cubic; for a plain callable it falls back to the sampled
scan (:func:`scanned_roots_at`: cells whose sign pattern could hide a pair, judged from a
Lipschitz bound estimated from the neighbouring slopes, are subdivided; brackets refined by
false position). Neither iterates on k, which oscillates where |d Im λ/dk|/V̄ > 1. Real
eigenvalues at ω = 0 are the aperiodic p-k roots (k = 0 exactly).

Derivation and guarantees: docs/theory.md §6.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from aeroscale.model import pk_enclosure as enclosure
from aeroscale.model.section import TypicalSection

ComplexArray = NDArray[np.complex128]
FloatArray = NDArray[np.float64]
#: Q(k) for an array of k, shape (nk, n, n).
LoadsFunction = Callable[[FloatArray], ComplexArray]

#: |Im λ| below this (in units of ω_α) counts as a real root.
OSCILLATORY = 1e-6
#: The ω scan grid: 0 and a geometric grid from 10⁻³Ω to Ω (Ω bounds every root).
SCAN_POINTS = 12
#: Relative tolerance in ω of the refined roots of a sweep.
SWEEP_XTOL = 1e-7
#: Most false-position iterations per bracket.
MAX_ITERATIONS = 80
#: A refined speed's first bracket runs from the predicted frequency ω_c to
#: ω_c + (1 + TIGHT_OVERSHOOT) f_j(ω_c) + TIGHT_MARGIN·ω_c (:func:`roots_between`).
TIGHT_OVERSHOOT = 3.0
TIGHT_MARGIN = 1e-6
#: The certified scan's first cells, as fractions of Ω (the first starts at OSCILLATORY);
#: a cell that cannot be certified is cut into CERTIFY_SPLIT, at most CERTIFY_DEPTH times.
CERTIFY_FRACTIONS = (0.0, 0.01, 0.1, 0.25, 0.4, 0.55, 0.7, 0.85, 1.0)
#: The first cells at a speed with real roots (a real pair near ω = 0 resolves only on cells
#: geometric towards zero: started there, it is not cut down to them round after round).
CERTIFY_FRACTIONS_REAL = (0.0, 0.001, 0.003, 0.01, 0.03, 0.1, 0.25, 0.4, 0.55, 0.7, 0.85, 1.0)
CERTIFY_DEPTH = 8
CERTIFY_SPLIT = 4


@dataclass(frozen=True)
class PkSystem:
    """The matrices of the p-k problem, premultiplied by M̄⁻¹, and the loads.

    Attributes
    ----------
    stiffness, damping : ndarray, shape (n, n)
        M̄⁻¹K̄ and M̄⁻¹C̄.
    aero : ndarray, shape (n, n)
        M̄⁻¹/(πμ): the loads enter as V̄² · aero · Q(k).
    loads : callable
        Q(k) for an array of k, shape (nk, n, n).
    still_air : ndarray, shape (n,), complex
        Still-air roots iω₀ of (M̄ − C₂/(πμ), K̄) (apparent mass included), ascending ω₀.
    aero_loads : callable
        k ↦ aero · Q(k), shape (nk, n, n): the loads' own premultiplied form where they
        offer one (``loads.scaled(aero)``, :class:`aeroscale.model.stability.LoadsInterpolant`),
        else the product per call.
    """

    stiffness: FloatArray
    damping: FloatArray
    aero: FloatArray
    loads: LoadsFunction
    still_air: ComplexArray
    aero_loads: LoadsFunction
    _template: ComplexArray = field(init=False, repr=False, compare=False)

    @classmethod
    def build(
        cls,
        section: TypicalSection,
        loads: LoadsFunction,
        apparent_mass: FloatArray | None = None,
    ) -> PkSystem:
        """From a section, its loads Q(k) and C₂ (the loads' k² term; ``None``: zero)."""
        mass = section.mass_matrix()
        aero = np.asarray(np.linalg.inv(mass) / (np.pi * section.mass_ratio), float)
        scaled = getattr(loads, "scaled", None)
        if scaled is not None:
            aero_loads: LoadsFunction = scaled(aero)
        else:

            def aero_loads(k: FloatArray) -> ComplexArray:
                return np.asarray(np.matmul(aero, loads(k)))

        return cls(
            stiffness=np.asarray(np.linalg.solve(mass, section.stiffness_matrix()), float),
            damping=np.asarray(np.linalg.solve(mass, section.damping_matrix()), float),
            aero=aero,
            loads=loads,
            still_air=still_air_roots(section, apparent_mass),
            aero_loads=aero_loads,
        )

    def __post_init__(self) -> None:
        # The frozen-k companion's constant blocks, copied into every batch.
        n = self.dof
        template = np.zeros((2 * n, 2 * n), dtype=complex)
        template[:n, n:] = np.eye(n)
        template[n:, n:] = -self.damping
        object.__setattr__(self, "_template", template)

    @property
    def dof(self) -> int:
        return int(self.stiffness.shape[0])

    def frozen(self, speeds: FloatArray, omegas: FloatArray) -> ComplexArray:
        """Frozen-k eigenvalues at k = ω/V̄, sorted by Im, shape (m, 2n)."""
        v = np.asarray(speeds, dtype=float).ravel()
        w = np.asarray(omegas, dtype=float).ravel()
        n = self.dof
        companion = np.empty((v.size, 2 * n, 2 * n), dtype=complex)
        companion[:] = self._template
        companion[:, n:, :n] = (v * v)[:, None, None] * self.aero_loads(w / v) - self.stiffness
        values = np.linalg.eigvals(companion)
        order = np.argsort(values.imag, axis=1)
        return np.asarray(np.take_along_axis(values, order, axis=1))

    def ranked(
        self, speeds: FloatArray, omegas: FloatArray, ranks: NDArray[np.intp]
    ) -> ComplexArray:
        """The rank-``ranks`` root (ascending Im among the upper n) at each (V̄, ω)."""
        values = self.frozen(speeds, omegas)
        return np.asarray(values[np.arange(values.shape[0]), self.dof + np.asarray(ranks)])


def still_air_roots(section: TypicalSection, apparent_mass: FloatArray | None) -> ComplexArray:
    """iω₀ of (M̄ − C₂/(πμ)) q'' + K̄ q = 0, ascending ω₀ (C₂ ``None``: in vacuo).

    As V̄ → 0 at fixed ω, k → ∞ and only the loads' k² term remains, Q ≈ −k²C₂, so the p-k
    roots start at these, not at the in-vacuo ones: with a light section (small μ) the
    apparent mass lowers them a long way (the flap's most).
    """
    import scipy.linalg

    n = section.dof
    c2 = np.zeros((n, n)) if apparent_mass is None else np.asarray(apparent_mass, dtype=float)
    mass = section.mass_matrix() - c2 / (np.pi * section.mass_ratio)
    values = scipy.linalg.eigvals(section.stiffness_matrix(), mass)
    return np.asarray(1j * np.sort(np.sqrt(np.abs(values.real))), dtype=complex)


def _scan_limit(system: PkSystem, quasi_steady: ComplexArray) -> FloatArray:
    """Ω per speed: above every frozen-k frequency seen at k = 0 (``quasi_steady``, the
    frozen eigenvalues there, one row per speed) and in still air."""
    top = np.maximum(np.abs(quasi_steady.imag).max(axis=1), float(system.still_air.imag.max()))
    return np.asarray(1.5 * top + 1e-3)


def _illinois(
    evaluate: Callable[[NDArray[np.intp], FloatArray], tuple[FloatArray, ComplexArray]],
    low: FloatArray,
    high: FloatArray,
    f_low: FloatArray,
    f_high: FloatArray,
    xtol: float,
) -> tuple[FloatArray, ComplexArray]:
    """Vectorised false position with the Illinois modification on brackets [low, high]
    (f changes sign across each); ``evaluate(indices, x)`` gives f and the root there.

    A bracket is done when the secant estimate of the distance to its zero, |f|/|slope| with
    the bracket's slope, is below ``xtol``·max(1, x), or when the bracket itself is. A guess
    outside the bracket is replaced by its midpoint (never slower than bisection there).
    """
    low, high, f_low, f_high = (np.array(a, dtype=float) for a in (low, high, f_low, f_high))
    m = low.size
    x = 0.5 * (low + high)
    roots = np.full(m, np.nan + 0j)
    side = np.zeros(m, dtype=int)
    active = np.arange(m)
    for _ in range(MAX_ITERATIONS):
        if active.size == 0:
            break
        lo, hi, flo, fhi = low[active], high[active], f_low[active], f_high[active]
        guess = (lo * fhi - hi * flo) / (fhi - flo)
        guess = np.where((lo < guess) & (guess < hi), guess, 0.5 * (lo + hi))
        f, root = evaluate(active, guess)
        x[active], roots[active] = guess, root
        slope = np.abs((fhi - flo) / (hi - lo))
        right = (f > 0.0) == (fhi > 0.0)
        # Illinois: halve the retained end's value when the same end is kept twice.
        f_low[active] = np.where(right, np.where(side[active] == -1, 0.5 * flo, flo), f)
        low[active] = np.where(right, lo, guess)
        f_high[active] = np.where(right, f, np.where(side[active] == 1, 0.5 * fhi, fhi))
        high[active] = np.where(right, guess, hi)
        side[active] = np.where(right, -1, 1)
        scale = xtol * np.maximum(1.0, np.abs(guess))
        done = (np.abs(f) <= scale * slope) | (high[active] - low[active] <= scale)
        active = active[~done]
    return x, roots


def roots_at(system: PkSystem, speeds: FloatArray, xtol: float = SWEEP_XTOL) -> list[ComplexArray]:
    """Every p-k root at each speed (oscillatory ones in the upper half-plane, then real ones).

    With spline loads (a :class:`~aeroscale.model.stability.ScaledSpline`, as in every p-k
    run) the roots in (OSCILLATORY, Ω] are certified cell by cell (:func:`certified_roots`);
    a speed where a certificate cannot be had within CERTIFY_DEPTH splits, or where a
    bracket's end value on a cell edge or its polish cannot be decided (the value within
    10⁻¹²·max(1, ω) of zero or no eigenvalue in the branch's disc, the polish losing its
    branch), and any loads that are a plain callable (no pieces to expand), are searched by
    the sampled scan (:func:`scanned_roots_at`), whose split of a cell is judged from an
    estimated slope.

    Parameters
    ----------
    system : PkSystem
    speeds : ndarray, shape (ns,)
    xtol : float
        Relative tolerance in ω.

    Returns
    -------
    list of ndarray (complex), one per speed, oscillatory roots by ascending ω, then real roots
    by descending real part.
    """
    speeds = np.asarray(speeds, dtype=float)
    pieces = _pieces(system)
    if pieces is None or speeds.size == 0:
        return scanned_roots_at(system, speeds, xtol)
    quasi_steady = system.frozen(speeds, np.zeros(speeds.size))
    limit = _checked_limit(system, speeds, quasi_steady)
    has_real = np.any(np.abs(quasi_steady.imag) <= OSCILLATORY, axis=1)
    oscillatory = certified_roots(system, pieces, speeds, limit, xtol, has_real)
    out: list[ComplexArray | None] = [None] * speeds.size
    for i, found in enumerate(oscillatory):
        if found is None:
            continue
        at_rest = quasi_steady[i]
        real = np.sort(at_rest.real[np.abs(at_rest.imag) <= OSCILLATORY])[::-1]
        out[i] = np.asarray([*found, *real.astype(complex)], dtype=complex)
    missing = [i for i, o in enumerate(out) if o is None]
    if missing:
        for i, found in zip(missing, scanned_roots_at(system, speeds[missing], xtol), strict=True):
            out[i] = found
    return [np.asarray(o) for o in out]


def _pieces(system: PkSystem) -> enclosure.SplinePieces | None:
    """The loads' spline pieces (computed once per system), or ``None`` for a callable."""
    cached = system.__dict__.get("_pieces_cache", False)
    if cached is False:
        cached = enclosure.SplinePieces.of(system.aero_loads)
        object.__setattr__(system, "_pieces_cache", cached)
    return cached


def _checked_limit(system: PkSystem, speeds: FloatArray, quasi_steady: ComplexArray) -> FloatArray:
    """Ω per speed (:func:`_scan_limit`), doubled while the top rank is still above the line
    ω there, at most five times (the fifth doubling is not checked again)."""
    limit = _scan_limit(system, quasi_steady)
    todo = np.arange(speeds.size)
    for _ in range(5):
        top = system.frozen(speeds[todo], limit[todo])[:, -1].imag
        todo = todo[top >= limit[todo]]
        if todo.size == 0:
            break
        limit[todo] *= 2.0
    return limit


def certified_roots(
    system: PkSystem,
    pieces: enclosure.SplinePieces,
    speeds: FloatArray,
    limit: FloatArray,
    xtol: float = SWEEP_XTOL,
    real: NDArray[np.bool_] | None = None,
) -> list[ComplexArray | None]:
    """The oscillatory p-k roots with ω in (OSCILLATORY, Ω] at each speed, every one of them
    (docs/theory.md §6, "The certified scan"); ``None`` for a speed not certified.

    [OSCILLATORY, Ω] is cut into the cells CERTIFY_FRACTIONS (CERTIFY_FRACTIONS_REAL at the
    speeds flagged in ``real``: those with real roots); each is enclosed
    (:func:`aeroscale.model.pk_enclosure.enclose`) and accepted when every eigenvalue's disc
    is isolated and each branch g_i = Im λ_i − ω is either excluded (its cubic stays beyond
    ±ρ_i) or monotone over the cell with a bracket Z where it may vanish, on which the true
    g_i is proved monotone piece by piece (Cauchy). Other cells are cut, up to CERTIFY_DEPTH
    times; a speed with a cell still uncertified then is ``None``. A bracket whose end is a
    cell edge takes the sign there from one frozen-k evaluation (the eigenvalue inside that
    branch's disc). Every bracket with a sign
    change holds exactly one root, refined by Newton steps on its own branch (:func:`_polish`).
    """
    ns = speeds.size
    real = np.zeros(ns, dtype=bool) if real is None else np.asarray(real, dtype=bool)
    cs, wa, wb = _first_cells(limit, real)
    failed = np.zeros(ns, dtype=bool)
    # Accepted brackets: speed, branch data for the polish.
    acc: dict[str, list[NDArray[np.generic]]] = {
        key: []
        for key in ("s", "lo", "hi", "flo", "fhi", "kc", "lam", "poly", "rho", "t", "slope", "edge")
    }
    for depth in range(CERTIFY_DEPTH + 1):
        if cs.size == 0:
            break
        good = _enclosure_round(system, pieces, speeds, cs, wa, wb, acc)
        bad = np.flatnonzero(~good)
        if depth == CERTIFY_DEPTH:
            failed[cs[bad]] = True
            break
        cs, wa, wb = _cut_cells(cs[bad], wa[bad], wb[bad])
    if not acc["s"]:
        return [None if failed[i] else np.zeros(0, dtype=complex) for i in range(ns)]
    return _bracket_roots(system, speeds, acc, failed, xtol)


def _first_cells(
    limit: FloatArray, real: NDArray[np.bool_]
) -> tuple[NDArray[np.intp], FloatArray, FloatArray]:
    """The certified scan's first cells of all speeds: each cell's speed and its ω range
    [wa, wb] (CERTIFY_FRACTIONS of Ω, CERTIFY_FRACTIONS_REAL where ``real``)."""
    ns = limit.size
    # The two layouts' cell edges, the shorter padded with its last edge.
    layouts = (CERTIFY_FRACTIONS, CERTIFY_FRACTIONS_REAL)
    longest = max(len(f) for f in layouts)
    edges = np.asarray([[*f, *[f[-1]] * (longest - len(f))] for f in layouts])
    counts = np.asarray([len(f) - 1 for f in layouts])[real.astype(np.intp)]
    cs = np.repeat(np.arange(ns), counts)
    place = np.arange(cs.size) - np.repeat(np.cumsum(counts) - counts, counts)
    layout = real.astype(np.intp)[cs]
    wa = limit[cs] * edges[layout, place]
    wb = limit[cs] * edges[layout, place + 1]
    wa[place == 0] = OSCILLATORY
    return cs, wa, wb


def _enclosure_round(
    system: PkSystem,
    pieces: enclosure.SplinePieces,
    speeds: FloatArray,
    cs: NDArray[np.intp],
    wa: FloatArray,
    wb: FloatArray,
    acc: dict[str, list[NDArray[np.generic]]],
) -> NDArray[np.bool_]:
    """One round of the certified scan: enclose the cells (speed ``cs``, ω in [wa, wb]),
    append the brackets of the certified ones to ``acc`` and say which cells are certified."""
    size = 2 * system.dof
    v = speeds[cs]
    cells = enclosure.enclose(pieces, system._template, system.stiffness, v, wa / v, wb / v)
    tau = cells.half[:, None] * np.ones((1, size))
    a = cells.branch_cubic()
    rho = cells.radius
    gmin, gmax = enclosure.cubic_range(a, -tau, tau)
    excluded = (gmin > rho) | (gmax < -rho)
    dmin, dmax = enclosure.quadratic_range(a[1], 2.0 * a[2], 3.0 * a[3], -tau, tau)
    falling = dmax < 0.0
    mono = falling | (dmin > 0.0)
    isolated = cells.isolated
    # Discs that are not isolated must form a cluster whose unscaled discs are disjoint
    # from every isolated one's and lie wholly below or above the cell's band of ω: that
    # cluster then holds all the other eigenvalues and none of them is a root here.
    plain = cells.plain
    apart = np.abs(cells.values[:, :, None] - cells.values[:, None, :]) > (
        plain[:, :, None] + plain[:, None, :]
    )
    clear = ~isolated & (
        (cells.values.imag + plain < wa[:, None]) | (cells.values.imag - plain > wb[:, None])
    )
    clear &= np.all(apart | ~isolated[:, None, :], axis=2)
    excluded |= clear
    mono &= isolated
    good = np.asarray((isolated | clear).all(axis=1) & (excluded | mono).all(axis=1))
    # Candidates: a monotone cubic that comes within ρ of zero somewhere in the cell.
    ci, bi = np.nonzero(good[:, None] & ~excluded)
    if ci.size:
        slope = np.minimum(np.abs(dmin[ci, bi]), np.abs(dmax[ci, bi]))
        ab = a[:, ci, bi]
        t_c = tau[ci, bi]
        t = np.clip(-ab[0] / ab[1], -t_c, t_c)
        for _ in range(3):
            d = ab[1] + t * (2.0 * ab[2] + 3.0 * t * ab[3])
            t = np.clip(t - enclosure.cubic(ab, t) / d, -t_c, t_c)
        width = 1.01 * (rho[ci, bi] + np.abs(enclosure.cubic(ab, t))) / slope
        z1, z2 = np.maximum(t - width, -t_c), np.minimum(t + width, t_c)
        unique = _monotone_on(pieces, cells, ci, bi, z1, z2, falling[ci, bi])
        bad = np.unique(ci[~unique])
        good[bad] = False
        keep = good[ci]
        ci, bi, z1, z2, ab = ci[keep], bi[keep], z1[keep], z2[keep], ab[:, keep]
        acc["s"].append(cs[ci])
        acc["lo"].append(z1)
        acc["hi"].append(z2)
        acc["flo"].append(enclosure.cubic(ab, z1))
        acc["fhi"].append(enclosure.cubic(ab, z2))
        acc["kc"].append(cells.centre[ci])
        acc["lam"].append(cells.values[ci, bi])
        acc["poly"].append(cells.poly[:, ci, bi])
        acc["rho"].append(rho[ci, bi])
        acc["t"].append(t[keep])
        acc["slope"].append(ab[1] + t[keep] * (2.0 * ab[2] + 3.0 * t[keep] * ab[3]))
        acc["edge"].append(np.stack([z1 <= -t_c[keep], z2 >= t_c[keep]]))
    return good


def _cut_cells(
    cs: NDArray[np.intp], lo: FloatArray, hi: FloatArray
) -> tuple[NDArray[np.intp], FloatArray, FloatArray]:
    """The failed cells (speed ``cs``, ω in [lo, hi]) each cut into CERTIFY_SPLIT:
    geometrically where it spans a ratio above 4 (near ω = 0); per cell, so a speed's roots
    never depend on the others'."""
    parts = CERTIFY_SPLIT
    u = np.linspace(0.0, 1.0, parts + 1)[None, :]
    geometric = (hi > 4.0 * lo)[:, None]
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = lo[:, None] * (hi / lo)[:, None] ** u
        cuts = np.where(geometric, ratio, lo[:, None] + (hi - lo)[:, None] * u)
    cuts[:, 0], cuts[:, -1] = lo, hi
    return np.repeat(cs, parts), cuts[:, :-1].ravel(), cuts[:, 1:].ravel()


def _bracket_roots(
    system: PkSystem,
    speeds: FloatArray,
    acc: dict[str, list[NDArray[np.generic]]],
    failed: NDArray[np.bool_],
    xtol: float,
) -> list[ComplexArray | None]:
    """The certified scan's roots from its accepted brackets ``acc``: the sign at a bracket end
    on a cell edge from the eigenvalue itself, then each sign change polished (:func:`_polish`);
    a speed whose end sign or polish cannot be decided is marked in ``failed`` and is ``None``."""
    ns = speeds.size
    s = np.concatenate(acc["s"])
    lo_t, hi_t = np.concatenate(acc["lo"]), np.concatenate(acc["hi"])
    flo, fhi = np.concatenate(acc["flo"]), np.concatenate(acc["fhi"])
    kc, lam = np.concatenate(acc["kc"]), np.concatenate(acc["lam"])
    poly, rho = np.concatenate(acc["poly"], axis=1), np.concatenate(acc["rho"])
    edge = np.concatenate(acc["edge"], axis=1)
    t_star, slope = np.concatenate(acc["t"]), np.concatenate(acc["slope"])
    v = speeds[s]

    def branch(idx: NDArray[np.intp], w: FloatArray) -> ComplexArray:
        """The frozen eigenvalue of each bracket's own branch at ω = w: the one in its
        disc (nearest the disc's centre: every other eigenvalue is in a disjoint disc)."""
        values = system.frozen(v[idx], w)
        t = w / v[idx] - kc[idx]
        p = poly[:, idx]
        centre = lam[idx] + t * (p[1] + t * (p[2] + t * p[3]))
        near = np.argmin(np.abs(values - centre[:, None]), axis=1)
        chosen = values[np.arange(idx.size), near]
        inside = np.abs(chosen - centre) <= rho[idx] * (1.0 + 1e-6) + 1e-12
        return np.asarray(np.where(inside, chosen, np.nan))

    # A bracket ending on a cell edge where the cubic is within ρ of zero: its sign there
    # from the eigenvalue itself.
    for side, (t_end, f_end) in enumerate(((lo_t, flo), (hi_t, fhi))):
        need = np.flatnonzero(edge[side] & (np.abs(f_end) <= rho))
        if need.size:
            w = v[need] * (kc[need] + t_end[need])
            value = branch(need, w).imag - w
            f_end[need] = value
            tiny = ~(np.abs(value) > 1e-12 * np.maximum(1.0, w))
            failed[s[need[tiny]]] = True
    change = (flo > 0.0) != (fhi > 0.0)
    change &= ~failed[s]
    idx = np.flatnonzero(change)
    out: list[ComplexArray | None] = [np.zeros(0, dtype=complex) for _ in range(ns)]
    if idx.size:
        sp, centre = v[idx], kc[idx]
        roots = _polish(
            lambda sub, w: branch(idx[sub], w),
            sp * (centre + lo_t[idx]),
            sp * (centre + hi_t[idx]),
            flo[idx] > 0.0,
            sp * (centre + t_star[idx]),
            slope[idx] / sp,
            xtol,
        )
        lost = ~np.isfinite(roots)
        failed[s[idx[lost]]] = True
        found: list[list[complex]] = [[] for _ in range(ns)]
        for i, root in zip(s[idx], roots, strict=True):
            if np.isfinite(root) and root.imag > OSCILLATORY:
                found[int(i)].append(complex(root))
        out = [np.asarray(sorted(f, key=lambda z: z.imag), dtype=complex) for f in found]
    return [None if failed[i] else out[i] for i in range(ns)]


def _polish(
    branch: Callable[[NDArray[np.intp], FloatArray], ComplexArray],
    low: FloatArray,
    high: FloatArray,
    positive_low: NDArray[np.bool_],
    guess: FloatArray,
    slope: FloatArray,
    xtol: float,
) -> ComplexArray:
    """The root of g(ω) = Im λ(ω) − ω in each certified bracket [low, high] (one root, g
    strictly monotone there): Newton steps with the enclosure's slope (``slope``, dg/dω of the
    cubic, within the certified derivative bound of the true one), from the cubic's own zero
    ``guess``, kept inside the bracket (a step outside it is a bisection). Done where |g|/|slope|
    is below ``xtol``·max(1, ω): the same test as :func:`_illinois`. The root is the branch's
    eigenvalue at the last ω evaluated; NaN where the branch was lost.
    """
    low, high, x = (np.array(a, dtype=float) for a in (low, high, guess))
    roots = np.full(low.size, np.nan + 0j)
    active = np.arange(low.size)
    for _ in range(MAX_ITERATIONS):
        if active.size == 0:
            break
        root = branch(active, x[active])
        roots[active] = root
        f = root.imag - x[active]
        scale = xtol * np.maximum(1.0, np.abs(x[active]))
        done = ~np.isfinite(f) | (np.abs(f) <= scale * np.abs(slope[active]))
        done |= high[active] - low[active] <= scale
        above = (f > 0.0) == positive_low[active]
        low[active] = np.where(above, x[active], low[active])
        high[active] = np.where(above, high[active], x[active])
        step = x[active] - f / slope[active]
        inside = (low[active] < step) & (step < high[active])
        x[active] = np.where(inside, step, 0.5 * (low[active] + high[active]))
        active = active[~done]
    return roots


def _monotone_on(
    pieces: enclosure.SplinePieces,
    cells: enclosure.CellEnclosure,
    ci: NDArray[np.intp],
    bi: NDArray[np.intp],
    z1: FloatArray,
    z2: FloatArray,
    falling: NDArray[np.bool_],
) -> NDArray[np.bool_]:
    """Whether branch ``bi`` of cell ``ci`` is proved strictly monotone (falling or rising as
    its cubic) over t ∈ [z1, z2], piece by piece."""
    kc = cells.centre[ci]
    first = pieces.piece(kc + z1)
    last = pieces.piece(kc + z2)
    count = last - first + 1
    row = np.repeat(np.arange(ci.size), count)
    piece = np.arange(count.sum()) - np.repeat(np.cumsum(count) - count, count) + first[row]
    knots = pieces.knots
    left_edge = np.where(piece > 0, knots[np.maximum(piece - 1, 0)], -np.inf) - kc[row]
    right_edge = np.where(piece < knots.size, knots[np.minimum(piece, knots.size - 1)], np.inf)
    t_low = np.maximum(z1[row], left_edge)
    t_high = np.minimum(z2[row], right_edge - kc[row])
    low, high, ok = enclosure.piece_derivative_bound(
        pieces, cells, ci[row], bi[row], piece, t_low, t_high
    )
    proved = ok & np.where(falling[row], high < 0.0, low > 0.0)
    return np.asarray(np.bincount(row, weights=~proved, minlength=ci.size) == 0)


def scanned_roots_at(
    system: PkSystem, speeds: FloatArray, xtol: float = SWEEP_XTOL
) -> list[ComplexArray]:
    """Every p-k root at each speed by the sampled scan: the fallback of :func:`roots_at`
    (loads that are a plain callable, or a speed whose certificate failed). Cells are split
    where a Lipschitz bound estimated from the sampled slopes says a pair could hide."""
    speeds = np.asarray(speeds, dtype=float)
    ns, n = speeds.size, system.dof
    # ω = 0 (k = 0) is the scan's first point and also sets its range.
    quasi_steady = system.frozen(speeds, np.zeros(ns))
    limit = _scan_limit(system, quasi_steady)
    fractions = np.concatenate([[0.0], np.geomspace(1e-3, 1.0, SCAN_POINTS - 1)])
    omegas = limit[:, None] * fractions[None, :]  # (ns, nw)
    nw = fractions.size
    values = np.empty((ns, nw, 2 * n), dtype=complex)
    values[:, 0] = quasi_steady
    values[:, 1:] = system.frozen(np.repeat(speeds, nw - 1), omegas[:, 1:].ravel()).reshape(
        ns, nw - 1, 2 * n
    )
    upper = values[:, :, n:]  # (ns, nw, n) ranks ascending
    f = upper.imag - omegas[:, :, None]
    # Make sure Ω bounds every root: extend where the top rank is still above the line.
    for _ in range(4):
        short = np.flatnonzero(f[:, -1, :].max(axis=1) >= 0.0)
        if short.size == 0:
            break
        limit[short] *= 2.0
        omegas[short] = limit[short, None] * fractions[None, :]
        more = system.frozen(np.repeat(speeds[short], nw - 1), omegas[short, 1:].ravel())
        values[short, 1:] = more.reshape(short.size, nw - 1, 2 * n)  # `upper` views it
        f[short] = upper[short].imag - omegas[short, :, None]
    brackets = _brackets(system, speeds, omegas, f)
    found: list[list[complex]] = [[] for _ in range(ns)]
    if brackets[0].size:
        s, r, lo, hi, flo, fhi = brackets
        sp = speeds[s]

        def evaluate(idx: NDArray[np.intp], w: FloatArray) -> tuple[FloatArray, ComplexArray]:
            root = system.ranked(sp[idx], w, r[idx])
            return np.asarray(root.imag - w), root

        _, roots = _illinois(evaluate, lo, hi, flo, fhi, xtol)
        for i, root in zip(s, roots, strict=True):
            if root.imag > OSCILLATORY:
                found[int(i)].append(complex(root))
    out = []
    for i in range(ns):
        at_rest = values[i, 0]
        real = np.sort(at_rest.real[np.abs(at_rest.imag) <= OSCILLATORY])[::-1]
        oscillatory = sorted(found[i], key=lambda z: z.imag)
        out.append(np.asarray([*oscillatory, *real.astype(complex)], dtype=complex))
    return out


def roots_between(
    system: PkSystem,
    speeds: FloatArray,
    below: list[ComplexArray],
    above: list[ComplexArray],
    xtol: float = SWEEP_XTOL,
) -> list[ComplexArray]:
    """Every p-k root at each speed of ``speeds``, each halving a step between two speeds
    whose roots are known (``below``, ``above``: their root sets): what a refinement of the
    adaptive sweep asks for.

    Where both neighbours have the same real roots and the same number c of oscillatory
    ones, each of the top c ranks is given one zero, bracketed from the neighbours' mean
    frequency ω_c of that rank to one fixed-point step beyond it (about the mean, then wider,
    if that shows no sign change) and refined there:
    continuation instead of the scan of :func:`roots_at`. The count is checked at the speed
    itself: its frozen eigenvalues at ω = 0 must give the neighbours' number of real roots,
    every rank with f_j(0) > 0 must be among the c (each holds a zero), every bracket must
    change sign (an odd number of zeros of that rank inside), and the refined roots must be
    distinct and oscillatory. A speed failing any check, or whose neighbours differ, is
    searched by :func:`roots_at`. What is given up is the scan for a pair of zeros of one
    rank born and gone strictly inside one step while both ends agree: the resolution the
    grid of speeds has anyway (docs/theory.md §6, "Refined speeds").
    """
    speeds = np.asarray(speeds, dtype=float)
    at_rest = system.frozen(speeds, np.zeros(speeds.size))
    real_at_rest = np.abs(at_rest.imag) <= OSCILLATORY
    plan = _continuation_plan(system.dof, real_at_rest.sum(axis=1), below, above)
    rows, ranks, low, high, fallback = plan
    roots = _continued_roots(system, speeds[rows], ranks, low, high, xtol)
    out: list[ComplexArray | None] = [None] * speeds.size
    for i in np.unique(rows):
        mine = roots[rows == i]
        w = mine.imag
        distinct = bool(np.all(np.diff(w) > 10.0 * xtol * np.maximum(1.0, w[1:])))
        if not (np.all(np.isfinite(mine)) and np.all(w > OSCILLATORY) and distinct):
            fallback.append(int(i))
            continue
        real = np.sort(at_rest[i].real[real_at_rest[i]])[::-1]
        out[int(i)] = np.asarray([*mine, *real.astype(complex)], dtype=complex)
    if fallback:
        order = sorted(fallback)
        for i, found in zip(order, roots_at(system, speeds[order], xtol), strict=True):
            out[i] = found
    return [np.asarray(o) for o in out]


def _continuation_plan(
    n: int, n_real: NDArray[np.intp], below: list[ComplexArray], above: list[ComplexArray]
) -> tuple[NDArray[np.intp], NDArray[np.intp], FloatArray, FloatArray, list[int]]:
    """Which (speed, rank) pairs :func:`roots_between` continues, each with its two
    neighbours' frequencies (``low``, ``high``), and the speeds it searches from scratch.

    ``n_real``: the real frozen eigenvalues at ω = 0 of each speed (its aperiodic roots).
    """
    rows: list[int] = []
    ranks: list[int] = []
    low: list[float] = []
    high: list[float] = []
    fallback: list[int] = []
    for i, (lower, upper) in enumerate(zip(below, above, strict=True)):
        a = lower.imag[lower.imag > OSCILLATORY]
        b = upper.imag[upper.imag > OSCILLATORY]
        count, real = a.size, int(n_real[i])
        # Ranks with f_j(0) > 0 (conjugate pairs at k = 0) hold at least one zero each, the
        # others (a real root at ω = 0) possibly none; f_j ≤ f_j+1, so a rank with a zero
        # has every higher rank hold one too. With each of the top `count` ranks holding one,
        # the neighbours' roots by ascending ω are those ranks' in order.
        positive = n - real // 2
        if (
            lower.size - count != real
            or upper.size - b.size != real
            or b.size != count
            or real % 2
            or not (positive <= count <= n and count)
        ):
            fallback.append(i)
            continue
        rows.extend([i] * count)
        ranks.extend(range(n - count, n))
        low.extend(np.sort(a))
        high.extend(np.sort(b))
    return (
        np.asarray(rows, dtype=np.intp),
        np.asarray(ranks, dtype=np.intp),
        np.asarray(low, dtype=float),
        np.asarray(high, dtype=float),
        fallback,
    )


def _continued_roots(
    system: PkSystem,
    sp: FloatArray,
    r: NDArray[np.intp],
    a: FloatArray,
    b: FloatArray,
    xtol: float,
) -> ComplexArray:
    """The zero of rank ``r`` at speed ``sp`` near its neighbours' frequencies ``a``, ``b``
    (NaN where no bracket of :func:`roots_between`'s three shows a sign change).

    The first bracket: from the neighbours' mean frequency ω_c (a root's frequency is smooth
    in V̄ over a step the refinement made short, so the mean is close) to one fixed-point
    step beyond it, ω_c + (1 + TIGHT_OVERSHOOT) f_j(ω_c) and a little more: f_j(ω) = Im λ − ω
    has slope −1 + d Im λ/dω, near −1 wherever the frozen frequency varies slowly with k,
    so the zero lies just inside and false position needs one or two steps. Where that
    shows no sign change, about the mean (a quarter of the neighbours' difference and
    0.2 % either way), then the neighbours' range widened by half its width and 1 %.
    """
    roots = np.full(sp.size, np.nan + 0j)
    centre, half = 0.5 * (a + b), 0.5 * np.abs(b - a)
    f_centre = system.ranked(sp, centre, r).imag - centre
    reach = centre + (1.0 + TIGHT_OVERSHOOT) * f_centre + np.sign(f_centre) * TIGHT_MARGIN * centre
    wide = 2.0 * half + 1e-2 * np.maximum(a, b)
    tries = (
        (np.minimum(centre, reach), np.maximum(centre, reach)),
        (centre - (0.5 * half + 2e-3 * centre), centre + 0.5 * half + 2e-3 * centre),
        (centre - wide, centre + wide),
    )
    todo = np.arange(sp.size)
    for number, (lows, highs) in enumerate(tries):
        if todo.size == 0:
            break
        lo = np.maximum(lows[todo], 0.5 * np.minimum(a, b)[todo])
        hi = highs[todo]
        if number == 0:
            # One end is ω_c, already evaluated: only the fixed-point end is new.
            at_centre = lo == centre[todo]
            other = np.where(at_centre, hi, lo)
            f_other = system.ranked(sp[todo], other, r[todo]).imag - other
            f_lo = np.where(at_centre, f_centre[todo], f_other)
            f_hi = np.where(at_centre, f_other, f_centre[todo])
        else:
            ends = system.ranked(
                np.tile(sp[todo], 2), np.concatenate([lo, hi]), np.tile(r[todo], 2)
            )
            f_lo, f_hi = ends[: todo.size].imag - lo, ends[todo.size :].imag - hi
        hit = (f_lo > 0.0) & (f_hi <= 0.0)
        if hit.any():
            index = todo[hit]

            def evaluate(
                idx: NDArray[np.intp], w: FloatArray, index: NDArray[np.intp] = index
            ) -> tuple[FloatArray, ComplexArray]:
                root = system.ranked(sp[index[idx]], w, r[index[idx]])
                return np.asarray(root.imag - w), root

            _, roots[index] = _illinois(evaluate, lo[hit], hi[hit], f_lo[hit], f_hi[hit], xtol)
        todo = todo[~hit]
    return roots


def _brackets(
    system: PkSystem, speeds: FloatArray, omegas: FloatArray, f: FloatArray
) -> tuple[NDArray[np.intp], NDArray[np.intp], FloatArray, FloatArray, FloatArray, FloatArray]:
    """Sign changes of f_j over the ω grid, after subdividing the cells that could hide two.

    f (ns, nw, n). A cell [a, b] without a sign change can still hold two zeros only if f
    reaches zero inside, which a function with slope at most L there cannot do unless
    |f(a)| + |f(b)| ≤ L (b − a); L is taken as twice the largest slope of the cell and its
    neighbours. Such cells are evaluated at their midpoint; a sign change there splits the
    cell into two brackets.
    """
    n = f.shape[2]
    dw = np.diff(omegas, axis=1)[:, :, None]  # (ns, nw-1, 1)
    slope = np.abs(np.diff(f, axis=1)) / np.where(dw > 0, dw, 1.0)
    neighbour = slope.copy()
    neighbour[:, 1:] = np.maximum(neighbour[:, 1:], slope[:, :-1])
    neighbour[:, :-1] = np.maximum(neighbour[:, :-1], slope[:, 1:])
    a, b = f[:, :-1], f[:, 1:]
    change = (a > 0.0) != (b > 0.0)
    # The first cell starts at ω = 0, where f_j = 0 for a real root: not an oscillatory one.
    change[:, 0] &= a[:, 0] > OSCILLATORY
    suspicious = ~change & (np.abs(a) + np.abs(b) <= 2.0 * neighbour * dw)
    suspicious[:, 0] = False
    s, c, r = np.nonzero(change)
    lists = [
        s,
        r,
        omegas[s, c],
        omegas[s, c + 1],
        f[s, c, r],
        f[s, c + 1, r],
    ]
    s2, c2, r2 = np.nonzero(suspicious)
    if s2.size:
        mid = 0.5 * (omegas[s2, c2] + omegas[s2, c2 + 1])
        roots = system.frozen(speeds[s2], mid)
        f_mid = roots[np.arange(s2.size), n + r2].imag - mid
        # A sign change at the midpoint means two zeros: one in each half.
        hit = np.flatnonzero((f_mid > 0.0) != (f[s2, c2, r2] > 0.0))
        for half in (0, 1):
            ends = (omegas[s2, c2], mid) if half == 0 else (mid, omegas[s2, c2 + 1])
            values = (f[s2, c2, r2], f_mid) if half == 0 else (f_mid, f[s2, c2 + 1, r2])
            lists[0] = np.concatenate([lists[0], s2[hit]])
            lists[1] = np.concatenate([lists[1], r2[hit]])
            lists[2] = np.concatenate([lists[2], ends[0][hit]])
            lists[3] = np.concatenate([lists[3], ends[1][hit]])
            lists[4] = np.concatenate([lists[4], values[0][hit]])
            lists[5] = np.concatenate([lists[5], values[1][hit]])
    return (
        np.asarray(lists[0], dtype=np.intp),
        np.asarray(lists[1], dtype=np.intp),
        np.asarray(lists[2], dtype=float),
        np.asarray(lists[3], dtype=float),
        np.asarray(lists[4], dtype=float),
        np.asarray(lists[5], dtype=float),
    )


def root_near(
    system: PkSystem, speed: float, guess: complex, xtol: float = 1e-13
) -> complex | None:
    """The p-k root at ``speed`` nearest ``guess`` (a root at a nearby speed), or ``None``.

    Every zero of every rank's f_j on a small ω grid around Im(guess) (widened up to a factor
    e³ either way until one is found) is refined, and the one nearest ``guess`` returned:
    where two branches' frequencies cross, the rank functions swap branches, so the zero of
    one rank need not be the branch sought.
    """
    n = system.dof
    v = float(speed)
    if guess.imag <= OSCILLATORY:
        at_rest = system.frozen(np.array([v]), np.zeros(1))[0]
        real = at_rest[np.abs(at_rest.imag) <= OSCILLATORY]
        return complex(real[np.argmin(np.abs(real - guess))].real) if real.size else None
    w0 = float(guess.imag)
    t = np.linspace(-1.0, 1.0, 9)
    for spread in (0.05, 0.3, 1.0, 3.0):
        w = w0 * np.exp(spread * t)
        f = system.frozen(np.full(w.size, v), w)[:, n:].imag - w[:, None]  # (9, n)
        cells, ranks = np.nonzero((f[:-1] > 0.0) != (f[1:] > 0.0))
        if cells.size == 0:
            continue

        def evaluate(
            idx: NDArray[np.intp], x: FloatArray, ranks: NDArray[np.intp] = ranks
        ) -> tuple[FloatArray, ComplexArray]:
            root = system.ranked(np.full(x.size, v), x, ranks[idx])
            return np.asarray(root.imag - x), root

        _, found = _illinois(
            evaluate, w[cells], w[cells + 1], f[cells, ranks], f[cells + 1, ranks], xtol
        )
        return complex(found[np.argmin(np.abs(found - guess))])
    return None
