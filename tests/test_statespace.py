"""``[controller] kind = "statespace"``: a controller designed with python-control, by file;
and the Plant's python-control interchange (names, round trip, errors)."""

from __future__ import annotations

import math
import os
from pathlib import Path

import control as ct
import numpy as np
import pytest

from aeroscale.analysis import interchange as ic
from aeroscale.analysis.plant import design_gain
from aeroscale.case.load import load_case
from aeroscale.contracts import DiscretePlant, Plant, plant_name, signal_name
from aeroscale.engine import run
from aeroscale.errors import CaseError
from aeroscale.model.discrete import discretize
from tests._golden import differences

ROOT = Path(__file__).resolve().parent.parent
LQR_CASE = ROOT / "cases" / "presente2001" / "full_scale_case_i.toml"


def _case_text(file: str = "k.npz") -> str:
    return (
        f'schema = 1\nextends = "{LQR_CASE.as_posix()}"\n[case]\nname = "statespace-lqr"\n'
        f'[controller]\nkind = "statespace"\nfile = "{file}"\n'
        '[[simulation]]\nname = "case-I"\ndisturbance = { kind = "pitch-rate", value = '
        '"10 deg/s" }\nspeed_ratios = [1.0]\nduration = 200.0\nobserver = false\n'
    )


@pytest.fixture(scope="module")
def lqr(shipped):
    """(case, results document) of the shipped lqr case (run once a session: conftest)."""
    return shipped.document(LQR_CASE)


@pytest.fixture(scope="module")
def gain(lqr):
    """The LQR gain at V̄_F, as python-control holds it: a static system x → u."""
    case, _ = lqr
    plant = ic.plant(case, speed_ratio=1.0)
    k = design_gain(
        ic._setting(case).model, plant.speed, case.provider("actuator"),
        case.provider("controller"), case.scales,
    )  # fmt: skip
    return ct.ss(
        [], [], [], k,
        inputs=[signal_name(n) for n in plant.state_names], outputs=["flap:hinge_moment"],
    )  # fmt: skip


def test_a_statespace_holding_the_lqr_gain_reproduces_the_lqr_case(tmp_path, lqr, gain):
    """D = K, no states: at V̄_F (where the shipped case designs its gain) the closed loop,
    its margins and the case-I simulation are the lqr case's to 1e-9."""
    ic.save_controller(gain, tmp_path / "k.npz")
    (tmp_path / "case.toml").write_text(_case_text())
    document = run(load_case(tmp_path / "case.toml")).to_json()
    _, expected = lqr
    row, reference = document["closed_loop"][0], expected["closed_loop"][0]
    assert row["speed_ratio"] == reference["speed_ratio"] == 1.0
    for key in ("speed", "max_real_part"):
        assert row[key] == pytest.approx(reference[key], rel=1e-9, abs=1e-12)
    for ours, theirs in zip(row["margins"], reference["margins"], strict=True):
        for key, value in theirs.items():
            if isinstance(value, float):
                assert ours[key] == pytest.approx(value, rel=1e-9), key
    (simulation,) = document["simulations"]
    reference_sim = expected["simulations"][0]
    assert reference_sim["speed_ratio"] == 1.0
    numbers = {
        k: v for k, v in reference_sim.items() if isinstance(v, float) and k != "speed_ratio"
    }
    assert numbers, "nothing compared"
    for key, value in numbers.items():
        assert simulation[key] == pytest.approx(value, rel=1e-9, abs=1e-12), key
    assert differences(reference_sim["actuators"], simulation["actuators"]) == []


def test_names_connect_in_any_order(tmp_path, lqr, gain):
    """The file's inputs in reverse order: the same law (the columns are placed by name)."""
    order = list(reversed(range(gain.ninputs)))
    reordered = ct.ss(
        [], [], [], np.asarray(gain.D)[:, order],
        inputs=[gain.input_labels[i] for i in order], outputs=gain.output_labels,
    )  # fmt: skip
    ic.save_controller(reordered, tmp_path / "k.npz")
    (tmp_path / "case.toml").write_text(_case_text())
    case = load_case(tmp_path / "case.toml")
    controller = case.provider("controller")
    law = controller.design(ic.plant(case, speed_ratio=1.0))
    assert np.array_equal(law.gain, np.asarray(gain.D))


def test_mismatched_names_are_a_case_error_listing_both_sides(tmp_path, gain):
    wrong = ct.ss([], [], [], np.asarray(gain.D), inputs=["heave", *gain.input_labels[1:]],
                  outputs=["pzt:moment"])  # fmt: skip
    ic.save_controller(wrong, tmp_path / "k.npz")
    (tmp_path / "case.toml").write_text(_case_text())
    with pytest.raises(CaseError) as caught:
        load_case(tmp_path / "case.toml")
    assert caught.value.exit_code == 2
    (problem,) = caught.value.problems
    text = problem.message
    assert "heave" in text and "pzt.moment" in text  # the file's side
    assert "plunge" in text and "flap.hinge_moment" in text  # the plant's side
    assert problem.key == "file"


def test_a_missing_or_damaged_file_names_the_file(tmp_path):
    (tmp_path / "case.toml").write_text(_case_text("nothere.npz"))
    with pytest.raises(CaseError, match=r"nothere\.npz: not found"):
        load_case(tmp_path / "case.toml")
    (tmp_path / "bad.npz").write_bytes(b"not a zip file")
    (tmp_path / "case.toml").write_text(_case_text("bad.npz"))
    with pytest.raises(CaseError, match=r"bad\.npz: not a readable"):
        load_case(tmp_path / "case.toml")
    np.savez(tmp_path / "short.npz", A=np.zeros((0, 0)), D=np.zeros((1, 18)))
    (tmp_path / "case.toml").write_text(_case_text("short.npz"))
    with pytest.raises(CaseError, match="no array 'B', 'C', 'dt', 'inputs', 'outputs'"):
        load_case(tmp_path / "case.toml")


# ---------------------------------------------------------------------------------------------
# Controllers with states of their own
# ---------------------------------------------------------------------------------------------

OBSERVER_CASE = ROOT / "cases" / "presente2001" / "full_scale_control.toml"


@pytest.fixture(scope="module")
def lqg(shipped):
    """aeroscale's lqr + kalman at V̄_F (where both are designed: no design speeds), as the
    continuous LQG compensator x̂' = (A − B K − L C) x̂ + L y, v = K x̂ (u = −v) that
    aeroscale's observer loop is (aeroscale.model.margins: the continuous observer the linear
    analyses take), with its inputs named after the measured states."""
    case, document = shipped.document(OBSERVER_CASE)  # run once a session (conftest)
    setting = ic._setting(case)
    plant = ic.plant(case, speed_ratio=1.0)
    parts = ic.loop_parts(
        setting.model, plant.speed, setting.inputs, setting.controller, setting.observer,
        case.scales,
    )  # fmt: skip
    model, l_gain = parts.observer
    assert np.array_equal(model.a, plant.a)  # the observer designed at V̄_F too
    k = parts.gain
    compensator = ct.ss(
        plant.a - plant.b_u @ k - l_gain @ plant.c, l_gain, k, np.zeros((1, plant.n_outputs)),
        inputs=[signal_name(n) for n in plant.output_names], outputs=["flap:hinge_moment"],
    )  # fmt: skip
    return case, document, plant, k, l_gain, compensator


def _dynamic_case(tmp_path: Path, system, *, extra: str = "", value: str = "10 deg/s") -> Path:
    ic.save_controller(system, tmp_path / "k.npz")
    text = _case_text().replace('value = "10 deg/s"', f'value = "{value}"') + extra
    (tmp_path / "case.toml").write_text(text)
    return tmp_path / "case.toml"


def test_an_lqg_compensator_reproduces_the_lqr_kalman_loop(tmp_path, lqg):
    """The LQG compensator saved from python-control and run as ``statespace`` (no observer
    in the case: the compensator is one): its closed loop on {x, x̂} has the eigenvalues of
    A − B K and of A − L C (the separation principle, exact here since the observer's model
    is the plant), and its full-state margins are aeroscale's observer-loop margins (the same
    loop, L = K(s) C (sI − A)⁻¹ B), to 1e-9 (round-off of 36×36 eigenproblems whose
    eigenvalues are O(1–10), condition-limited near 1e-12 relative)."""
    _, reference, plant, k, l_gain, compensator = lqg
    document = run(load_case(_dynamic_case(tmp_path, compensator))).to_json()
    row, expected = document["closed_loop"][0], reference["closed_loop"][0]
    separated = np.concatenate(
        [np.linalg.eigvals(plant.a - plant.b_u @ k), np.linalg.eigvals(plant.a - l_gain @ plant.c)]
    )
    assert row["max_real_part"] == pytest.approx(float(np.max(separated.real)), rel=1e-9)
    # aeroscale's own row is A − B K's alone (its observer's poles are reported apart); the
    # compensator's row covers its states too: here the V1 = 0 observer's slow lag poles
    regulator = np.max(np.linalg.eigvals(plant.a - plant.b_u @ k).real)
    assert regulator == pytest.approx(expected["max_real_part"], rel=1e-9)
    observer_poles = np.linalg.eigvals(plant.a - l_gain @ plant.c)
    assert row["max_real_part"] == pytest.approx(
        max(expected["max_real_part"], float(np.max(observer_poles.real))), rel=1e-9
    )
    # the closed-loop system's poles, through control.interconnect, are the same union
    closed = ic.closed_loop_system(load_case(tmp_path / "case.toml"), speed_ratio=1.0)
    poles = np.sort_complex(np.asarray(closed.poles()))
    assert poles.size == separated.size == 2 * plant.n_states
    assert np.allclose(poles, np.sort_complex(separated), rtol=1e-9, atol=1e-9)
    (ours,) = row["margins"]
    theirs = next(m for m in expected["margins"] if m["law"] == "observer")
    compared = 0
    for key, value in theirs.items():
        if isinstance(value, float) and math.isfinite(value):
            assert ours[key] == pytest.approx(value, rel=1e-9), key
            compared += 1
    assert compared >= 4


def test_a_lag_on_the_lqr_command_has_its_pole_in_the_closed_loop(tmp_path, lqr, gain):
    """v = K x + C_k x_k with x_k' = −a x_k (B_k = 0): the loop on {x, x_k} is block
    triangular, so its eigenvalues are exactly those of A − B K and −a (here a = 0.5, 2).
    The locus carries the extra states at every speed, and the fixed-gain closed-loop flutter
    speed is the lqr case's (the added poles are stable and independent of V̄)."""
    lags = np.diag([-0.5, -2.0])
    system = ct.ss(
        lags, np.zeros((2, gain.ninputs)), [[0.3, -0.1]], np.asarray(gain.D),
        inputs=gain.input_labels, outputs=gain.output_labels,
    )  # fmt: skip
    path = _dynamic_case(tmp_path, system)
    case = load_case(path)
    document = run(case).to_json()
    _, reference = lqr
    plant = ic.plant(case, speed_ratio=1.0)
    expected = np.concatenate(
        [np.linalg.eigvals(plant.a - plant.b_u @ np.asarray(gain.D)), [-0.5, -2.0]]
    )
    loop = ic.loop(case, speed_ratio=1.0)
    assert loop.nstates == plant.n_states + 2
    closed = np.sort_complex(np.asarray(ct.feedback(loop).poles()))
    assert np.allclose(closed, np.sort_complex(expected), rtol=1e-9, atol=1e-9)
    row = document["closed_loop"][0]
    assert row["max_real_part"] == pytest.approx(reference["closed_loop"][0]["max_real_part"],
                                                 rel=1e-9)  # fmt: skip
    flutter, expected_flutter = document["closed_loop_flutter"], reference["closed_loop_flutter"]
    for name in ("fixed_gain", "fixed_gain_lower"):
        if expected_flutter[name] is None:
            assert flutter[name] is None
        else:  # bisected to 1e-10 relative in V̄
            assert flutter[name]["speed"] == pytest.approx(expected_flutter[name]["speed"],
                                                           rel=1e-8)  # fmt: skip


def _lqr_gain(case, plant):
    setting = ic._setting(case)
    return design_gain(setting.model, plant.speed, setting.inputs, setting.controller,
                       case.scales)  # fmt: skip


def _sampled_closed_loop(plant, compensator, dt: float, x0, steps: int):
    """The same loop built independently with python-control: plant and controller sampled
    with control.sample_system (ZOH), joined by control.feedback (u = −v), marched by
    control.initial_response from {x0, 0}."""
    p = ct.ss(plant.a, plant.b_u, np.eye(plant.n_states), 0.0)
    kc = ct.ss(compensator.A, compensator.B @ plant.c, compensator.C,
               np.asarray(compensator.D) @ plant.c)  # fmt: skip
    closed = ct.feedback(ct.sample_system(p, dt, "zoh"), ct.sample_system(kc, dt, "zoh"))
    x_init = np.concatenate([x0, np.zeros(kc.nstates)])
    response = ct.initial_response(closed, T=np.arange(steps + 1) * dt, X0=x_init)
    return np.asarray(response.states)[: plant.n_states].T


# slow: two full runs and two 5000-step simulations (~8 s of CPU); a stateful law's time loop
# stays in the default suite through the lag and discrete-controller tests below, and the
# actuator limits through tests/test_cases.py's limits test of every control case.
@pytest.mark.slow
def test_a_stateful_law_simulates_as_the_sampled_linear_loop_and_saturates(tmp_path, lqg):
    """Unsaturated (a 0.1 deg/s pitch-rate kick; the command stays well inside H̄_max): the
    time loop's states are python-control's sampled closed loop to 1e-9 of their peak — both
    are exact ZOH samplings of the same loop (scipy expm), the difference is the round-off of
    5000 steps of a stable recursion. A lagged LQR law at the paper's 10 deg/s saturates:
    the applied moment stays within H̄_max and the flap within its stops."""
    case, _, plant, _, _, compensator = lqg
    dt = 0.04
    extra_step = f"time_step = {dt}\n"
    text_path = _dynamic_case(tmp_path, compensator, value="0.1 deg/s")
    text = text_path.read_text().replace("observer = false\n", f"observer = false\n{extra_step}")
    text_path.write_text(text)
    (simulation,) = run(load_case(text_path)).simulations
    response = simulation.response
    limit = plant.limits[0]
    assert np.max(np.abs(response.commanded)) < 0.5 * limit.hinge_moment
    assert not np.any(response.saturation)
    reference = _sampled_closed_loop(plant, compensator, dt, response.states[0],
                                     response.time.size - 1)  # fmt: skip
    peak = np.max(np.abs(reference))
    assert np.max(np.abs(response.states - reference)) <= 1e-9 * peak

    # A first-order lag on the LQR command, v' = a (K x − v) with a = 10, commands nearly the
    # LQR's, whose peak at the paper's 10 deg/s is about 0.07 H̄_max: with the hinge-moment
    # limit cut to 20 lbf·in/in (1/36 of the paper's) it saturates.
    a = 10.0
    k = np.atleast_2d(_lqr_gain(case, plant))
    lagged = ct.ss(
        [[-a]], a * k, [[1.0]], np.zeros_like(k),
        inputs=[signal_name(n) for n in plant.state_names], outputs=["flap:hinge_moment"],
    )  # fmt: skip
    tight = '[actuator]\nmax_hinge_moment = "20 lbf*in/in"\n'
    saturating = load_case(_dynamic_case(tmp_path, lagged, extra=tight))
    limit = ic.plant(saturating, speed_ratio=1.0).limits[0]
    (saturated,) = run(saturating).simulations
    r = saturated.response
    assert np.any(r.saturation), "the 10 deg/s kick was meant to saturate"
    assert np.all(np.abs(r.actuator_moment) <= limit.hinge_moment * (1 + 1e-12))
    flap = plant.surfaces[0]
    assert np.all(np.abs(r.states[:, flap]) <= limit.deflection * (1 + 1e-9))


def test_a_discrete_controller_runs_at_its_own_dt_and_analyses_as_its_zoh_equivalent(tmp_path, lqg):
    """The LQG compensator sampled by python-control (ZOH, dt = 0.05): the linear analyses
    take its continuous equivalent, log of the ZOH block over dt, which is the continuous
    compensator again (its slowest closed-loop pole, −3e-5, to 1e-9 absolute: logm's round-off
    on the 24-square block, whose norm is O(1)); the time loop runs at
    the controller's dt when the simulation sets none."""
    _, _, plant, k, l_gain, compensator = lqg
    dt = 0.05
    discrete = ct.sample_system(compensator, dt, "zoh")
    path = _dynamic_case(tmp_path, discrete)
    results = run(load_case(path))
    row = results.to_json()["closed_loop"][0]
    continuous = np.concatenate(
        [np.linalg.eigvals(plant.a - plant.b_u @ k), np.linalg.eigvals(plant.a - l_gain @ plant.c)]
    )
    assert row["max_real_part"] == pytest.approx(float(np.max(continuous.real)), rel=1e-6,
                                                 abs=1e-9)  # fmt: skip
    (simulation,) = results.simulations
    assert simulation.response.time_step == dt


def test_a_discrete_controller_at_another_time_step_is_a_case_error(tmp_path, lqg, capsys):
    *_, compensator = lqg
    discrete = ct.sample_system(compensator, 0.05, "zoh")
    path = _dynamic_case(tmp_path, discrete)
    path.write_text(path.read_text().replace("observer = false\n", "observer = false\n"
                                             "time_step = 0.04\n"))  # fmt: skip
    from aeroscale.cli import main

    with pytest.raises(SystemExit) as exited:
        main(["run", str(path), "-o", str(tmp_path / "out"), "--no-record"])
    err = capsys.readouterr().err
    assert exited.value.code == 2
    assert "k.npz" in err and "time_step" in err and "0.04" in err and "0.05" in err


def test_bad_dynamic_files_name_the_file_and_the_array(tmp_path, gain):
    """Wrong shapes and a negative dt: exit 2, the message names the file and the array."""
    n = gain.ninputs
    np.savez(
        tmp_path / "k.npz", A=-np.eye(2), B=np.ones((3, n)), C=np.ones((1, 2)),
        D=np.asarray(gain.D), dt=0.0, inputs=np.array(gain.input_labels),
        outputs=np.array(["flap.hinge_moment"]),
    )  # fmt: skip
    (tmp_path / "case.toml").write_text(_case_text())
    with pytest.raises(CaseError, match=r"k\.npz array 'B': B has shape \(3, 18\), expected "
                       r"\(2, 18\)") as caught:  # fmt: skip
        load_case(tmp_path / "case.toml")
    assert caught.value.exit_code == 2 and caught.value.problems[0].key == "file"
    np.savez(
        tmp_path / "k.npz", A=-np.eye(2), B=np.ones((2, n)), C=np.ones((1, 2)),
        D=np.asarray(gain.D), dt=-1.0, inputs=np.array(gain.input_labels),
        outputs=np.array(["flap.hinge_moment"]),
    )  # fmt: skip
    with pytest.raises(CaseError, match=r"k\.npz array 'dt': dt = -1"):
        load_case(tmp_path / "case.toml")
    deadbeat = ct.ss(np.zeros((1, 1)), np.ones((1, n)), [[1.0]], np.asarray(gain.D), 0.1,
                     inputs=gain.input_labels, outputs=gain.output_labels)  # fmt: skip
    ic.save_controller(deadbeat, tmp_path / "k.npz")
    with pytest.raises(CaseError, match=r"k\.npz array 'A': .*no continuous"):
        run(load_case(tmp_path / "case.toml"))


# ---------------------------------------------------------------------------------------------
# The controller file's path
# ---------------------------------------------------------------------------------------------


def _inherited(tmp_path: Path, gain) -> Path:
    """base/base.toml sets file = "k.npz" beside it; derived/case.toml extends it."""
    (tmp_path / "base").mkdir()
    (tmp_path / "derived").mkdir()
    ic.save_controller(gain, tmp_path / "base" / "k.npz")
    (tmp_path / "base" / "base.toml").write_text(_case_text())
    (tmp_path / "derived" / "case.toml").write_text(
        'schema = 1\nextends = "../base/base.toml"\n[case]\nname = "derived"\n'
    )
    return tmp_path / "derived" / "case.toml"


def test_an_inherited_file_resolves_against_the_base_that_sets_it(tmp_path, gain, monkeypatch):
    """The key's origin is base/base.toml: k.npz is looked for beside it (not beside the named
    derived file), whatever the working directory, and the case holds it absolute."""
    derived = _inherited(tmp_path, gain)
    monkeypatch.chdir(tmp_path / "derived")
    case = load_case(Path("case.toml"))
    expected = (tmp_path / "base" / "k.npz").resolve()
    assert Path(case.provider("controller").settings.file).resolve() == expected
    assert Path(case.settings["controller"]["file"]).resolve() == expected
    # a --set value resolves against the working directory
    from aeroscale.case.modifier import parse_modifier

    ic.save_controller(gain, tmp_path / "derived" / "other.npz")
    changed = load_case(derived, modifiers=[parse_modifier('controller.file="other.npz"')])
    written = Path(changed.provider("controller").settings.file)
    assert written.resolve() == (tmp_path / "derived" / "other.npz").resolve()
    with pytest.raises(CaseError, match=r"nothere\.npz: not found") as caught:
        load_case(derived, modifiers=[parse_modifier('controller.file="nothere.npz"')])
    assert f"derived{os.sep}nothere.npz: not found" in caught.value.problems[0].message


def test_resolved_and_scaled_cases_keep_working_when_moved(tmp_path, gain, monkeypatch):
    """case.resolved.toml holds the absolute path: it loads after being moved, from another
    working directory; a scaled model (which extends the full case) finds the base's file."""
    from aeroscale.cli import main

    derived = _inherited(tmp_path, gain)
    with pytest.raises(SystemExit) as exited:
        main(["run", str(derived), "-o", str(tmp_path / "out"), "--no-record"])
    assert exited.value.code == 0
    with pytest.raises(SystemExit) as exited:
        main(["scale", str(derived), "--length", "1:3", "--preset", "heavy-gas", "-o",
              str(tmp_path / "model.toml")])  # fmt: skip
    assert exited.value.code == 0
    (tmp_path / "elsewhere").mkdir()
    resolved = (tmp_path / "out" / "case.resolved.toml").rename(tmp_path / "elsewhere" / "r.toml")
    monkeypatch.chdir(tmp_path / "elsewhere")
    # the scaled model extends the full case (its extends is relative to where it was
    # written), so it stays put; it inherits the key, resolved against base/
    for path in (resolved, tmp_path / "model.toml"):
        case = load_case(path)
        written = Path(case.provider("controller").settings.file)
        assert written.resolve() == (tmp_path / "base" / "k.npz").resolve()
        assert Path(case.settings["controller"]["file"]).is_absolute()


# ---------------------------------------------------------------------------------------------
# Plant <-> python-control
# ---------------------------------------------------------------------------------------------


def test_signal_names_map_back_to_the_dotted_keys():
    assert signal_name("flap.hinge_moment") == "flap:hinge_moment"
    assert plant_name("flap:hinge_moment") == "flap.hinge_moment"
    for name in ("pitch_rate", "lag_1", "pzt-twist.moment", "a.b.c"):
        assert plant_name(signal_name(name)) == name
    with pytest.raises(ValueError, match="':'"):
        signal_name("flap:x")
    # python-control refuses the dotted name and accepts the mapped one
    with pytest.raises(ValueError, match=r"'\.' not allowed"):
        ct.ss([[0.0]], [[1.0]], [[1.0]], 0, inputs=["flap.hinge_moment"])
    ct.ss([[0.0]], [[1.0]], [[1.0]], 0, inputs=[signal_name("flap.hinge_moment")])


def test_plant_round_trips_through_python_control(lqr):
    case, _ = lqr
    plant = ic.plant(case, speed_ratio=1.025)
    system = plant.to_control()
    assert system.input_labels == ["flap:hinge_moment"]
    assert system.state_labels[:3] == ["plunge", "pitch", "flap"]
    assert system.output_labels == list(plant.state_names)  # no observer: every state
    back = Plant.from_control(system, speed=plant.speed)
    assert back.input_names == plant.input_names and back.state_names == plant.state_names
    assert back.dof == plant.dof == 3
    for name in ("a", "b_u", "c"):
        assert np.array_equal(getattr(back, name), getattr(plant, name))
    sampled = discretize(plant, 0.04).to_control()
    assert sampled.dt == 0.04 and sampled.input_labels == ["flap:hinge_moment"]
    assert isinstance(discretize(plant, 0.04), DiscretePlant)


def test_from_control_names_what_is_missing():
    unnamed = ct.ss([[-1.0, 0.0], [0.0, -2.0]], [[1.0], [1.0]], [[1.0, 0.0]], 0)
    with pytest.raises(ValueError, match=r"states x\[0\], x\[1\] have no names"):
        Plant.from_control(unnamed)
    named = ct.ss(
        [[-1.0]], [[1.0, 0.5]], [[1.0]], 0, states=["pitch"], inputs=["flap:m", "gust"],
        outputs=["pitch"],
    )  # fmt: skip
    plant = Plant.from_control(named, disturbances=("gust",))
    assert plant.input_names == ("flap.m",) and plant.disturbance_names == ("gust",)
    assert plant.b_w.shape == (1, 1)
    with pytest.raises(ValueError, match="wind"):
        Plant.from_control(named, disturbances=("wind",))
    assert not math.isnan(Plant.from_control(named, speed=1.5).speed)


def test_plant_speed_defaults_to_the_flutter_speed(lqr):
    case, document = lqr
    assert ic.plant(case).speed == pytest.approx(document["closed_loop"][0]["speed"], rel=1e-12)
    assert ic.plant(case, speed=2.0).speed == 2.0
    with pytest.raises(ValueError, match="not both"):
        ic.plant(case, speed=2.0, speed_ratio=1.0)
