"""The matched point: the Mach number M at which a critical speed's flight Mach V(M)/a is M.

The analysis at one Mach number is given as a function (:mod:`aeroscale.analysis.openloop`
passes its own), so this module knows only the iteration: secant steps safeguarded by
bisection (:func:`match`), and for flutter the following of the last flutter point between
iterations, checked by the full search at the matched Mach number (:func:`matched_flutter`).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Protocol, TypeVar

from aeroscale.model import stability as st
from aeroscale.results import MatchedIteration

#: Matched-point iteration: tolerance on M and the most iterations.
MATCH_TOLERANCE = 1e-6
MATCH_ITERATIONS = 30
#: Highest Mach number the matched-point iteration may try.
MATCH_MAX_MACH = 0.95

#: ``match`` returns (mach, speed, iterations, converged, reason); ``speed`` is ``None`` when
#: there is no matched point, and ``reason`` says why.
Match = tuple[float, float | None, list[MatchedIteration], bool, str | None]


class HasFlutter(Protocol):
    """An analysis at one Mach number: its first flutter crossing, if any."""

    @property
    def flutter(self) -> st.FlutterPoint | None: ...


Analysis = TypeVar("Analysis", bound=HasFlutter)


class _NoCriticalPoint(Exception):
    """Raised inside the matched-point search when a Mach number has no critical point."""


def match(solve: Callable[[float], float | None], flight_mach: Callable[[float], float]) -> Match:
    """Find M in [0, MATCH_MAX_MACH] with flight_mach(V(M)) = M, V(M) = ``solve(M)``.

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


def matched_flutter(
    analyse: Callable[[float], Analysis],
    flight_mach: Callable[[float], float],
    tolerance: float,
    follow: Callable[[float, st.FlutterPoint], st.FlutterPoint | None] | None = None,
    seed: Callable[[float], st.FlutterPoint | None] | None = None,
) -> tuple[Match, Analysis, st.FlutterPoint | None]:
    """The matched flutter point.

    Parameters
    ----------
    analyse : callable
        The full search at one Mach number (its ``flutter`` is the first crossing).
    flight_mach : callable
        V̄ → flight Mach number V/a.
    tolerance : float
        How far (in V̄) the followed point may be from the full search's at the matched Mach
        number; 0 asks for the same speed, to the last bit.
    follow : callable, optional
        Each iteration follows the last point found (``follow(mach, previous)``; the p-k
        method's local search, the p method's sweep of the grid steps around it); where it
        cannot follow, the full search is used. If the followed point is not the full
        search's first crossing at the matched Mach number, the iteration is redone with the
        full search at every step.
    seed : callable, optional
        The first point to follow (the p-k method: the p method's cheap flutter point);
        without it, the full search's.

    Returns
    -------
    match : Match
        As :func:`match` returns it.
    analysis : Analysis
        The full search at the matched Mach number.
    point : FlutterPoint or None
        Its flutter point (``None`` without a matched point).
    """
    followed: list[st.FlutterPoint] = []
    following = [follow is not None]

    def flutter_speed(mach: float) -> float | None:
        point = None
        if following[0]:
            assert follow is not None
            # Follow the last point, or start from the seed's (cheap) flutter point.
            start = followed[-1] if followed else (seed(mach) if seed is not None else None)
            if start is not None:
                point = follow(mach, start)
        if point is None:
            point = analyse(mach).flutter
        if point is not None:
            followed.append(point)
        return point.speed if point is not None else None

    found = match(flutter_speed, flight_mach)
    result = analyse(found[0])
    point = result.flutter if found[1] is not None else None
    if (
        following[0]
        and found[1] is not None
        and (point is None or abs(point.speed - found[1]) > tolerance)
    ):
        # The followed point is not the full search's first crossing: match again with
        # the full search at every step.
        following[0] = False
        found = match(flutter_speed, flight_mach)
        result = analyse(found[0])
        point = result.flutter if found[1] is not None else None
    return found, result, point
