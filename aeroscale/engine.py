"""Run what a case asks for and return :class:`~aeroscale.results.Results` (no I/O here)."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any, cast

import numpy as np

from aeroscale.case.model import Case
from aeroscale.errors import AeroscaleError, AnalysisError, PluginError
from aeroscale.model import stability as st
from aeroscale.model.section import TypicalSection
from aeroscale.model.statespace import AeroelasticModel
from aeroscale.providers import (
    AerodynamicsProvider,
    ApproximationProvider,
    ComplexArray,
    FloatArray,
    Provider,
    RationalApproximation,
)
from aeroscale.results import CriticalPoint, MatchedIteration, OpenLoop, Results

#: A worst-element RFA fit error above this is worth a note.
RFA_MISFIT_NOTE = 0.05
#: Matched-point iteration: tolerance on M and the most iterations.
MATCH_TOLERANCE = 1e-6
MATCH_ITERATIONS = 30
#: Highest Mach number the matched-point iteration may try.
MATCH_MAX_MACH = 0.95


@contextmanager
def provider_call(provider: Provider) -> Iterator[None]:
    """Turn a provider's unexpected exception into an error that names it.

    A ``ValueError`` is the provider refusing an input it cannot serve (e.g. a lattice larger
    than its limit): an analysis error with the provider's own message. Anything else is a
    plugin failure (exit code 3). aeroscale's own errors pass through unchanged.
    """
    section = getattr(provider, "section", "?")
    name = f"[{section}] {getattr(provider, 'kind', type(provider).__name__)}"
    try:
        yield
    except AeroscaleError:
        raise
    except ValueError as exc:
        raise AnalysisError(f"{name}: {exc}", "check that table's settings") from exc
    except Exception as exc:
        raise PluginError(f"{name} failed: {type(exc).__name__}: {exc}") from exc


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
    import scipy.linalg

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

    @property
    def flutter(self) -> st.FlutterPoint | None:
        return st.first_flutter(list(self.crossings))


def pk_system(system: Aeroelastic, mach: float, low: float, high: float) -> tuple[Any, float]:
    """The p-k problem at ``mach`` and where its sweep starts (≥ ``low``)."""
    from aeroscale.model import pk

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
    return StabilityAt(locus, tuple(crossings), tuple(notes))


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
    from aeroscale.model import pk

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


class _NoCriticalPoint(Exception):
    """Raised inside the matched-point search when a Mach number has no critical point."""


def _match(
    solve: Callable[[float], float | None], flight_mach: Callable[[float], float]
) -> tuple[float, float | None, list[MatchedIteration], bool, str | None]:
    """Find M in [0, MATCH_MAX_MACH] with flight_mach(V(M)) = M.

    h(M) = flight_mach(V(M)) − M is positive at M = 0. Secant steps from M = 0 and
    M = flight_mach(V(0)), safeguarded by bisection inside the bracket found so far; the cap
    is evaluated only if an iterate reaches it (h > 0 there means no subsonic matched point).

    Returns
    -------
    mach, speed, iterations, converged, reason
        ``speed`` is ``None`` when there is no matched point, and ``reason`` says why.
    """
    iterations: list[MatchedIteration] = []

    def h(mach: float) -> float:
        speed = solve(mach)
        if speed is None:
            raise _NoCriticalPoint(mach)
        flight = flight_mach(speed)
        iterations.append(MatchedIteration(mach, speed, flight))
        return flight - mach

    try:
        low, h_low = 0.0, h(0.0)
        high: float | None = None
        previous, h_previous = low, h_low
        x = min(iterations[-1].flight_mach, MATCH_MAX_MACH)
        for _ in range(MATCH_ITERATIONS):
            hx = h(x)
            if abs(hx) < MATCH_TOLERANCE:
                break
            if hx > 0.0:
                low, h_low = x, hx
                if x >= MATCH_MAX_MACH:
                    return (
                        MATCH_MAX_MACH,
                        None,
                        iterations,
                        False,
                        "no subsonic matched point: with the aerodynamics at "
                        f"M = {MATCH_MAX_MACH:g} it is found at V/a = "
                        f"{iterations[-1].flight_mach:.4f}",
                    )
            else:
                high = x
            step = x - hx * (x - previous) / (hx - h_previous) if hx != h_previous else x
            upper = MATCH_MAX_MACH if high is None else high
            if not low < step < upper or (high is None and step >= MATCH_MAX_MACH):
                step = MATCH_MAX_MACH if high is None else 0.5 * (low + high)
            previous, h_previous, x = x, hx, float(step)
    except _NoCriticalPoint as missing:
        if not iterations:
            return 0.0, None, iterations, False, None
        return (
            float(missing.args[0]),
            None,
            iterations,
            False,
            f"none found with the aerodynamics at M = {missing.args[0]:g}, so the "
            "matched point could not be found",
        )
    best = min(iterations, key=lambda it: abs(it.flight_mach - it.mach))
    converged = abs(best.flight_mach - best.mach) < MATCH_TOLERANCE
    reason = None if converged else "the matched-point iteration did not converge"
    return best.mach, best.speed, iterations, converged, reason


def open_loop(case: Case, system: Aeroelastic | None = None) -> OpenLoop:
    """Open-loop flutter and divergence of a case (matched point when asked for)."""
    if system is None:
        system = aeroelastic_system(case)
    settings = case.stability
    low, high = settings.speeds
    method, tolerance, steps = settings.method, settings.tolerance, settings.steps
    mach_dependent = system.aerodynamics.mach_dependent
    matched = case.flow.mach == "matched"
    fixed_mach = 0.0 if matched else float(cast(float, case.flow.mach))
    scales = case.scales
    notes: list[str] = []
    if not matched and not mach_dependent:
        notes.append(
            f"[flow] mach = {fixed_mach:g} is not used: the {system.aerodynamics.kind} "
            "aerodynamics do not depend on Mach number"
        )

    def analyse(mach: float) -> StabilityAt:
        return stability_at(system, mach, (low, high), method, tolerance, steps)

    def analyse_p(mach: float) -> StabilityAt:
        model = system.model(mach)
        locus = st.p_sweep(model, low, high, upper=True)
        return StabilityAt(locus, tuple(st.p_crossings(model, locus, tolerance)))

    # Flutter
    if matched and mach_dependent:
        followed: list[st.FlutterPoint] = []
        follow = [method == "pk"]

        def flutter_speed(mach: float) -> float | None:
            point = None
            if follow[0]:
                # Follow the last point, or start from the p method's (cheap) flutter point.
                seed = followed[-1] if followed else analyse_p(mach).flutter
                if seed is not None:
                    point = follow_flutter(system, mach, seed, tolerance)
            if point is None:
                point = analyse(mach).flutter
            if point is not None:
                followed.append(point)
            return point.speed if point is not None else None

        flutter_mach, found, iterations, converged, reason = _match(flutter_speed, scales.mach)
        result = analyse(flutter_mach)
        point = result.flutter if found is not None else None
        if (
            follow[0]
            and found is not None
            and (point is None or abs(point.speed - found) > tolerance)
        ):
            # The followed point is not the full search's first crossing: match again with
            # the full search at every step.
            follow[0] = False
            flutter_mach, found, iterations, converged, reason = _match(flutter_speed, scales.mach)
            result = analyse(flutter_mach)
            point = result.flutter if found is not None else None
        if reason:
            notes.append(f"flutter: {reason}")
    else:
        flutter_mach, iterations, converged = fixed_mach, [], not mach_dependent
        result = analyse(flutter_mach)
        point = result.flutter
    locus = result.locus
    notes.extend(result.notes)
    flutter = None
    if point is not None:
        flutter = CriticalPoint(
            "flutter", point, None, flutter_mach, mach_dependent, converged, tuple(iterations)
        )

    # Divergence
    def divergence_at(mach: float) -> st.DivergencePoint | None:
        return st.divergence(system.section, system.steady_loads(mach), (low, high))

    if matched and mach_dependent:

        def divergence_speed(mach: float) -> float | None:
            found = divergence_at(mach)
            return found.speed if found is not None else None

        div_mach, div_found, div_iterations, div_converged, div_reason = _match(
            divergence_speed, scales.mach
        )
        if div_reason:
            notes.append(f"divergence: {div_reason}")
    else:
        div_mach, div_iterations, div_converged = fixed_mach, [], not mach_dependent
        div_found = 0.0
    div_point = divergence_at(div_mach) if div_found is not None else None
    divergence = None
    if div_point is not None:
        divergence = CriticalPoint(
            "divergence",
            None,
            div_point,
            div_mach,
            mach_dependent,
            div_converged,
            tuple(div_iterations),
        )
    if locus.eigenvalues.size and _unstable_at_start(locus):
        notes.append(
            f"flutter: an oscillatory root is already unstable at the lowest searched speed "
            f"V̄ = {locus.speeds[0]:.4g}; lower [stability] speeds to find where it crosses"
        )
    if method == "pk" and locus.speeds[0] > low:
        notes.append(
            f"p-k sweep starts at V̄ = {locus.speeds[0]:.4g}, where the highest still-air "
            f"mode has k = {PK_MAX_REDUCED_FREQUENCY:g}; below it no flutter is looked for"
        )
    for label, critical in (("flutter", point), ("divergence", div_point)):
        flight = scales.mach(critical.speed) if critical is not None else 0.0
        if flight >= 1.0:
            notes.append(
                f"{label}: V̄ = {critical.speed:.4g} is flight Mach {flight:.4g} (supersonic): "  # type: ignore[union-attr]
                "the subsonic aerodynamics do not hold there; check [section] semichord and "
                "[section.pitch] frequency"
            )
    notes.extend(_validity_notes(system, scales, high, flutter, divergence))
    rfa = system.rfa(flutter_mach)
    check = rfa_error_beyond_fit(system, flutter_mach, point)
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
    return OpenLoop(
        method,
        locus,
        flutter,
        divergence,
        system.rfa(flutter_mach),
        flutter_mach,
        (low, high),
        tuple(notes),
        result.crossings,
        mach_dependent,
        check,
    )


def rfa_error_beyond_fit(
    system: Aeroelastic, mach: float, point: Any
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
    scales: Any,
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


#: The incompressible reference a Mach-dependent provider is compared with in the extras.
REFERENCE_AERODYNAMICS = "theodorsen"


def aerodynamic_extras(system: Aeroelastic, ol: OpenLoop) -> dict[str, Any]:
    """Plain data about the aerodynamics for recordings: the provider's Q(k) beside the
    incompressible reference (for a Mach-dependent provider) and its own diagnostics at the
    flutter reduced frequency."""
    extras: dict[str, Any] = {}
    aero = system.aerodynamics
    geometry = system.section.geometry
    k = ol.rfa.reduced_frequencies
    if aero.mach_dependent:
        from aeroscale.plugins import default_registry

        try:
            reference_cls = default_registry().get("aerodynamics", REFERENCE_AERODYNAMICS).provider
        except (KeyError, AeroscaleError):
            reference_cls = None
        if reference_cls is not None and isinstance(aero, AerodynamicsProvider):
            reference = cast(AerodynamicsProvider, reference_cls())
            extras["aero_comparison"] = {
                "k": k,
                "mach": ol.locus_mach,
                f"{aero.kind} (M = {ol.locus_mach:.4f})": system.loads(ol.locus_mach)(k),
                REFERENCE_AERODYNAMICS: reference.loads(k, 0.0, geometry),
            }
    flutter_k = (
        ol.flutter.flutter.reduced_frequency
        if ol.flutter and ol.flutter.flutter
        else float(k[len(k) // 2])
    )
    diagnostics = aero.diagnostics(np.array([0.0, flutter_k]), ol.locus_mach, geometry)
    if diagnostics:
        extras["convergence"] = diagnostics
    return extras


#: ``progress(stage, done, total)``: told as each stage of a run finishes (the CLI shows it).
Progress = Callable[[str, int, int], None]


def _overflowed(stage: str, exc: FloatingPointError) -> AnalysisError:
    return AnalysisError(
        f"{stage} left the floating-point range ({exc})",
        "a setting is far outside its physical range; see the plausibility rules in "
        "docs/case-files.md",
    )


def _no_progress(stage: str, done: int, total: int) -> None:
    return None


def run(case: Case, progress: Progress | None = None) -> Results:
    """Everything the case declares: open-loop stability, then control and simulations.

    ``progress`` is called after each stage (open loop, closed-loop locus, each simulated
    speed) with the number of stages done and their total; it does no numerics.
    """
    tell = progress or _no_progress
    total = 2 + sum(len(sim.speed_ratios) for sim in case.simulations)
    tell("open-loop stability", 0, total)
    system = aeroelastic_system(case)
    # Floating-point overflow or an invalid operation is an error here, not a warning: no
    # tested case meets one (the suite turns warnings into errors), so one met means a value
    # far outside its physical range has reached the numerics; a result from it would be
    # inf or NaN. (The time loop relaxes this locally: it cuts a diverging record itself.)
    with np.errstate(over="raise", invalid="raise"):
        try:
            ol = open_loop(case, system)
        except np.linalg.LinAlgError as exc:
            raise AnalysisError(
                f"linear algebra failed during the stability analysis: {exc}",
                "check the section parameters and the speed interval",
            ) from exc
        except FloatingPointError as exc:
            raise _overflowed("the stability analysis", exc) from exc
        extras = aerodynamic_extras(system, ol)
        tell("closed loop", 1, total)
        try:
            rows, loci, simulations, notes = closed_loop(case, system, ol, tell, total)
        except FloatingPointError as exc:
            raise _overflowed("the closed-loop analysis", exc) from exc
    tell("done", total, total)
    return Results(
        case_name=case.name,
        settings=case.settings,
        scales=case.scales,
        open_loop=ol,
        closed_loop=rows,
        closed_loop_loci=loci,
        simulations=simulations,
        extras=extras,
        notes=[*case.notes, *ol.notes, *notes],
        section=case.section,
    )


def closed_loop(
    case: Case,
    system: Aeroelastic,
    ol: OpenLoop,
    progress: Progress | None = None,
    total: int = 0,
) -> tuple[list[dict[str, Any]], list[st.RootLocus], list[Any], list[str]]:
    """Closed-loop stability, root locus and simulations of a case with a controller.

    The plant is the RFA state space at the open-loop flutter point's Mach number (the
    paper's convention: the matched-point Mach is kept at speeds above V̄_F). Speeds of
    ``[[simulation]]`` entries are multiples of V̄_F.

    Returns
    -------
    rows : list of dict
        ``{"speed", "speed_ratio", "max_real_part", "stable", "design_speed", "mach"}`` per
        distinct simulated speed (V̄_F alone when there is no simulation).
    loci : list of RootLocus
        The closed-loop root locus against V̄ over the stability interval.
    simulations : list of SimulationResult
    notes : list of str
        What a user should know about how the closed loop was set up.
    """
    controller = case.provider("controller")
    actuator = case.provider("actuator")
    if controller is None or actuator is None:
        return [], [], [], []
    from aeroscale.analysis.plant import actuated_plant, design_gain
    from aeroscale.analysis.simulate import run_simulation
    from aeroscale.model.discrete import closed_loop_eigenvalues
    from aeroscale.providers import ActuatorProvider, ControllerProvider, ObserverProvider

    assert isinstance(controller, ControllerProvider) and isinstance(actuator, ActuatorProvider)
    observer = case.provider("observer")
    assert observer is None or isinstance(observer, ObserverProvider)
    # every [[actuator]] entry in order (their inputs concatenated), or the one actuator
    inputs: Any = [a.instance for a in case.actuators] if len(case.actuators) > 1 else actuator
    names = [a.name for a in case.actuators]
    if ol.flutter is None:
        raise AnalysisError(
            "closed-loop speeds are multiples of the open-loop flutter speed, and the case "
            f"does not flutter in V̄ ∈ [{ol.speeds[0]:g}, {ol.speeds[1]:g}]",
            "widen [stability] speeds",
        )
    flutter_speed = ol.flutter.speed
    mach = ol.locus_mach
    model = system.model(mach)
    b = actuated_plant(model, ol.locus.speeds[0], inputs, case.scales).b_u
    notes: list[str] = []
    if ol.method != "p":
        # The plant is the RFA state space; its own neutral point is the p-method V̄_F.
        plant = st.p_flutter(model, st.p_root_locus(model, ol.locus.speeds), 1e-8)
        if plant is not None:
            notes.append(
                f"closed loop: speeds are multiples of the simulated (RFA) plant's own flutter "
                f"speed V̄ = {plant.speed:.6g}; the p-k flutter speed is {flutter_speed:.6g}"
            )
            flutter_speed = plant.speed
    mach_dependent = system.aerodynamics.mach_dependent

    def machs(speed: float) -> tuple[float, float | None, float]:
        """(mach, aerodynamic_mach, flight_mach) as open_loop reports them."""
        flight = case.scales.mach(speed)
        return (mach if mach_dependent else flight, mach if mach_dependent else None, flight)

    def gain_at(speed: float) -> Any:
        return design_gain(model, speed, inputs, controller, case.scales)

    ratios = sorted({r for sim in case.simulations for r in sim.speed_ratios} or {1.0})
    rows = []
    for ratio in ratios:
        speed = ratio * flutter_speed
        roots = closed_loop_eigenvalues(model.system_matrix(speed), b, gain_at(speed))
        growth = float(np.max(roots.real))
        rows.append(
            {
                "speed": speed,
                "speed_ratio": ratio,
                "max_real_part": growth,
                "stable": growth < 0.0,
                "design_speed": controller.design_speed or speed,
                **dict(zip(("mach", "aerodynamic_mach", "flight_mach"), machs(speed), strict=True)),
            }
        )

    loci = [closed_loop_locus(model, b, gain_at, ol.locus.speeds)]
    tell = progress or _no_progress
    simulations: list[Any] = []
    for settings in case.simulations:
        for ratio in settings.speed_ratios:
            tell(f"simulation '{settings.name}' at {ratio:g} V̄_F", 2 + len(simulations), total)
            speed = ratio * flutter_speed
            result = run_simulation(
                model,
                speed,
                settings,
                inputs,
                controller,
                observer,
                case.scales,
                speed_ratio=ratio,
                names=names,
            )
            if result.overflow_at is not None:
                notes.append(
                    f"simulation '{settings.name}' at {ratio:g} V̄_F diverged past any finite "
                    f"amplitude at t̄ = {result.overflow_at:.4g}; its record stops there"
                )
            reported, aerodynamic, flight = machs(speed)
            simulations.append(
                dataclasses.replace(
                    result,
                    mach=reported,
                    extra={**result.extra, "aerodynamic_mach": aerodynamic, "flight_mach": flight},
                )
            )
    return rows, loci, simulations, notes


def closed_loop_locus(
    model: AeroelasticModel, b: Any, gain_at: Callable[[float], Any], speeds: FloatArray
) -> st.RootLocus:
    """Eigenvalues of A(V̄) − B K(V̄) over ``speeds``, tracked; NaN where no gain exists."""
    size = model.n_states
    eigenvalues = np.full((speeds.size, size), np.nan + 0j)
    for i, speed in enumerate(speeds):
        try:
            a = model.system_matrix(float(speed))
            roots = np.linalg.eigvals(a - b @ gain_at(float(speed)))
        except AnalysisError:  # e.g. not stabilisable at this speed
            continue
        previous = eigenvalues[i - 1] if i else None
        if previous is not None and np.all(np.isfinite(previous)):
            roots = roots[st.track(previous, roots)]
        eigenvalues[i] = roots
    return st.RootLocus(np.asarray(speeds, dtype=float), eigenvalues, "p-closed-loop")
