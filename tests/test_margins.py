"""Stability margins of the paper's closed loop, the LQR guarantee, python-control's
recomputation, and the closed-loop flutter speed (docs/theory.md §10)."""

from __future__ import annotations

import math
from pathlib import Path

import control as ct
import numpy as np
import pytest

from aeroscale.analysis import interchange as ic
from aeroscale.case.load import load_case
from aeroscale.case.modifier import parse_modifier
from aeroscale.model import margins as mg

ROOT = Path(__file__).resolve().parent.parent
CONTROL = ROOT / "cases" / "presente2001" / "full_scale_control.toml"

#: The LQR guarantee: |1 + L| ≥ 1 ⇒ gain margins [1/2, ∞) and phase margin ≥ 60°.
LOWER_LQR_DB = 20.0 * math.log10(0.5)


@pytest.fixture(scope="module")
def case(shipped):
    return shipped.document(CONTROL)[0]


@pytest.fixture(scope="module")
def document(shipped):
    """The shipped case's results document (run once a session: tests/conftest.py)."""
    return shipped.document(CONTROL)[1]


def _entries(row, law):
    return [m for m in row["margins"] if m["law"] == law]


def test_every_closed_loop_point_reports_margins(document):
    assert [r["speed_ratio"] for r in document["closed_loop"]] == [1.0, 1.025, 1.05]
    for row in document["closed_loop"]:
        laws = [(m["loop"], m["law"]) for m in row["margins"]]
        # one input: no "all" entry; the case has an observer: both laws
        assert laws == [("flap.hinge_moment", "full-state"), ("flap.hinge_moment", "observer")]
        for m in row["margins"]:
            lower, upper = m["gain_margin_db"]
            assert lower is None or lower <= 0.0
            assert upper is None or upper >= 0.0
            assert isinstance(m["meets_requirement"], bool)


def test_lqr_full_state_margins_meet_the_guarantee(case, document):
    """Every row is at its own design speed (the case's LQR is designed at each speed), the
    loop broken at the hinge-moment input the gain was designed for. The guarantee applies to
    the linear plant: the flap actuator here is a pure moment input (no actuator states), and
    its saturation is a nonlinearity of the time loop that linear margins do not see."""
    for row in document["closed_loop"]:
        assert row["design_speed"] == row["speed"]
        (m,) = _entries(row, "full-state")
        lower, upper = m["gain_margin_db"]
        # 1e-9 dB: the crossing is polished to ~1e-15 in frequency
        assert lower is None or lower <= LOWER_LQR_DB + 1e-9
        assert upper is None
        assert m["phase_margin_deg"] >= 60.0
        # |1 + L(jω)| ≥ 1 on a dense grid (python-control's frequency response of the loop)
        loop = ic.loop(case, speed_ratio=row["speed_ratio"])
        omega = np.logspace(-3, 3, 3000)
        response = loop(1j * omega).ravel()
        # 1e-9: round-off of the Riccati solution (its residual is ~1e-12 relative)
        assert np.min(np.abs(1.0 + response)) >= 1.0 - 1e-9


def test_observer_in_the_loop_has_smaller_margins(document):
    """LQG has no guaranteed margins: above V̄_F the Kalman filter in the loop costs phase and
    gain margin, and the MIL-A-8870C requirement fails."""
    for row in document["closed_loop"][1:]:
        (full,) = _entries(row, "full-state")
        (lqg,) = _entries(row, "observer")
        assert lqg["phase_margin_deg"] < full["phase_margin_deg"] - 30.0
        assert lqg["disk_margin"] < full["disk_margin"]
        assert lqg["gain_margin_db"][0] > full["gain_margin_db"][0]
        assert not lqg["meets_requirement"] and full["meets_requirement"]
        assert "observer" in row["requirement_note"]


def test_python_control_recomputes_the_reported_margins(case, document):
    """``control.stability_margins`` and ``control.disk_margins`` on ``aeroscale.loop(...)``
    give the reported numbers to 1e-6 (the full-state loop has 18 states, where
    python-control's polynomial crossings are accurate; see aeroscale/model/margins.py)."""
    w_alpha = case.scales.pitch_frequency
    for row in document["closed_loop"]:
        (m,) = _entries(row, "full-state")
        loop = ic.loop(case, speed_ratio=row["speed_ratio"])
        gm, pm, _, _, wgc, _ = ct.stability_margins(loop, returnall=True)
        best = int(np.argmin(np.abs(pm)))
        assert abs(pm[best]) == pytest.approx(m["phase_margin_deg"], rel=1e-6)
        assert wgc[best] * w_alpha / (2 * math.pi) == pytest.approx(
            m["gain_crossover_hz"], rel=1e-6
        )
        lower = max((g for g in gm if g < 1.0), default=0.0)
        upper = min((g for g in gm if g > 1.0), default=math.inf)
        assert mg.decibels(lower) == pytest.approx(m["gain_margin_db"][0] or -math.inf, rel=1e-6)
        assert m["gain_margin_db"][1] is None and math.isinf(upper)
        delays = [math.radians((p + 360.0) % 360.0) / w for p, w in zip(pm, wgc, strict=True)]
        assert min(delays) / w_alpha == pytest.approx(m["delay_margin_s"], rel=1e-6)
        omega = m["disk_frequency_hz"] * 2 * math.pi / w_alpha
        alpha, _, phase = ct.disk_margins(loop, np.array([omega]), skew=0.0)
        assert alpha == pytest.approx(m["disk_margin"], rel=1e-6)
        assert phase == pytest.approx(m["disk_phase_margin_deg"], rel=1e-6)
        # the reported disk margin is the worst over frequency (a dense grid finds no lower)
        alpha_grid, _, _ = ct.disk_margins(loop, np.logspace(-3, 3, 2000), skew=0.0)
        assert alpha_grid >= m["disk_margin"] * (1 - 1e-9)


def test_gain_margins_bound_the_stable_gains(case, document):
    """Independently of any frequency response: k·L is stable just inside the reported gain
    margins and unstable just outside (the eigenvalues of A_L − k B_L C_L)."""
    for row in document["closed_loop"][1:]:
        for law in ("full-state", "observer"):
            (m,) = _entries(row, law)
            loop = ic.loop(case, speed_ratio=row["speed_ratio"], observer=law == "observer")
            a, b, c = (np.asarray(x) for x in (loop.A, loop.B, loop.C))
            for db, inside in zip(m["gain_margin_db"], (1.0 + 1e-6, 1.0 - 1e-6), strict=True):
                if db is None:
                    continue
                k = 10.0 ** (db / 20.0)
                growth = [
                    np.max(np.linalg.eigvals(a - f * k * b @ c).real) for f in (inside, 2 - inside)
                ]
                assert growth[0] < 0.0 < growth[1]


def test_closed_loop_system_poles_are_the_reported_eigenvalues(case, document):
    for row in document["closed_loop"]:
        system = ic.closed_loop_system(case, speed_ratio=row["speed_ratio"])
        # 1e-9: the same A − B K, assembled by control.interconnect instead of by hand
        assert np.max(system.poles().real) == pytest.approx(row["max_real_part"], abs=1e-9)
        with_observer = ic.closed_loop_system(case, speed_ratio=row["speed_ratio"], observer=True)
        assert with_observer.nstates == 2 * system.nstates
        # separation: the observer adds its own (stable) poles to those of A − B K
        poles = with_observer.poles()
        assert np.max(poles.real) >= row["max_real_part"] - 1e-9
        assert np.max(poles.real) < 0.0
        assert set(system.input_labels) == {"flap:hinge_moment"}


def test_loop_is_in_the_negative_feedback_convention(case, document):
    row = document["closed_loop"][-1]
    loop = ic.loop(case, speed_ratio=row["speed_ratio"])
    assert np.max(ct.feedback(loop).poles().real) == pytest.approx(row["max_real_part"], abs=1e-9)


def test_closed_loop_flutter_speed(case, document):
    """The fixed gain (designed at V̄_F) goes unstable a little above V̄_F; redesigned at each
    speed, LQR keeps the loop stable up to the end of the searched interval."""
    flutter = document["closed_loop_flutter"]
    fixed = flutter["fixed_gain"]
    assert 1.0 < fixed["speed_ratio"] < 2.0
    assert fixed["speed"] == pytest.approx(fixed["speed_ratio"] * flutter["flutter_speed"])
    assert flutter["scheduled"] is None
    assert any(n.startswith("scheduled: stable") for n in flutter["notes"])
    # the growth rate changes sign at the reported speed (bisected to 1e-10 relative)
    from aeroscale.analysis.openloop import aeroelastic_system, open_loop
    from aeroscale.analysis.plant import actuated_plant, design_gain

    system = aeroelastic_system(case)
    ol = open_loop(case, system)
    model = system.model(ol.locus_mach)
    actuator, controller = case.provider("actuator"), case.provider("controller")
    gain = design_gain(model, flutter["design_speed"], actuator, controller, case.scales)
    b = actuated_plant(model, fixed["speed"], actuator, case.scales).b_u
    rates = [
        np.max(np.linalg.eigvals(model.system_matrix(fixed["speed"] * f) - b @ gain).real)
        for f in (1 - 1e-8, 1 + 1e-8)
    ]
    assert rates[0] < 0.0 < rates[1]


def test_requirement_table_sets_pass_and_fail(case):
    """``[margins] phase_deg = 86`` fails the V̄_F point's full-state loop (85.2°); the table is
    read from the case's settings, with MIL-A-8870C's defaults without it."""
    from aeroscale.analysis.margins import point_margins, requirement_of

    strict = load_case(CONTROL, modifiers=[parse_modifier("margins.phase_deg=86.0")])
    requirement = requirement_of(strict.settings)
    assert (requirement.gain_db, requirement.phase_deg) == (6.0, 86.0)
    assert (requirement_of(case.settings).gain_db, requirement_of(case.settings).phase_deg) == (
        6.0,
        45.0,
    )
    _, parts = ic._parts(case, 1.0, observer=False)
    (full,), note = point_margins(parts, requirement, case.scales)
    assert not full["meets_requirement"]
    assert note is not None and "±6 dB, 86°" in note and "phase 85.2°" in note
    (full,), note = point_margins(parts, requirement_of(case.settings), case.scales)
    assert full["meets_requirement"] and note is None


def test_margins_of_a_known_loop():
    """A closed form: L(s) = k/(s+1)³ has its phase crossover at ω = √3
    with |L| = k/8, so the upper gain margin is 8/k; here k = 2 (a 4 = 12.04 dB margin)."""
    a = np.array([[-1.0, 1.0, 0.0], [0.0, -1.0, 1.0], [0.0, 0.0, -1.0]])
    b = np.array([[0.0], [0.0], [1.0]])
    c = np.array([[2.0, 0.0, 0.0]])
    m = mg.siso_margins(mg.Loop(a, b, c))
    assert m.gain_margin[1] == pytest.approx(4.0, rel=1e-12)
    assert m.phase_crossover == pytest.approx(math.sqrt(3.0), rel=1e-12)
    assert m.gain_margin[0] == 0.0  # open-loop stable: no lower margin
    # gain crossover: |L| = 2/(1 + ω²)^{3/2} = 1 ⇒ ω² = 2^{2/3} − 1
    w = math.sqrt(2.0 ** (2.0 / 3.0) - 1.0)
    assert m.gain_crossover == pytest.approx(w, rel=1e-12)
    assert m.phase_margin == pytest.approx(180.0 - 3.0 * math.degrees(math.atan(w)), rel=1e-12)
    assert m.delay_margin == pytest.approx(math.radians(m.phase_margin) / w, rel=1e-12)


def test_several_inputs_loop_at_a_time_and_all_at_once():
    """Flap and PZT twist: one loop per input (the other closed) and ``"all"``. With a
    diagonal R̄ the LQR guarantee holds loop at a time; a perturbation of one channel is one of
    all channels at once (the others at 1), so the simultaneous disk margin is the smaller."""
    from aeroscale.analysis.margins import point_margins, requirement_of

    case = load_case(ROOT / "cases" / "presente2001" / "flap_and_pzt.toml")
    _, parts = ic._parts(case, 1.025, observer=True)
    entries, _ = point_margins(parts, requirement_of(case.settings), case.scales)
    assert [(m["loop"], m["law"]) for m in entries] == [
        (loop, law)
        for law in ("full-state", "observer")
        for loop in ("flap.hinge_moment", "pzt-twist.moment", "all")
    ]
    for law in ("full-state", "observer"):
        *single, together = (m for m in entries if m["law"] == law)
        assert together["disk_margin"] <= min(m["disk_margin"] for m in single) + 1e-12
        # undefined classical keys (NaN here, null in results.json)
        assert all(math.isnan(v) for v in together["gain_margin_db"])
        assert math.isnan(together["phase_margin_deg"])
    for m in entries[:2]:  # before the JSON cleaning an unbounded margin is ±inf
        lower, upper = m["gain_margin_db"]
        assert lower <= LOWER_LQR_DB + 1e-9 and math.isinf(upper)
        assert m["phase_margin_deg"] >= 60.0
