"""The p-k search: every root at every speed, regression cases of a tracker on
equal steps, independence of the sweep, every crossing, the p cross-check and validity notes."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from aeroscale_aero.theodorsen import TheodorsenAerodynamics, theodorsen_loads, theodorsen_matrices
from aeroscale_approx.roger import RogerApproximation

from aeroscale.analysis.openloop import Aeroelastic, open_loop, stability_at
from aeroscale.case.load import load_case
from aeroscale.model import pk, root_loci
from aeroscale.model import stability as st
from tests._flutter_reference import k_method_neutral_points, section
from tests.conftest import CASES


def _with(case, **stability):
    return dataclasses.replace(case, stability=case.stability.model_copy(update=stability))


def _theodorsen_problem(s):
    loads = st.LoadsInterpolant(
        lambda k: theodorsen_loads(k, s.elastic_axis, s.geometry.hinge), 12.0
    )
    c2 = theodorsen_matrices(s.elastic_axis, s.geometry.hinge).mass
    return pk.PkSystem.build(s, loads, c2), loads


def _pk_first(s, high=6.0):
    problem, loads = _theodorsen_problem(s)
    start = 1.2 * float(problem.still_air.imag.max()) / 12.0
    locus, complete, _ = st.pk_sweep(problem, start, high)
    assert complete
    first = st.first_flutter(st.pk_crossings(problem, locus))
    reference = [p for p in k_method_neutral_points(s, loads) if start < p[0] < high]
    return first, reference


# Regression cases, found by comparing the previous p-k search (tracking from the in-vacuo
# modes with successive substitution on k) with the k method over random sections (ζ = 0,
# where the k method is exact). The previous search missed the flutter of the first two
# (low μ: the apparent mass puts the still-air roots far below the in-vacuo ones, two
# trackers converged onto one root, the flutter mode was never followed), and reported the
# flutter of another mode at 2.158 for the third. The fourth is a near-coalescence: two
# branches' frequencies cross at the flutter point, so the branch of a rank function changes
# there; an earlier version of this search refined onto that jump (2.19060 instead of
# 2.18931).
REGRESSIONS = {
    "low-mu-2.82": section(2.8204011782772014, 0.040226065199470806, 0.31413596729020926,
                           0.16734207013383462, 1.0759349048527687),
    "low-mu-2.28": section(2.2758183723976546, 0.2345657928641619, 0.2446446314780506,
                           0.14271628937161993, 0.6046697947701012),
    "missed-low-speed-flap": section(
        68.66849122285791, -0.04422468171257821, 0.05818398150437076, 0.15858873669656862,
        0.70755913643399, 0.0,
        (0.6, 0.002787770978952317, 0.03387072673501164, 2.0041210756157444),
    ),
    "coalescence-branch-swap": section(20.63993283151527, -0.2364527097025398,
                                       0.37465726266094035, 0.25391437801862293,
                                       0.2007094805378597),
}  # fmt: skip


@pytest.mark.parametrize("name", sorted(REGRESSIONS))
def test_regressions_agree_with_the_k_method(name):
    first, reference = _pk_first(REGRESSIONS[name])
    assert reference, "the k method finds a neutral point in range"
    assert first is not None
    # Both solve the same equation with the same interpolated loads: agreement to the
    # refinement tolerance (10⁻⁷ in V̄) and the ω tolerance of the root solves.
    assert first.speed == pytest.approx(reference[0][0], rel=1e-6)
    assert first.frequency_ratio == pytest.approx(reference[0][1], rel=1e-6)


def test_every_root_is_a_fixed_point_near_coalescence():
    # Where two frozen-k eigenvalues nearly coalesce |d Im λ/dk|/V̄ exceeds 1 and
    # successive substitution on k oscillates; the bracketing solve does not care.
    s = REGRESSIONS["coalescence-branch-swap"]
    problem, _ = _theodorsen_problem(s)
    speeds = np.linspace(2.1, 2.3, 9)
    for speed, roots in zip(speeds, pk.roots_at(problem, speeds), strict=True):
        oscillatory = roots[roots.imag > pk.OSCILLATORY]
        assert oscillatory.size == s.dof
        frozen = problem.frozen(np.full(oscillatory.size, speed), oscillatory.imag)
        for root, values in zip(oscillatory, frozen, strict=True):
            # The root is an eigenvalue of the frozen problem at its own k: to the sweep's ω
            # tolerance (pk.SWEEP_XTOL = 10⁻⁷ relative) times |d Im λ/dω| = O(1) — 10⁻⁶.
            assert np.min(np.abs(values - root)) < 10 * pk.SWEEP_XTOL * max(1.0, abs(root))


@pytest.mark.parametrize("name", sorted(REGRESSIONS))
def test_refined_speeds_by_continuation_are_the_roots_of_the_independent_search(name):
    # roots_between (continuation from two neighbouring speeds) must give the roots that
    # roots_at (the scan) gives at the same speeds, or fall back to it: the same number of
    # roots and each within the ω tolerance of both solves (pk.SWEEP_XTOL = 10⁻⁷ relative,
    # twice, times |d Im λ/dω| = O(1): 10⁻⁶ with margin).
    problem, _ = _theodorsen_problem(REGRESSIONS[name])
    start = 1.2 * float(problem.still_air.imag.max()) / 12.0
    grid = root_loci.initial_grid(start, 6.0)
    known = pk.roots_at(problem, grid)
    middle = 0.5 * (grid[:-1] + grid[1:])
    continued = pk.roots_between(problem, middle, known[:-1], known[1:])
    for found, scanned in zip(continued, pk.roots_at(problem, middle), strict=True):
        assert found.size == scanned.size
        scale = np.maximum(1.0, np.abs(scanned))
        assert np.all(np.abs(np.sort_complex(found) - np.sort_complex(scanned)) < 1e-6 * scale)


def test_continuation_falls_back_where_the_neighbours_disagree():
    # A neighbour with one root fewer (as where a pair of real roots forms) must not be
    # continued from: the speed is searched from scratch, and gives all its roots.
    problem, _ = _theodorsen_problem(REGRESSIONS["coalescence-branch-swap"])
    speeds = np.array([2.0, 2.1, 2.2])
    low, middle, high = pk.roots_at(problem, speeds)
    (found,) = pk.roots_between(problem, speeds[1:2], [low[1:]], [high])
    assert np.array_equal(found, middle)


def test_seeds_are_the_still_air_roots():
    # At μ = 2.82 the apparent mass lowers the roots a long way below the in-vacuo ones;
    # p-k roots tend to the still-air roots as V̄ → 0.
    s = REGRESSIONS["low-mu-2.82"]
    c2 = theodorsen_matrices(s.elastic_axis, None).mass
    still = pk.still_air_roots(s, c2).imag
    in_vacuo = pk.still_air_roots(s, None).imag
    assert still[1] < 0.7 * in_vacuo[1]  # 1.37 against 2.16
    exact = pk.PkSystem.build(s, lambda k: theodorsen_loads(k, s.elastic_axis, None), c2)
    roots = pk.roots_at(exact, np.array([0.005]))[0]
    oscillatory = np.sort(roots[roots.imag > 0].imag)
    # At V̄ = 0.005 the circulatory loads are O(V̄): frequencies within 2 % of still air.
    np.testing.assert_allclose(oscillatory, still, rtol=0.02)


@pytest.fixture(scope="module")
def incompressible_pk():
    case = load_case(CASES / "presente2001" / "incompressible.toml")
    return _with(case, method="pk")


@pytest.fixture(scope="module")
def pk_flutter(incompressible_pk):
    """The p-k flutter point of the incompressible case over its own speeds (computed once)."""
    return open_loop(incompressible_pk).flutter


@pytest.mark.parametrize(
    "top",
    # [0.1, 1000]: test_crossings_list_every_crossing; 1e6 costs a sweep over six decades.
    [200.0, pytest.param(1e6, marks=pytest.mark.slow)],
)
def test_wide_speed_ranges_find_the_same_flutter(incompressible_pk, pk_flutter, top):
    # A tracker on equal steps finds 2.6573 at 0 Hz on [0.1, 200], the divergence speed on
    # [0.1, 1000] and nothing on [0.1, 1e6].
    reference = pk_flutter
    wide = open_loop(_with(incompressible_pk, speeds=[0.1, top]))
    assert wide.flutter is not None
    assert abs(wide.flutter.speed - reference.speed) < 1e-6
    assert wide.flutter.flutter.frequency_ratio == pytest.approx(0.5682, abs=1e-4)
    assert any("far beyond where the theodorsen aerodynamics hold" in n for n in wide.notes)


@pytest.mark.parametrize("method", ["p", "pk"])
def test_flutter_does_not_depend_on_speeds_or_steps(incompressible_pk, pk_flutter, method):
    case = _with(incompressible_pk, method=method)
    base = (pk_flutter if method == "pk" else open_loop(case).flutter).speed
    for update in ({"speeds": [0.1, 1000.0]}, {"steps": 50}, {"steps": 5000}):
        assert abs(open_loop(_with(case, **update)).flutter.speed - base) < 1e-6, update


def test_crossings_list_every_crossing(incompressible_pk):
    result = open_loop(_with(incompressible_pk, speeds=[0.1, 1000.0]))
    crossings = result.crossings
    assert [c.direction for c in crossings] == ["destabilising", "re-stabilising"]
    # On [0.1, 1000] a tracker on equal steps reports the divergence speed as flutter.
    assert abs(result.flutter.speed - open_loop(incompressible_pk).flutter.speed) < 1e-6
    assert crossings[0] is result.flutter.flutter or crossings[0] == result.flutter.flutter
    case = _with(incompressible_pk, speeds=[0.1, 1000.0])
    document = open_loop(case)
    from aeroscale.results import OpenLoop

    assert isinstance(document, OpenLoop)
    rows = document.crossings_json(case.scales)
    assert {"speed", "frequency_ratio", "mach", "mode", "direction"} <= set(rows[0])
    assert rows[0]["mach"] == pytest.approx(case.scales.mach(rows[0]["speed"]))
    # The hump re-stabilises far above the flutter speed (V̄ ≈ 776), same mode.
    assert rows[1]["mode"] == rows[0]["mode"] and rows[1]["speed"] > 700


def test_p_method_lists_crossings_too(incompressible_case):
    result = open_loop(_with(incompressible_case, speeds=[0.1, 1000.0]))
    assert [c.direction for c in result.crossings][:2] == ["destabilising", "re-stabilising"]


def test_incompressible_flutter_above_m03_is_noted(incompressible_case):
    notes = open_loop(incompressible_case).notes
    note = next(n for n in notes if n.startswith("flutter at flight M"))
    assert "M = 0.705" in note and "ΔM = 0.405" in note


def _textbook_system():
    case = load_case(CASES / "textbook" / "hodges_pierce.toml")
    approx = RogerApproximation()
    return case, Aeroelastic(case.section, TheodorsenAerodynamics(), approx)


def test_a_crossing_the_pk_search_misses_is_resolved_locally(monkeypatch):
    _, system = _textbook_system()
    honest = stability_at(system, 0.0, (0.2, 4.0), "pk", 1e-6)
    monkeypatch.setattr(st, "pk_crossings", lambda *a, **k: [])
    recovered = stability_at(system, 0.0, (0.2, 4.0), "pk", 1e-6)
    assert recovered.flutter is not None and not recovered.notes
    assert abs(recovered.flutter.speed - honest.flutter.speed) < 1e-6


def test_an_unresolved_p_flutter_is_noted(monkeypatch):
    _, system = _textbook_system()
    monkeypatch.setattr(st, "pk_crossings", lambda *a, **k: [])
    monkeypatch.setattr(st, "pk_confirm", lambda *a, **k: None)
    result = stability_at(system, 0.0, (0.2, 4.0), "pk", 1e-6)
    assert result.flutter is None
    assert any("the p method (RFA) finds flutter" in n for n in result.notes)


def test_loads_spline_is_accurate():
    loads = lambda k: theodorsen_loads(k, -0.2, 0.8)  # noqa: E731
    spline = st.LoadsInterpolant(loads, 9.6)
    k = np.geomspace(0.05, 2.0, 500)
    exact = loads(k)
    floor = 0.01 * np.abs(exact).max(axis=0)
    error = np.abs(spline(k) - exact) / np.maximum(np.abs(exact), floor)
    # 160 points, ~40 per decade below k = 2: 3.5·10⁻⁷ measured; a flutter speed moves by
    # about half the relative load error.
    assert error.max() < 1e-6
    assert spline(0.3).shape == (3, 3)


def test_assign_is_optimal():
    rng = np.random.default_rng(3)
    from scipy.optimize import linear_sum_assignment

    for shape in [(4, 5), (5, 4), (6, 6), (18, 18), (1, 3), (7, 2)]:
        for trial in range(40):
            cost = rng.random(shape)
            if trial % 4 == 1:  # ties: many equal optima
                cost = np.floor(4 * cost)
            if trial % 4 == 2:  # a missing root: never paired while another pairing exists
                cost[rng.integers(shape[0]), :] = np.inf
                cost[:, rng.integers(shape[1])] = np.nan
            rows, cols = root_loci.assign(cost)
            finite = np.isfinite(cost)
            r, c = linear_sum_assignment(np.where(finite, cost, 1e300))
            assert rows.size == r.size == min(shape)
            assert np.all(np.diff(rows) > 0) and np.unique(cols).size == cols.size
            assert (~finite[rows, cols]).sum() == (~finite[r, c]).sum()
            mine, scipys = (
                np.where(finite, cost, 0.0)[i, j].sum() for i, j in ((rows, cols), (r, c))
            )
            # 1e-12: the potentials' rounding over at most 18 augmentations of costs ≤ 4.
            assert mine == pytest.approx(scipys, rel=1e-12, abs=1e-12)


# Shrunk by the slow property test (tests/test_pk_property.py), dlm at M = 0.5.
def test_low_mu_dlm_pk_is_exact_where_the_p_method_is_not():
    # μ = e: a 1.8 % RFA misfit moves the p method's V̄_F by 19 % (1.823 at ζ = 0); p-k equals
    # the k method.
    from tests.test_pk_property import K_MAX, _problem

    s = section(np.e, 0.0, 0.0, 0.5, 0.5, 0.0)
    problem, loads, _, _ = _problem("dlm", s)
    start = float(problem.still_air.imag.max()) / (0.9 * K_MAX)
    locus, _, _ = st.pk_sweep(problem, start, 6.0)
    first = st.first_flutter(st.pk_crossings(problem, locus))
    reference = k_method_neutral_points(s, loads)
    assert first.speed == pytest.approx(reference[0][0], rel=1e-6)
    assert first.speed == pytest.approx(1.5355, abs=1e-4)


def test_unconfirmed_p_flutter_is_noted_and_not_searched_beyond_the_range():
    # The p method finds a low-frequency crossing (ω = 0.056) at V̄ = 5.688 that p-k does
    # not have; the local re-solve must stay inside the range (it found 6.447 > 6 before).
    from tests.test_pk_property import K_MAX, _problem

    s = section(54.598150033144236, -0.4, 0.0, 0.25, 0.1875, 0.02, (0.5, 0.0, 0.03125, 1.0))
    problem, _, system, mach = _problem("dlm", s)
    start = float(problem.still_air.imag.max()) / (0.9 * K_MAX)
    result = stability_at(system, mach, (start, 6.0), "pk", 1e-6)
    assert result.flutter is None
    assert any("does not confirm" in n for n in result.notes)


def _planted_dip(depth, centre, width):
    """One DOF, still-air frequency 1, M̄ = K̄ = 1, C̄ = 0: at V̄ = 1 the frozen root is
    i√(1 − q(k)) for the planted real loads Q = q(k) = depth·exp(−((k − centre)/width)²), so
    f_0(ω) = √(1 − q(ω)) − ω has its zero at ω = 1 and, where the dip reaches below the line
    ω, a pair of zeros about ``centre`` (a near-miss: two p-k roots inside one scan cell,
    f_0 > 0 at both ends of the cell)."""

    def q(k):
        k = np.asarray(k, dtype=float)
        return (depth * np.exp(-(((k - centre) / width) ** 2))).reshape(-1, 1, 1).astype(complex)

    one = np.eye(1)
    return pk.PkSystem(one, np.zeros((1, 1)), one, q, np.array([1j]), q)


def _planted_zeros(depth, centre, width):
    w = np.linspace(1e-4, 1.6, 400_001)
    f = np.sqrt(1.0 - depth * np.exp(-(((w - centre) / width) ** 2))) - w
    i = np.flatnonzero(np.diff(np.sign(f)) != 0)
    return 0.5 * (w[i] + w[i + 1])


def test_a_planted_pair_inside_one_scan_cell_is_found():
    # The dip (width 0.2 in k) spans the scan cell [0.38, 0.75] at V̄ = 1 and its neighbours'
    # slopes, so the cell is split at its midpoint and both zeros of the pair are found,
    # besides the one at ω = 1: to the sweep's tolerance in ω (10⁻⁷ relative; the reference
    # zeros are on a grid of step 4·10⁻⁶).
    expected = _planted_zeros(0.8, 0.55, 0.2)
    assert expected.size == 3
    (found,) = pk.roots_at(_planted_dip(0.8, 0.55, 0.2), np.array([1.0]))
    assert np.allclose(np.sort(found.imag), expected, atol=1e-5)


def _planted_spline(depth, centre, width, step=0.005):
    """The planted dip of :func:`_planted_dip` through the p-k runs' loads spline
    (``LoadsInterpolant``) on a uniform k grid of ``step``: p-k runs always see a spline, and
    the certified scan expands its pieces (a plain callable has none: the sampled scan)."""
    q = _planted_dip(depth, centre, width).loads
    loads = st.LoadsInterpolant(q, 2.0, grid=np.arange(0.0, 2.0 + step / 2, step))
    one = np.eye(1)
    return pk.PkSystem(one, np.zeros((1, 1)), one, loads, np.array([1j]), loads.scaled(one))


def _spline_zeros(system, speed=1.0):
    """Sign changes of f_0(ω) = Im λ(ω/V̄) − ω on a dense ω grid (step 4·10⁻⁶)."""
    w = np.linspace(1e-4, 1.6, 400_001)
    f = system.frozen(np.full(w.size, speed), w)[:, 1].imag - w
    i = np.flatnonzero(np.diff(np.sign(f)) != 0)
    return 0.5 * (w[i] + w[i + 1])


def test_a_narrow_planted_pair_inside_one_scan_cell_is_found():
    # The pair from a dip of width 0.05, inside the sampled scan's cell [0.38, 0.75], whose
    # samples see none of it. Through the loads spline (step 0.005 in k: 20 knots per
    # width, the spline's own zeros within 10⁻⁴ of the planted ones), the certified scan
    # finds all three zeros, to the sweep's tolerance against the dense sign changes.
    system = _planted_spline(0.8, 0.55, 0.05)
    expected = _spline_zeros(system)
    assert expected.size == 3
    assert np.allclose(expected, _planted_zeros(0.8, 0.55, 0.05), atol=1e-4)
    (found,) = pk.roots_at(system, np.array([1.0]))
    assert np.allclose(np.sort(found.imag), expected, atol=1e-5)


def test_the_splines_own_narrow_feature_between_scan_samples_is_found():
    # A narrower dip (width 0.02, on knots 0.002 apart) that the sampled scan, run on the same
    # spline, does not see (one zero: the estimated split misses the pair); the certified
    # scan does (three). Its roots are fixed points: Im λ(ω/V̄) = ω to the tolerance.
    system = _planted_spline(0.8, 0.55, 0.02, step=0.002)
    expected = _spline_zeros(system)
    assert expected.size == 3
    (scanned,) = pk.scanned_roots_at(system, np.array([1.0]))
    assert scanned.size == 1
    (found,) = pk.roots_at(system, np.array([1.0]))
    assert np.allclose(np.sort(found.imag), expected, atol=1e-5)


def test_a_callable_without_pieces_is_scanned():
    # Loads that are a plain callable have no spline pieces to enclose: roots_at falls back
    # to the sampled scan there (and the narrow pair is, as documented, missed).
    system = _planted_dip(0.8, 0.55, 0.05)
    assert pk._pieces(system) is None
    (found,) = pk.roots_at(system, np.array([1.0]))
    (scanned,) = pk.scanned_roots_at(system, np.array([1.0]))
    assert np.array_equal(found, scanned)
    assert found.size == 1
