"""The p method's matched-point iterates: the sweep of the grid steps near the last flutter
point (``stability.p_flutter_near``) gives the full sweep's first crossing to the last bit,
and the iteration redoes itself with the full search when the two differ at the matched Mach
number (``matched.matched_flutter`` with tolerance 0)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

from aeroscale.analysis import openloop
from aeroscale.analysis.matched import matched_flutter
from aeroscale.case.load import load_case
from aeroscale.model import stability as st
from tests.conftest import CASES

FULL_SCALE = CASES / "presente2001" / "full_scale.toml"


@pytest.fixture(scope="module")
def full_scale():
    case = load_case(FULL_SCALE)
    return case, openloop.aeroelastic_system(case)


def _full_search(model, case) -> st.FlutterPoint:
    low, high = case.stability.speeds
    locus = st.p_sweep(model, low, high, case.stability.steps)
    point = st.first_flutter(st.p_crossings(model, locus, case.stability.tolerance))
    assert point is not None
    return point


@pytest.mark.parametrize("mach", [0.0, 0.66, 0.705])
@pytest.mark.parametrize("offset", [0.93, 1.0, 1.07])
def test_the_near_sweep_is_the_full_sweeps_first_crossing_to_the_last_bit(full_scale, mach, offset):
    # Offsets as large as the first matched-point step (V̄_F moves 6.4 % from M = 0 to
    # 0.705 on this section). Equality, not a tolerance: an iterate differing by 1e-7 moves
    # a path-dependent iteration (minimum_state.toml) to another matched Mach number. It is
    # not automatic: the full sweep on another starting grid (steps = 0 or 37 for 50)
    # brackets the crossing differently and moves it by 4e-16 to 5e-15 at these Mach numbers.
    case, system = full_scale
    model = system.model(mach)
    full = _full_search(model, case)
    low, high = case.stability.speeds
    near = st.p_flutter_near(
        model, low, high, full.speed * offset, case.stability.tolerance, case.stability.steps
    )
    assert near is not None
    assert near.speed == full.speed
    assert near.frequency_ratio == full.frequency_ratio
    np.testing.assert_array_equal(near.mode_shape, full.mode_shape)


def test_the_near_sweep_gives_up_where_it_cannot_see_the_first_crossing(full_scale):
    case, system = full_scale
    model = system.model(0.66)
    full = _full_search(model, case)
    low, high = case.stability.speeds
    tolerance, steps = case.stability.tolerance, case.stability.steps
    # Below: no crossing in the window. Above: the flutter root is already unstable at the
    # window's first speed, so the first crossing is below it.
    assert st.p_flutter_near(model, low, high, 0.6 * full.speed, tolerance, steps) is None
    assert st.p_flutter_near(model, low, high, 1.5 * full.speed, tolerance, steps) is None


@dataclass(frozen=True)
class _At:
    flutter: st.FlutterPoint | None


def _point(speed: float) -> st.FlutterPoint:
    return st.FlutterPoint(speed, 0.4, 0.4j, np.ones(3, dtype=complex), 0)


def _section_speed(mach: float) -> float:
    # A smooth V̄_F(M) with a matched point near M = 0.66 (flight Mach = 0.3 V̄).
    return 2.45 - 0.25 * mach**2


def _flight(speed: float) -> float:
    return 0.3 * speed


def _iterate(follow):
    searched: list[float] = []

    def analyse(mach: float) -> _At:
        searched.append(mach)
        return _At(_point(_section_speed(mach)))

    found, _, point = matched_flutter(analyse, _flight, 0.0, follow)
    return found, point, searched


def test_a_followed_point_equal_to_the_full_search_is_kept():
    found, point, searched = _iterate(lambda mach, _: _point(_section_speed(mach)))
    reference, _, _ = _iterate(None)
    assert [it.mach for it in found[2]] == [it.mach for it in reference[2]]
    # The full search at M = 0 (the first point to follow) and at the matched Mach number.
    assert searched == [0.0, found[0]]
    assert point is not None and point.speed == found[1]


def test_a_followed_point_one_ulp_off_redoes_the_iteration_with_the_full_search():
    def follow(mach: float, _: st.FlutterPoint) -> st.FlutterPoint:
        return _point(np.nextafter(_section_speed(mach), np.inf))

    found, point, searched = _iterate(follow)
    reference, _, full = _iterate(None)
    assert [(it.mach, it.speed) for it in found[2]] == [(it.mach, it.speed) for it in reference[2]]
    # The first attempt searched M = 0 and its matched Mach number, then every step in full.
    assert searched[2:] == full
    assert point is not None and point.speed == reference[1]


def test_the_matched_iterates_are_the_full_searchs(full_scale, monkeypatch):
    case, _ = full_scale
    searched: list[float] = []
    full_search = openloop.stability_at

    def counted(system, mach, *args, **kwargs):
        searched.append(mach)
        return full_search(system, mach, *args, **kwargs)

    monkeypatch.setattr(openloop, "stability_at", counted)
    fast = openloop.open_loop(case, openloop.aeroelastic_system(case)).flutter
    # Two full searches, at M = 0 and at the matched Mach number: the followed iterates were
    # the full search's there, so the iteration was not redone (a wrong p_flutter_near would
    # be caught by the tolerance-0 check and redo it, searching every iterate in full).
    assert fast is not None and searched == [0.0, fast.aerodynamic_mach]
    monkeypatch.setattr(st, "p_flutter_near", lambda *args, **kwargs: None)
    full = openloop.open_loop(case, openloop.aeroelastic_system(case)).flutter
    assert fast is not None and full is not None
    assert fast.iterations == full.iterations
    assert fast.flutter.speed == full.flutter.speed
