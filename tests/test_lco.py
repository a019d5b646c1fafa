"""The limit-cycle analysis: the exact flow of a freeplay plant against a closed form, the
band-width scaling, settling, shooting and its Floquet multipliers against a perturbed time
run, the continued branch, the [lco] table and ``aeroscale lco``'s bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest

from aeroscale.analysis.lco import lco_analysis, plant_at
from aeroscale.analysis.openloop import aeroelastic_system, open_loop
from aeroscale.case.lco import LcoSettings, speed_ratio_list
from aeroscale.case.load import load_case_text
from aeroscale.contracts import Plant, Spring
from aeroscale.model import lco as nl
from tests.conftest import run_cli

# A three-DOF section in the proportions of Conner et al. (1997) (a = −0.5, c = 0.5, x_α
# 0.434, r_α² 0.7321, x_β 0.02): the section with its flap spring removed flutters below the
# section's own flutter speed, so flap freeplay gives LCO below V_F. Incompressible flow:
# the tests are about the nonlinear analyses, not the aerodynamics.
SECTION = """
schema = 1
[case]
name = "freeplay-section"
[section]
semichord = "0.127 m"
mass_ratio = 40.0
elastic_axis = -0.5
damping_ratio = 0.01
[section.pitch]
frequency = "55.7 rad/s"
static_moment = 0.434
radius_of_gyration_sq = 0.7321
[section.plunge]
frequency_ratio = 0.6
[section.flap]
hinge = 0.5
static_moment = 0.01996
radius_of_gyration_sq = 0.0196
frequency_ratio = 2.2
[aerodynamics]
kind = "theodorsen"
[approximation]
kind = "roger"
lags = [0.1, 0.3, 0.7, 1.2]
max_reduced_frequency = 1.5
"""
BAND = math.radians(1.0)


@pytest.fixture(scope="module")
def section():
    case = load_case_text(SECTION)
    system = aeroelastic_system(case)
    ol = open_loop(case, system)
    model = system.model(ol.locus_mach)
    n = model.dof
    direction = model.input_matrix(np.eye(n)[:, [2]])[:, 0]
    k = float(model.section.stiffness_matrix()[2, 2])

    def springs(band: float = BAND) -> tuple[Spring, ...]:
        return (Spring("flap", 2, direction, k, freeplay=band),)

    assert ol.flutter is not None
    return model, springs, ol.flutter.speed


def _oscillator(omega: float, band: float, damping: float = 0.0) -> Plant:
    a = np.array([[0.0, 1.0], [-(omega**2), -2.0 * damping * omega]])
    spring = Spring("pitch", 0, np.array([0.0, 1.0]), omega**2, freeplay=band)
    return Plant(
        a=a,
        b_u=np.zeros((2, 0)),
        b_w=np.zeros((2, 0)),
        c=np.zeros((0, 2)),
        state_names=("pitch", "pitch_rate"),
        input_names=(),
        dof=1,
        springs=(spring,),
    )


def test_dead_band_oscillator_period_is_the_closed_form():
    # q'' + ω² f(q) = 0 with a band of half-width δ: outside it s = A sin ωt for half a
    # period each side (π/ω), inside it the rate ωA is constant across 2δ, so
    # T = 2π/ω + 4δ/(ωA). The flow is exact between events and each event is solved to
    # round-off, so 1e-12 relative holds over ten periods (the step, not the period, sets
    # where the events fall).
    omega, band, swing = 1.3, 0.4, 0.25  # A: the excursion beyond the band's edge
    flow = nl.SpringFlow(_oscillator(omega, band), 0.05)
    x0 = np.array([0.0, omega * swing])  # at the centre, moving up at rate ωA
    period = 2 * math.pi / omega + 4 * (band / 2) / (omega * swing)
    traj = flow.run(x0, 10 * period + 1.0, nl.Section(0, 1, 0.0))
    periods = np.diff(traj.return_times)
    assert periods.size >= 9
    assert np.allclose(periods, period, rtol=1e-12, atol=0.0)
    # The peak excursion is δ + A (sampled: within 1 − cos(ωΔt̄/2) of A).
    assert np.max(traj.states[:, 0]) == pytest.approx(band / 2 + swing, rel=2e-3)


def test_shooting_on_the_oscillator_finds_the_centre_multiplier_one():
    # Undamped: every amplitude is a periodic orbit, so the one nontrivial multiplier is 1
    # (the family's neutral direction) to the forward difference's accuracy, ~1e-6.
    omega, band = 1.3, 0.4
    flow = nl.SpringFlow(_oscillator(omega, band), 0.05)
    orbit = nl.shoot(flow, np.array([0.0, 0.3]), nl.Section(0, 1, 0.0))
    assert orbit.iterations == 0  # every point of Σ is already on a periodic orbit
    assert abs(orbit.multipliers[0]) == pytest.approx(1.0, abs=1e-5)
    assert orbit.period == pytest.approx(2 * math.pi / omega + 2 * band / 0.3, rel=1e-12)


def test_freeplay_response_scales_with_the_band(section):
    # With freeplay alone (no offset) the equations are homogeneous of degree one in the
    # state and the band: x(t; λx₀, λδ) = λ x(t; x₀, δ). Every event of the scaled run falls
    # where the unscaled one's does, so the settled amplitudes scale to round-off (1e-9
    # leaves room for the events' Newton iterations stopping at different last digits).
    model, springs, vf = section
    speed = 0.9 * vf
    outcomes = []
    for scale in (1.0, 3.0):
        flow = nl.SpringFlow(plant_at(model, springs(scale * BAND), speed), 0.05)
        x0 = np.zeros(model.n_states)
        x0[2] = scale * math.radians(4.0)
        outcomes.append(nl.settle(flow, x0, 1, max_duration=1200.0, chunk=200.0))
    one, three = outcomes
    assert one.kind == three.kind == "period-1"
    assert np.allclose(three.peak, 3.0 * one.peak, rtol=1e-9, atol=0.0)
    assert three.frequency_ratio == pytest.approx(one.frequency_ratio, rel=1e-9)


def test_shooting_agrees_with_the_settled_run_and_multipliers_with_a_perturbed_one(section):
    model, springs, vf = section
    flow = nl.SpringFlow(plant_at(model, springs(), 0.9 * vf), 0.05)
    x0 = np.zeros(model.n_states)
    x0[2] = math.radians(4.0)
    settled = nl.settle(flow, x0, 1, max_duration=1200.0, chunk=200.0)
    assert settled.kind == "period-1" and settled.seed is not None
    where = settled.section
    orbit = nl.shoot(flow, settled.seed, where)
    # The settled run's returns repeat to 1e-6 of the scale (its rule), so the orbit's
    # frequency and amplitude agree with it to about that (the amplitude also carries the
    # sampled peak's 1.2e-3, the same in both, since both are sampled on one grid).
    assert orbit.frequency_ratio == pytest.approx(settled.frequency_ratio, rel=1e-5)
    assert np.allclose(orbit.peak, settled.peak, rtol=2e-3)
    # The orbit closes: one return from it comes back to it to the shooting's tolerance.
    back, period = flow.return_map(orbit.state, where)
    scale = np.max(np.abs(orbit.state[: 2 * model.dof]))
    assert np.max(np.abs(back - orbit.state)) <= 1e-8 * scale
    assert period == pytest.approx(orbit.period, rel=1e-10)
    assert orbit.stable and 0.0 < abs(orbit.multipliers[0]) < 1.0
    # Independent check of the leading multiplier: a small perturbation along its
    # eigenvector shrinks by |μ| per return (the others decay faster: |μ₂| ≈ 0.35 here).
    mu = orbit.multipliers[0]
    free = [i for i in range(model.n_states) if i != 1]
    jac = nl._jacobian(flow, orbit.state, np.zeros(len(free)), free, where, 1, 1e3, scale)
    values, vectors = np.linalg.eig(jac)
    v = np.real(vectors[:, np.argmax(np.abs(values))])
    x = orbit.state.copy()
    x[free] += 1e-4 * scale * v / np.max(np.abs(v))
    deviations = []
    for _ in range(6):
        x, _ = flow.return_map(x, where)
        deviations.append(np.max(np.abs(x - orbit.state)))
    ratios = np.array(deviations[1:]) / np.array(deviations[:-1])
    # Real μ here; the ratio converges to |μ| as the faster directions die out: 1 % after
    # five returns (|μ₂/μ₁|⁵ ≈ 0.03 of the start's share, plus the O(1e-4) nonlinearity).
    assert np.isreal(mu)
    assert ratios[-1] == pytest.approx(abs(mu), rel=1e-2)


def test_sweep_and_continuation_find_a_stable_lco_below_the_onset_from_the_start(section):
    model, springs, vf = section
    settings = LcoSettings.model_validate(
        {
            "speed_ratios": [0.8, 0.9],
            "initial": {"flap": math.radians(4.0)},
            "duration": 1200.0,
            "continuation_step": 0.02,
        }
    )
    out = lco_analysis(settings, model, springs(), vf)
    kinds = {(p.branch, round(p.speed_ratio, 6)): p.kind for p in out.sweep}
    assert kinds[("up", 0.9)] == "period-1"
    assert kinds[("up", 0.8)] == "none"  # decays from 4°: below the branch's fold
    assert out.onset_ratio == pytest.approx(0.9)
    # The continuation follows the stable branch below 0.9 V_F until it folds (near
    # 0.836 V_F for this section; the fold is where the leading multiplier reaches 1).
    assert out.branch and all(p.branch == "continuation" for p in out.branch)
    assert out.stable_onset_ratio is not None
    assert 0.8 < out.stable_onset_ratio < 0.9
    assert all(p.stable for p in out.branch)
    amplitudes = [p.amplitude[2] for p in out.branch]
    assert amplitudes == sorted(amplitudes, reverse=True)  # amplitude falls with speed
    document = out.to_json()
    assert set(document["lco"][0]) >= {
        "speed_ratio",
        "amplitude",
        "frequency_ratio",
        "kind",
        "branch",
    }
    assert set(document["lco"][0]["amplitude"]) == {"plunge", "pitch", "flap"}


def test_speed_ratio_ranges():
    assert speed_ratio_list("0.1:1.2:12") == pytest.approx(np.linspace(0.1, 1.2, 12))
    assert speed_ratio_list([0.5, 0.7]) == [0.5, 0.7]
    with pytest.raises(ValueError, match="start:stop:count"):
        speed_ratio_list("0.1:1.2")


def test_bad_lco_table_is_located(tmp_path, capsys):
    path = tmp_path / "bad.toml"
    path.write_text(SECTION + '[lco]\nspeed_ratios = "0.1:x:4"\n', encoding="utf-8")
    code, _, err = run_cli(["check", str(path)], capsys)
    assert code == 2
    assert "bad.toml:" in err and "[lco] speed_ratios" in err and "start:stop:count" in err
    path.write_text(SECTION + "[lco]\nspeed_ratios = [0.5]\ninitial = { flap = 0 }\n")
    code, _, err = run_cli(["check", str(path)], capsys)
    assert code == 2 and "the start is the equilibrium" in err


def test_lco_command_needs_an_lco_table(tmp_path, capsys):
    path = tmp_path / "plain.toml"
    path.write_text(SECTION, encoding="utf-8")
    code, _, err = run_cli(["lco", str(path), "-o", str(tmp_path / "out")], capsys)
    assert code == 4
    assert "no [lco] table" in err and "Traceback" not in err
    assert not (tmp_path / "out").exists()


def test_a_case_with_lco_runs_it_and_reports_it(tmp_path):
    """The case keys end to end: [section.flap] freeplay and [lco] → aeroscale.run → the
    results keys, the report's bifurcation diagram and the recording's entities."""
    import json

    from aeroscale.engine import run
    from aeroscale.report.lco_figures import lco_diagram

    text = (
        SECTION.replace("frequency_ratio = 2.2\n", 'frequency_ratio = 2.2\nfreeplay = "1 deg"\n')
        + '[lco]\nspeed_ratios = [0.9]\ninitial = { flap = "4 deg" }\nduration = 600.0\n'
    )
    text += "shooting = false\n"
    results = run(load_case_text(text))
    document = results.to_json()
    json.dumps(document, allow_nan=False)
    ol = document["open_loop"]
    assert [row["branch"] for row in ol["lco"]] == ["up"]
    assert ol["lco"][0]["kind"] == "period-1"
    assert ol["lco_onset_ratio"] == pytest.approx(0.9)
    assert ol["lco_band"] == pytest.approx(BAND)
    # The same LCO as the hand-built spring's (test_shooting_...): flap peak 0.757°.
    assert math.degrees(ol["lco"][0]["amplitude"]["flap"]) == pytest.approx(0.757, rel=2e-3)
    figure = lco_diagram(results)
    assert figure is not None and figure.name == "lco-bifurcation"
    panels = figure.plot.panels  # the figure as data (aeroscale/report/plot.py)
    assert [panel.x.label for panel in panels] == ["V / V_F"] * 3
    assert panels[2].y.label == "peak flap / band width"
    assert "<svg" in figure.svg()
    pytest.importorskip("rerun")
    from aeroscale_rerun.recorder import RerunRecorder

    path = tmp_path / "lco.rrd"
    RerunRecorder().record(results, path)
    reader = pytest.importorskip("rerun.chunk").RrdReader(path)
    entities = {chunk.entity_path.lstrip("/") for chunk in reader.stream().to_chunks()}
    assert {"lco/flap/up", "lco/flap/start", "lco/pitch/up"} <= entities


def test_poincare_points_go_to_the_arrays_file(tmp_path):
    """arrays.parquet's ``lco`` family holds each settled speed's Poincaré points (one per
    period-1 return), read back through the checked reader."""
    pytest.importorskip("pyarrow")
    from aeroscale import arrays
    from aeroscale.engine import run

    text = (
        SECTION.replace("frequency_ratio = 2.2\n", 'frequency_ratio = 2.2\nfreeplay = "1 deg"\n')
        + '[lco]\nspeed_ratios = [0.9]\ninitial = { flap = "4 deg" }\nduration = 600.0\n'
    )
    text += "shooting = false\n"
    results = run(load_case_text(text))
    path = tmp_path / arrays.FILE
    arrays.write_arrays(path, results)
    stored = arrays.read_arrays(path)
    assert stored.meta["schema"] == arrays.SCHEMA
    # One speed, swept up only (the top speed is not repeated down), and once from the start.
    up = stored.groups[("lco", "up", 0, "poincare")]
    start = stored.groups[("lco", "start", 1, "poincare")]
    values = stored.columns["value"][up]
    # Period-1: the settled returns repeat to the rule's 1e-6 of the motion's scale (its largest
    # displacement or rate, a few times q_s' here: hence the factor 10).
    assert values.size >= 2 and np.ptp(values) <= 1e-6 * np.max(np.abs(values)) * 10
    assert np.allclose(stored.columns["value"][start], values[0], rtol=1e-5)
    speed = results.lco["lco"][0]["speed"]
    assert np.all(stored.columns["speed"][up] == speed)


def test_the_pool_gives_the_serial_answer(section):
    """The tasks on two worker processes (study/executors.pool_map) reproduce the serial
    run exactly: the same numerics on the same data, only elsewhere."""
    from aeroscale.study.executors import pool_map

    model, springs, vf = section
    settings = LcoSettings.model_validate(
        {
            "speed_ratios": [0.85, 0.9],
            "initial": {"flap": math.radians(4.0)},
            "duration": 600.0,
            "shooting": False,
        }
    )
    serial = lco_analysis(settings, model, springs(), vf).to_json()
    pooled = lco_analysis(settings, model, springs(), vf, map_tasks=pool_map(2)).to_json()
    assert pooled == serial


def test_the_flow_agrees_with_the_time_loop(section):
    """Two independent exact integrations of one freeplay plant: this module's flow (events
    on the series of e^{Mτ}, sampled every Δt̄) and the time loop's (aeroscale/model/
    springloop.py, through timeloop.simulate with a zero gain on the flap's hinge-moment
    input). Both locate every band crossing to round-off between the same samples, so their
    states agree to round-off grown over the run: 1e-9 of the motion over 200 t̄ (a few
    thousand events; measured 3.4e-14)."""
    from aeroscale.contracts import StaticGain
    from aeroscale.model.timeloop import simulate

    model, springs, vf = section
    plant = plant_at(model, springs(), 0.9 * vf)
    g = springs()[0].direction
    n = model.n_states
    actuated = Plant(
        a=plant.a,
        b_u=g[:, None],
        b_w=np.zeros((n, 0)),
        c=np.zeros((0, n)),
        state_names=plant.state_names,
        input_names=("flap.hinge_moment",),
        surfaces=(2,),
        dof=plant.dof,
        speed=plant.speed,
        springs=plant.springs,
    )
    x0 = np.zeros(n)
    x0[2] = math.radians(4.0)
    h = 0.05
    ours = nl.SpringFlow(plant, h).run(x0, 200.0)
    theirs = simulate(actuated, StaticGain(np.zeros((1, n))), x0, time_step=h, duration=200.0)
    assert len(ours.states) == len(theirs.states)
    assert np.max(np.abs(ours.states[:, 2])) > BAND  # it crossed the band edges
    scale = np.max(np.abs(ours.states[:, : 2 * model.dof]))
    assert np.max(np.abs(ours.states - theirs.states)) <= 1e-9 * scale
