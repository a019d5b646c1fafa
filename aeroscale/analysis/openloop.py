"""Open-loop stability of a case: flutter and divergence, at a fixed or the matched Mach number.

:class:`Aeroelastic` builds (and memoises) the aerodynamics of one case through its providers;
:func:`stability_at` finds every crossing at one Mach number (p or p-k, the latter checked
against the p method, docs/theory.md §6); :func:`open_loop` puts them together with the
matched point (:mod:`aeroscale.analysis.matched`) and the notes a user should read.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, cast

import numpy as np
import scipy.linalg

from aeroscale.analysis.matched import match, matched_flutter
from aeroscale.analysis.rfa_check import RfaDiagnostics, departure_note, rfa_diagnostics
from aeroscale.case.model import Case
from aeroscale.contracts import ComplexArray, FloatArray, RationalApproximation
from aeroscale.errors import AnalysisError
from aeroscale.model import pk
from aeroscale.model import stability as st
from aeroscale.model.section import Nonlinearity, Scales, TypicalSection
from aeroscale.model.statespace import AeroelasticModel
from aeroscale.providers import AerodynamicsProvider, ApproximationProvider, provider_call
from aeroscale.results import CriticalPoint, Divergence, Flutter, OpenLoop

#: A worst-element RFA fit error above this is worth a note.
RFA_MISFIT_NOTE = 0.05


@dataclass
class Aeroelastic:
    """Builds (and memoises per Mach number) the aerodynamics of one case.

    Attributes
    ----------
    section : TypicalSection
    aerodynamics : AerodynamicsProvider
    approximation : ApproximationProvider
    """

    section: TypicalSection
    aerodynamics: AerodynamicsProvider
    approximation: ApproximationProvider

    def __post_init__(self) -> None:
        self._rfa: dict[float, RationalApproximation] = {}
        self._interpolants: dict[tuple[float, float, float, int], st.LoadsInterpolant] = {}

    def loads(self, mach: float) -> Callable[[FloatArray], ComplexArray]:
        geometry = self.section.geometry

        def q(k: FloatArray) -> ComplexArray:
            with provider_call(self.aerodynamics):
                return self.aerodynamics.loads(np.asarray(k, dtype=float), mach, geometry)

        return q

    def rfa(self, mach: float) -> RationalApproximation:
        if mach not in self._rfa:
            with provider_call(self.approximation):
                k = self.approximation.reduced_frequencies()
            loads = self.loads(mach)(k)
            with provider_call(self.approximation):
                self._rfa[mach] = self.approximation.fit(k, loads)
        return self._rfa[mach]

    def model(self, mach: float) -> AeroelasticModel:
        return AeroelasticModel(self.section, self.rfa(mach))

    def steady_loads(self, mach: float) -> FloatArray:
        return np.asarray(self.loads(mach)(np.zeros(1))[0].real)

    def interpolant(
        self, mach: float, k_max: float, k_min: float = 0.0, points: int = st.POINTS
    ) -> st.LoadsInterpolant:
        key = (mach, k_max, k_min, points)
        if key not in self._interpolants:
            self._interpolants[key] = st.LoadsInterpolant(self.loads(mach), k_max, points, k_min)
        return self._interpolants[key]


#: The p-k sweep starts where the highest still-air frequency has k ≤ this: at lower speeds
#: a mode's k = ω/V̄ grows without bound and the aerodynamics would be needed far beyond any
#: range they are accurate (or affordable) in.
PK_MAX_REDUCED_FREQUENCY = 8.0
#: Highest flight Mach number where incompressible (Mach-independent) loads are valid.
INCOMPRESSIBLE_MACH = 0.3
#: A searched range whose top has a flight Mach number above this gets a note.
FAR_MACH = 2.0


def _highest_frequency(section: TypicalSection) -> float:
    omega = np.sqrt(
        np.abs(scipy.linalg.eigvals(section.stiffness_matrix(), section.mass_matrix()).real)
    )
    return float(omega.max())


def pk_speeds(section: TypicalSection, speeds: FloatArray) -> FloatArray:
    """The part of a speed sweep the p-k method covers (see PK_MAX_REDUCED_FREQUENCY)."""
    start = _highest_frequency(section) / PK_MAX_REDUCED_FREQUENCY
    covered = speeds[speeds >= start]
    return covered if covered.size >= 2 else speeds[-2:]


@dataclass(frozen=True)
class StabilityAt:
    """Root locus, every crossing and what to know about them, at one Mach number.

    Attributes
    ----------
    locus : RootLocus
    crossings : tuple of FlutterPoint
        Every crossing of Re λ = 0, by speed (``direction`` tells which way).
    notes : tuple of str
    """

    locus: st.RootLocus
    crossings: tuple[st.FlutterPoint, ...]
    notes: tuple[str, ...] = ()
    #: The p method's flutter point on the RFA state space, found beside p-k (``None`` for
    #: the p method itself, whose crossings are the state space's).
    state_space: st.FlutterPoint | None = None

    @property
    def flutter(self) -> st.FlutterPoint | None:
        return st.first_flutter(list(self.crossings))


def pk_system(
    system: Aeroelastic, mach: float, low: float, high: float
) -> tuple[pk.PkSystem, float]:
    """The p-k problem at ``mach`` and where its sweep starts (≥ ``low``)."""
    c2 = system.rfa(mach).c2
    omega = float(pk.still_air_roots(system.section, c2).imag.max())
    start = min(max(low, omega / PK_MAX_REDUCED_FREQUENCY), 0.5 * (low + high))
    k_max = max(2.0, 1.2 * omega / start)
    return pk.PkSystem.build(system.section, system.interpolant(mach, k_max), c2), start


def stability_at(
    system: Aeroelastic,
    mach: float,
    speeds: tuple[float, float],
    method: str,
    tolerance: float,
    steps: int = 0,
) -> StabilityAt:
    """Root locus and every crossing in ``speeds`` = (V̄_min, V̄_max) with the aerodynamics
    at ``mach``; for p-k also checked against the p method (docs/theory.md §6)."""
    low, high = speeds
    model = system.model(mach)
    if method == "p":
        locus = st.p_sweep(model, low, high, steps)
        return StabilityAt(locus, tuple(st.p_crossings(model, locus, tolerance)))
    problem, start = pk_system(system, mach, low, high)
    locus, complete, _ = st.pk_sweep(problem, start, high)
    crossings = st.pk_crossings(problem, locus, tolerance)
    notes = []
    if not complete:
        notes.append(
            "flutter: the p-k sweep stopped refining its speed steps before every root was "
            "resolved; check the root locus"
        )
    p_locus = st.p_sweep(model, start, high, upper=True)
    p_first = st.first_flutter(st.p_crossings(model, p_locus, tolerance))
    pk_first = st.first_flutter(crossings)
    misfit = max(float(np.max(system.rfa(mach).fit_error)), 1e-3)
    if p_first is not None and (
        pk_first is None or abs(pk_first.speed - p_first.speed) > misfit * p_first.speed
    ):
        recovered = st.pk_confirm(problem, p_first, locus, tolerance, (start, high))
        if recovered is not None and (
            pk_first is None or recovered.speed < pk_first.speed - tolerance
        ):
            crossings = sorted([*crossings, recovered], key=lambda c: c.speed)
        elif pk_first is None or p_first.speed < pk_first.speed:
            found = "none" if pk_first is None else f"V̄ = {pk_first.speed:.6g}"
            notes.append(
                f"flutter: the p method (RFA) finds flutter at V̄ = {p_first.speed:.6g} "
                f"(ω/ω_α = {p_first.frequency_ratio:.4g}) that the p-k search does not "
                f"confirm (p-k: {found}); the RFA misfits Q by up to {misfit:.1%}"
            )
    return StabilityAt(locus, tuple(crossings), tuple(notes), p_first)


#: Following a p-k flutter point to a nearby Mach number: its loads table spans
#: k_F/LOCAL_SPAN … k_F·LOCAL_SPAN with LOCAL_POINTS points.
LOCAL_SPAN = 2.0
LOCAL_POINTS = 24


def follow_flutter(
    system: Aeroelastic, mach: float, previous: st.FlutterPoint, tolerance: float
) -> st.FlutterPoint | None:
    """The p-k flutter point at ``mach`` continuing ``previous`` (found at a nearby Mach
    number), from a small loads table around its k; ``None`` if it cannot be followed.

    Used between the matched-point iterations; the final Mach number always gets the full
    search (:func:`stability_at`), which checks the followed point.
    """
    k = previous.reduced_frequency
    low, high = k / LOCAL_SPAN, k * LOCAL_SPAN
    q = system.interpolant(mach, high, low, LOCAL_POINTS)
    point = st.pk_confirm(pk.PkSystem.build(system.section, q), previous, None, tolerance)
    if point is None or not low < point.reduced_frequency < high:
        return None
    return point


def flutter_at(
    system: Aeroelastic, mach: float, speeds: FloatArray, method: str, tolerance: float
) -> tuple[st.RootLocus, st.FlutterPoint | None]:
    """Root locus and flutter point with the aerodynamics at ``mach`` over the interval of
    ``speeds`` (its size is the p method's count of equal steps)."""
    interval = (float(speeds[0]), float(speeds[-1]))
    result = stability_at(system, mach, interval, method, tolerance, int(np.size(speeds)))
    return result.locus, result.flutter


def nonlinear_note(springs: Sequence[Nonlinearity]) -> str:
    """What a case's freeplay or cubic springs mean for its linear results."""
    names = ", ".join(s.name for s in springs)
    return (
        f"the {names} spring is nonlinear (freeplay or cubic): flutter, divergence and every "
        "linear design are of the full-stiffness section; simulations use the nonlinear spring"
    )


@dataclass(frozen=True)
class _Search:
    """What :func:`open_loop` searches: the speed interval, method and tolerance of
    ``[stability]``, and the Mach number (``matched``, else the fixed one; Mach-independent
    aerodynamics are analysed once, at 0 when matched)."""

    low: float
    high: float
    method: str
    tolerance: float
    steps: int
    matched: bool
    fixed_mach: float
    mach_dependent: bool
    scales: Scales

    @classmethod
    def of(cls, case: Case, system: Aeroelastic) -> _Search:
        settings = case.stability
        low, high = settings.speeds
        matched = case.flow.mach == "matched"
        return cls(
            low,
            high,
            settings.method,
            settings.tolerance,
            settings.steps,
            matched,
            0.0 if matched else float(cast(float, case.flow.mach)),
            system.aerodynamics.mach_dependent,
            case.scales,
        )

    @property
    def iterates(self) -> bool:
        """Whether the Mach number is iterated to the matched point."""
        return self.matched and self.mach_dependent


@dataclass(frozen=True)
class _FlutterFound:
    """The flutter search: the stability at its final Mach number, its first flutter point
    (and as a result), that Mach number and the notes of the search."""

    at: StabilityAt
    point: st.FlutterPoint | None
    flutter: Flutter | None
    mach: float
    notes: tuple[str, ...]


def _flutter_search(system: Aeroelastic, search: _Search) -> _FlutterFound:
    """Flutter at the fixed Mach number, or iterated to the matched point (p-k following its
    point between iterations; the p method sweeping the grid steps near its last point,
    docs/theory.md §6)."""
    low, high, method, tolerance = search.low, search.high, search.method, search.tolerance
    notes: list[str] = []

    searched: dict[float, StabilityAt] = {}

    def analyse(mach: float) -> StabilityAt:
        # The matched Mach number is the last iterate's: searched once.
        if mach not in searched:
            speeds = (low, high)
            searched[mach] = stability_at(system, mach, speeds, method, tolerance, search.steps)
        return searched[mach]

    if search.iterates:

        def follow(mach: float, previous: st.FlutterPoint) -> st.FlutterPoint | None:
            return follow_flutter(system, mach, previous, tolerance)

        def seed(mach: float) -> st.FlutterPoint | None:
            model = system.model(mach)
            locus = st.p_sweep(model, low, high, upper=True)
            return StabilityAt(locus, tuple(st.p_crossings(model, locus, tolerance))).flutter

        def near(mach: float, previous: st.FlutterPoint) -> st.FlutterPoint | None:
            model = system.model(mach)
            return st.p_flutter_near(model, low, high, previous.speed, tolerance, search.steps)

        if method == "pk":
            found, result, point = matched_flutter(
                analyse, search.scales.mach, tolerance, follow, seed
            )
        else:
            # The p method's point near the last one is the full sweep's to the last bit
            # (st.p_flutter_near), so the iterates are the full search's; 0 checks that at
            # the matched Mach number.
            found, result, point = matched_flutter(analyse, search.scales.mach, 0.0, near)
        mach, _, iterations, converged, reason = found
        if reason:
            notes.append(f"flutter: {reason}")
    else:
        mach, iterations, converged = search.fixed_mach, [], not search.mach_dependent
        result = analyse(mach)
        point = result.flutter
    notes.extend(result.notes)
    flutter = None
    if point is not None:
        flutter = Flutter(
            "flutter",
            point,
            None,
            mach,
            search.mach_dependent,
            converged,
            tuple(iterations),
            scales=search.scales,
            method=method,
        )
    return _FlutterFound(result, point, flutter, mach, tuple(notes))


def _divergence_search(
    system: Aeroelastic, search: _Search
) -> tuple[st.DivergencePoint | None, Divergence | None, tuple[str, ...]]:
    """Divergence at the fixed Mach number or the matched one: the point, the result and the
    notes of the search."""

    def divergence_at(mach: float) -> st.DivergencePoint | None:
        return st.divergence(system.section, system.steady_loads(mach), (search.low, search.high))

    notes: list[str] = []
    if search.iterates:

        def divergence_speed(mach: float) -> float | None:
            found = divergence_at(mach)
            return found.speed if found is not None else None

        mach, found, iterations, converged, reason = match(divergence_speed, search.scales.mach)
        if reason:
            notes.append(f"divergence: {reason}")
    else:
        mach, iterations, converged = search.fixed_mach, [], not search.mach_dependent
        found = 0.0
    point = divergence_at(mach) if found is not None else None
    if point is None:
        return None, None, tuple(notes)
    divergence = Divergence(
        "divergence",
        None,
        point,
        mach,
        search.mach_dependent,
        converged,
        tuple(iterations),
        scales=search.scales,
        method=search.method,
    )
    return point, divergence, tuple(notes)


def open_loop(case: Case, system: Aeroelastic | None = None) -> OpenLoop:
    """Open-loop flutter and divergence of a case (matched point when asked for)."""
    if system is None:
        system = aeroelastic_system(case)
    search = _Search.of(case, system)
    notes: list[str] = []
    if not search.matched and not search.mach_dependent:
        notes.append(
            f"[flow] mach = {search.fixed_mach:g} is not used: the {system.aerodynamics.kind} "
            "aerodynamics do not depend on Mach number"
        )
    if case.section.nonlinearities:
        notes.append(nonlinear_note(case.section.nonlinearities))
    found = _flutter_search(system, search)
    notes.extend(found.notes)
    div_point, divergence, div_notes = _divergence_search(system, search)
    notes.extend(div_notes)
    notes.extend(_search_notes(found.at.locus, search, found.point, div_point))
    notes.extend(_validity_notes(system, search.scales, search.high, found.flutter, divergence))
    speeds = (search.low, search.high)
    diagnostics = _diagnostics(
        system, found.mach, search.method, found.point, found.at, speeds, search.tolerance
    )
    note = departure_note(diagnostics)
    if note is not None:
        notes.append(note)
    check, fit_notes = _fit_notes(system, found.mach, search.method, found.point)
    notes.extend(fit_notes)
    return OpenLoop(
        search.method,
        found.at.locus,
        found.flutter,
        divergence,
        system.rfa(found.mach),
        found.mach,
        speeds,
        tuple(notes),
        found.at.crossings,
        search.mach_dependent,
        check,
        diagnostics,
    )


def _search_notes(
    locus: st.RootLocus,
    search: _Search,
    flutter: st.FlutterPoint | None,
    divergence: st.DivergencePoint | None,
) -> list[str]:
    """Notes on where the search looked: a root unstable from the start, the p-k sweep's
    start above the interval's, a critical speed at a supersonic flight Mach number."""
    notes = []
    if locus.eigenvalues.size and _unstable_at_start(locus):
        notes.append(
            f"flutter: an oscillatory root is already unstable at the lowest searched speed "
            f"V̄ = {locus.speeds[0]:.4g}; lower [stability] speeds to find where it crosses"
        )
    if search.method == "pk" and locus.speeds[0] > search.low:
        notes.append(
            f"p-k sweep starts at V̄ = {locus.speeds[0]:.4g}, where the highest still-air "
            f"mode has k = {PK_MAX_REDUCED_FREQUENCY:g}; below it no flutter is looked for"
        )
    for label, critical in (("flutter", flutter), ("divergence", divergence)):
        if critical is None:
            continue
        flight = search.scales.mach(critical.speed)
        if flight >= 1.0:
            notes.append(
                f"{label}: V̄ = {critical.speed:.4g} is flight Mach {flight:.4g} (supersonic): "
                "the subsonic aerodynamics do not hold there; check [section] semichord and "
                "[section.pitch] frequency"
            )
    return notes


def _fit_notes(
    system: Aeroelastic, mach: float, method: str, point: st.FlutterPoint | None
) -> tuple[tuple[float, FloatArray] | None, list[str]]:
    """The RFA's error beyond its fit range (:func:`rfa_error_beyond_fit`) and the notes on
    its fit: the approximation's own, a misfit worth knowing, a p-method flutter point beyond
    the fitted reduced frequencies."""
    rfa = system.rfa(mach)
    notes = list(rfa.notes)
    check = rfa_error_beyond_fit(system, mach, point)
    misfit = float(np.max(rfa.fit_error if check is None else check[1]))
    if misfit > RFA_MISFIT_NOTE:
        notes.append(
            f"the RFA misfits Q(k) by up to {misfit:.0%} (relative, worst element): p-method "
            'results carry that error; add lags or check the k range, or use method = "pk"'
        )
    k_fit = float(rfa.reduced_frequencies.max())
    if method == "p" and point is not None and point.reduced_frequency > k_fit:
        notes.append(
            f"flutter at k = {point.reduced_frequency:.3g}, beyond the RFA's fit range "
            f'k ≤ {k_fit:g}: the p method extrapolates the fit there; check with method = "pk"'
        )
    return check, notes


def _diagnostics(
    system: Aeroelastic,
    mach: float,
    method: str,
    point: st.FlutterPoint | None,
    result: StabilityAt,
    speeds: tuple[float, float],
    tolerance: float,
) -> RfaDiagnostics:
    """The RFA's diagnostics at the flutter Mach number: the flutter point of the other
    method beside the one found (p-k followed from the state space's point, or searched
    afresh when it cannot be followed)."""
    if method == "pk":
        return rfa_diagnostics(system, mach, result.state_space, point)
    pk_point = None
    if point is not None:
        pk_point = follow_on_fit_table(system, mach, point, tolerance)
        if pk_point is None:
            pk_point = follow_flutter(system, mach, point, tolerance)
        if pk_point is None:
            pk_point = stability_at(system, mach, speeds, "pk", tolerance).flutter
    return rfa_diagnostics(system, mach, point, pk_point)


def follow_on_fit_table(
    system: Aeroelastic, mach: float, point: st.FlutterPoint, tolerance: float
) -> st.FlutterPoint | None:
    """The p-k flutter point continuing the state space's ``point``, on the spline of the
    loads table the RFA was fitted to (no new loads evaluations); ``None`` when ``point`` lies
    beyond that table or p-k cannot follow it there.

    p-k on the fit table is what the state space approximates: their difference is the RFA's
    error, not the loads provider's between its tabulated k.
    """
    rfa = system.rfa(mach)
    k = np.asarray(rfa.reduced_frequencies, dtype=float)
    if not 0.0 < point.reduced_frequency < k[-1]:
        return None
    table = np.asarray(rfa.exact)
    q = st.LoadsInterpolant(lambda _: table, float(k[-1]), grid=k)
    found = st.pk_confirm(pk.PkSystem.build(system.section, q), point, None, tolerance)
    if found is None or not 0.0 < found.reduced_frequency < k[-1]:
        return None
    return found


def rfa_error_beyond_fit(
    system: Aeroelastic, mach: float, point: st.FlutterPoint | None
) -> tuple[float, FloatArray] | None:
    """The RFA's per-element error over [0, k_F] when the flutter k_F lies beyond its fit grid.

    The error on the fit grid alone says nothing about k > k_fit (a fit up to k = 1e-6 has an
    error of 5e-7 there); measured like the fit's own (‖fit − exact‖₂ / ‖exact‖₂ per element)
    on as many equally spaced k as the fit grid, from 0 to k_F.
    """
    rfa = system.rfa(mach)
    k_fit = float(np.max(rfa.reduced_frequencies))
    k_used = float(point.reduced_frequency) if point is not None else 0.0
    if not k_used > k_fit * (1.0 + 1e-9):
        return None
    k = np.linspace(0.0, k_used, max(rfa.reduced_frequencies.size, 27))
    exact = system.loads(mach)(k)
    fitted = rfa.evaluate(1j * k)
    norm = np.sqrt(np.sum(np.abs(exact) ** 2, axis=0))
    scale = np.maximum(norm, 1e-12 * max(float(norm.max()), 1e-300))
    return k_used, np.sqrt(np.sum(np.abs(fitted - exact) ** 2, axis=0)) / scale


def _validity_notes(
    system: Aeroelastic,
    scales: Scales,
    high: float,
    flutter: CriticalPoint | None,
    divergence: CriticalPoint | None,
) -> list[str]:
    """Where a result, or the searched range, lies outside the aerodynamics' validity."""
    notes = []
    kind = system.aerodynamics.kind
    incompressible = not system.aerodynamics.mach_dependent
    if incompressible:
        for point in (flutter, divergence):
            if point is None:
                continue
            mach = scales.mach(point.speed)
            if mach > INCOMPRESSIBLE_MACH:
                notes.append(
                    f"{point.kind} at flight M = {mach:.3f} is outside the validity of the "
                    f"incompressible {kind} aerodynamics (M ≤ {INCOMPRESSIBLE_MACH:g}) by "
                    f"ΔM = {mach - INCOMPRESSIBLE_MACH:.3f} ({mach / INCOMPRESSIBLE_MACH:.2g}× "
                    'the limit); use a compressible provider (e.g. kind = "dlm")'
                )
    top = scales.mach(high)
    if top > FAR_MACH:
        limit = f"M ≤ {INCOMPRESSIBLE_MACH:g}" if incompressible else "M < 1"
        notes.append(
            f"[stability] speeds reach V̄ = {high:g} (flight M = {top:.3g}), far beyond where "
            f"the {kind} aerodynamics hold ({limit}); crossings found there are not physical"
        )
    return notes


def _unstable_at_start(locus: st.RootLocus) -> bool:
    first = locus.eigenvalues[0]
    oscillatory = np.abs(first.imag) > st.OSCILLATORY
    return bool(np.any(first.real[oscillatory] > 0.0))


def aeroelastic_system(case: Case) -> Aeroelastic:
    aerodynamics = case.provider("aerodynamics")
    approximation = case.provider("approximation")
    if not isinstance(aerodynamics, AerodynamicsProvider) or not isinstance(
        approximation, ApproximationProvider
    ):
        raise AnalysisError("the case resolved no aerodynamics or approximation provider")
    return Aeroelastic(case.section, aerodynamics, approximation)


def aerodynamic_extras(
    system: Aeroelastic, ol: OpenLoop, reference: AerodynamicsProvider | None = None
) -> dict[str, Any]:
    """Plain data about the aerodynamics for recordings: the provider's Q(k) beside the
    incompressible ``reference`` (for a Mach-dependent provider; see
    :attr:`AerodynamicsProvider.reference`) and its own diagnostics at the flutter reduced
    frequency."""
    extras: dict[str, Any] = {}
    aero = system.aerodynamics
    geometry = system.section.geometry
    k = ol.rfa.reduced_frequencies
    if aero.mach_dependent and reference is not None:
        with provider_call(reference):
            reference_loads = reference.loads(k, 0.0, geometry)
        extras["aero_comparison"] = {
            "k": k,
            "mach": ol.locus_mach,
            f"{aero.kind} (M = {ol.locus_mach:.4f})": system.loads(ol.locus_mach)(k),
            reference.kind: reference_loads,
        }
    flutter_k = (
        ol.flutter.flutter.reduced_frequency
        if ol.flutter and ol.flutter.flutter
        else float(k[len(k) // 2])
    )
    with provider_call(aero):
        diagnostics = aero.diagnostics(np.array([0.0, flutter_k]), ol.locus_mach, geometry)
    if diagnostics:
        extras["convergence"] = diagnostics
    return extras
