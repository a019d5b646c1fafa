"""Closed-loop time simulation: settings, discretisation, saturation, metrics."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import scipy.linalg
from aeroscale_actuators.flap import FlapActuator, FlapSettings
from aeroscale_control.lqr import LqrController, LqrSettings
from pydantic import ValidationError

from aeroscale.analysis.simulate import run_simulation
from aeroscale.case.simulation import GustDisturbance, PitchRateDisturbance, SimulationSettings
from aeroscale.contracts import (
    ActuatorLimits,
    DiscretePlant,
    Plant,
    StaticGain,
    SteppedLaw,
    state_names,
)
from aeroscale.errors import AnalysisError
from aeroscale.model import timeloop
from aeroscale.model.discrete import DEFAULT_TIME_STEP, closed_loop_eigenvalues, van_loan, zoh
from aeroscale.model.gust import gust_input
from aeroscale.model.metrics import (
    average_positive_power,
    average_positive_step_power,
    response_window,
)
from aeroscale.model.statespace import AeroelasticModel
from aeroscale.model.timeloop import SAT_DEFLECTION, SAT_HINGE, SAT_RATE
from aeroscale.results import SimulationResult
from tests._control_plant import PAPER_SCALES, flutter_speed, paper_model
from tests._timeloop import loop as simulate
from tests._timeloop import plant_of

E_BETA = np.array([[0.0], [0.0], [1.0]])
CASE_I = {"kind": "pitch-rate", "value": "10 deg/s"}
CASE_II = {"kind": "pitch-step", "value": "0.9 deg"}


@pytest.fixture(scope="module")
def plant() -> tuple[AeroelasticModel, float]:
    model = paper_model()
    return model, flutter_speed(model)


@pytest.fixture(scope="module")
def flap() -> FlapActuator:
    return FlapActuator(
        FlapSettings(
            max_deflection="4 deg", max_rate="90 deg/s", max_hinge_moment="729.3 lbf*in/in"
        )
    )  # type: ignore[arg-type]


def _settings(disturbance: dict[str, object], **kw: object) -> SimulationSettings:
    return SimulationSettings(
        name="t",
        disturbance=disturbance,  # type: ignore[arg-type]
        speed_ratios=[1.0],
        duration=kw.pop("duration", 200.0),  # type: ignore[arg-type]
        **kw,
    )  # type: ignore[arg-type]


# -- settings -------------------------------------------------------------------------------


def test_settings_parse_the_contract_keys() -> None:
    s = SimulationSettings(
        name="case-I",
        disturbance=CASE_I,  # type: ignore[arg-type]
        speed_ratios=[1.0, 1.025, 1.05],
        duration=200.0,
    )
    assert isinstance(s.disturbance, PitchRateDisturbance)
    assert s.disturbance.value == pytest.approx(math.radians(10.0))
    assert s.time_step is None and s.observer is None
    s2 = _settings(CASE_II)
    assert s2.disturbance.value == pytest.approx(math.radians(0.9))  # type: ignore[union-attr]
    gust = _settings({"kind": "1-cos", "amplitude": "12.5 ft/s", "length": "100 ft"})
    assert isinstance(gust.disturbance, GustDisturbance)
    assert gust.disturbance.amplitude == pytest.approx(12.5 * 0.3048)
    assert gust.disturbance.length == pytest.approx(30.48)


def test_unknown_disturbance_kind_is_a_clear_error() -> None:
    with pytest.raises(ValidationError) as info:
        _settings({"kind": "pitch-ramp", "value": 1.0})
    text = str(info.value)
    assert 'unknown kind "pitch-ramp"' in text
    assert '"pitch-rate"' in text and '"1-cos"' in text
    assert "did you mean 'pitch-rate'?" in text


@pytest.mark.parametrize(
    "kwargs",
    [
        {"disturbance": {"kind": "1-cos", "amplitude": 1.0}},
        {
            "disturbance": {
                "kind": "1-cos",
                "amplitude": 1.0,
                "length": 10.0,
                "length_semichords": 5.0,
            }
        },
        {"disturbance": {"kind": "pitch-rate"}},
        {"disturbance": {"value": 1.0}},
        {"disturbance": CASE_I, "duration": 0.0},
        {"disturbance": CASE_I, "time_step": -0.01},
        {"disturbance": CASE_I, "speed_ratios": []},
        {"disturbance": CASE_I, "speed_ratios": [1.0, -1.0]},
        {"disturbance": CASE_I, "extra_key": 1},
    ],
)
def test_bad_simulation_settings(kwargs: dict[str, object]) -> None:
    values: dict[str, object] = {"name": "x", "speed_ratios": [1.0], "duration": 10.0}
    values.update(kwargs)
    with pytest.raises(ValidationError):
        SimulationSettings(**values)  # type: ignore[arg-type]


# -- discretisation ---------------------------------------------------------------------------


def test_zoh_is_exact_for_a_double_integrator() -> None:
    a = np.array([[0.0, 1.0], [0.0, 0.0]])
    b = np.array([[0.0], [1.0]])
    phi, gam = zoh(a, b, 0.3)
    assert np.allclose(phi, [[1.0, 0.3], [0.0, 1.0]], atol=1e-15)
    assert np.allclose(gam, [[0.045], [0.3]], atol=1e-15)


def test_van_loan_matches_filterpy() -> None:
    from filterpy.common import van_loan_discretization

    a = np.array([[0.0, 1.0], [-1.0, -0.1]])
    g = np.array([[0.0], [2.0]])
    phi, qd = van_loan(a, g @ g.T, 0.1)
    phi_ref, qd_ref = van_loan_discretization(a, g, 0.1)
    assert np.allclose(phi, phi_ref, rtol=1e-12, atol=1e-15)
    assert np.allclose(qd, qd_ref, rtol=1e-10, atol=1e-15)


def _hand_van_loan(a: np.ndarray, v1: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """The Van Loan formula this project used before delegating to filterpy."""
    n = a.shape[0]
    aug = np.zeros((2 * n, 2 * n))
    aug[:n, :n] = -a
    aug[:n, n:] = v1
    aug[n:, n:] = a.T
    e = scipy.linalg.expm(aug * dt)
    phi = e[n:, n:].T
    qd = phi @ e[:n, n:]
    return phi, 0.5 * (qd + qd.T)


@pytest.mark.parametrize("intensity", ["diagonal", "dense", "singular"])
def test_filterpy_van_loan_equals_the_hand_written_formula(
    plant: tuple[AeroelasticModel, float], intensity: str
) -> None:
    """filterpy's x' = F x + G u (unit white u, so V₁ = G Gᵀ) against the formula it replaced,
    on the 18-state plant at V̄_F: equal to round-off. Bounds: 1e-12 relative to ‖Q_d‖ — the
    square root G adds a few ulps to G Gᵀ, and one expm of a 36×36 matrix whose norm is
    ~Δt̄·ρ(A) < 1 loses no more than a few more."""
    model, vf = plant
    a = model.system_matrix(vf)
    rng = np.random.default_rng(3)
    if intensity == "diagonal":
        v1 = np.diag(rng.uniform(0.0, 2.0, 18))
    elif intensity == "dense":
        g = rng.normal(size=(18, 18))
        v1 = g @ g.T
    else:  # the Kalman default: noise on the velocities only, zero elsewhere
        v1 = np.diag(np.r_[np.zeros(3), np.ones(3), np.zeros(12)])
    phi, qd = van_loan(a, v1, 0.04)
    phi_ref, qd_ref = _hand_van_loan(a, v1, 0.04)
    assert np.max(np.abs(phi - phi_ref)) <= 1e-12 * np.max(np.abs(phi_ref))
    assert np.max(np.abs(qd - qd_ref)) <= 1e-12 * np.max(np.abs(qd_ref))
    assert np.array_equal(qd, qd.T)


def test_zoh_equals_scipy_and_python_control(plant: tuple[AeroelasticModel, float]) -> None:
    """The hand-written zero-order hold (one expm, kept for its cost: docs/performance.md)
    against ``scipy.signal.cont2discrete`` and ``control.c2d``: the same expm of the same
    augmented matrix, so equal to round-off (1e-13 of ‖Φ‖, ‖Γ‖)."""
    import control
    import scipy.signal

    model, vf = plant
    a, b = model.system_matrix(vf), model.input_matrix(E_BETA)
    phi, gam = zoh(a, b, 0.04)
    c, d = np.eye(18), np.zeros((18, 1))
    phi_s, gam_s, *_ = scipy.signal.cont2discrete((a, b, c, d), 0.04, method="zoh")
    sys_d = control.c2d(control.ss(a, b, c, d), 0.04, method="zoh")
    for phi_ref, gam_ref in ((phi_s, gam_s), (sys_d.A, sys_d.B)):
        assert np.max(np.abs(phi - phi_ref)) <= 1e-13 * np.max(np.abs(phi_ref))
        assert np.max(np.abs(gam - gam_ref)) <= 1e-13 * np.max(np.abs(gam_ref))


def test_unsaturated_loop_is_the_linear_sampled_closed_loop(
    plant: tuple[AeroelasticModel, float],
) -> None:
    model, vf = plant
    a, b = model.system_matrix(1.05 * vf), model.input_matrix(E_BETA)
    gain = LqrController().gain(a, b)
    x0 = np.zeros(18)
    x0[4] = 1e-3
    out = simulate(
        a, b, gain, x0, time_step=0.05, duration=5.0, flap_index=2, rate_index=5, limits=None
    )
    phi, gam = zoh(a, b, 0.05)
    closed = phi - gam @ gain
    expected = x0.copy()
    for k in range(len(out.time)):
        assert np.allclose(out.states[k], expected, rtol=1e-10, atol=1e-16)
        expected = closed @ expected
    assert not np.any(out.saturation)
    assert np.allclose(out.commanded[:, 0], -(out.states @ gain.T)[:, 0])


def test_closed_loop_eigenvalues_sorted() -> None:
    a = np.array([[0.0, 1.0], [2.0, 0.0]])
    b = np.array([[0.0], [1.0]])
    ev = closed_loop_eigenvalues(a, b, np.array([[4.0, 3.0]]))
    assert np.allclose(ev, [-1.0, -2.0])


# -- saturation -------------------------------------------------------------------------------


def _assert_within(states: np.ndarray, moment: np.ndarray, lim: ActuatorLimits) -> None:
    assert np.max(np.abs(states[:, 2])) <= lim.deflection
    assert np.max(np.abs(states[:, 5])) <= lim.rate
    assert np.max(np.abs(moment)) <= lim.hinge_moment


def test_limits_are_never_exceeded_in_a_saturated_response(
    plant: tuple[AeroelasticModel, float],
    flap: FlapActuator,
) -> None:
    model, vf = plant
    result = run_simulation(
        model,
        1.025 * vf,
        _settings(CASE_II),
        flap,
        LqrController(),
        None,
        PAPER_SCALES,
        speed_ratio=1.025,
    )
    (lim,) = flap.limits(PAPER_SCALES)
    _assert_within(result.response.states, result.hinge_moment, lim)
    sat = result.saturation
    assert result.saturated and result.time_saturated > 10.0
    assert np.any(sat & SAT_HINGE) and np.any(sat & SAT_RATE)
    # The limits are reached, not merely respected.
    assert np.max(np.abs(result.flap_rate)) == pytest.approx(lim.rate, rel=1e-9)
    assert np.max(np.abs(result.hinge_moment)) == pytest.approx(lim.hinge_moment, rel=1e-12)


@pytest.mark.parametrize("seed", range(4))
def test_tight_limits_never_exceeded_random_starts(
    plant: tuple[AeroelasticModel, float],
    seed: int,
) -> None:
    model, vf = plant
    rng = np.random.default_rng(seed)
    a, b = model.system_matrix(vf * rng.uniform(0.6, 1.1)), model.input_matrix(E_BETA)
    gain = LqrController(LqrSettings(cost_ratio=1.0)).gain(a, b)
    lim = ActuatorLimits(deflection=0.01, rate=0.004, hinge_moment=0.002)
    x0 = np.zeros(18)
    x0[:6] = rng.normal(scale=0.01, size=6)
    x0[2] = np.clip(x0[2], -0.009, 0.009)
    x0[5] = np.clip(x0[5], -0.0035, 0.0035)
    out = simulate(
        a,
        b,
        gain,
        x0,
        time_step=rng.uniform(0.01, 0.1),
        duration=60.0,
        flap_index=2,
        rate_index=5,
        limits=lim,
    )
    _assert_within(out.states, out.actuator_moment, lim)
    assert np.any(out.saturation & SAT_DEFLECTION) or np.any(out.saturation & SAT_RATE)


# -- metrics ----------------------------------------------------------------------------------


def test_average_power_of_prescribed_motion() -> None:
    """β' = cos t with H = cos t (P = cos² t ≥ 0) and H = sin t (P = ½ sin 2t)."""
    t = np.linspace(0.0, 2 * math.pi, 20001)
    assert average_positive_power(t, np.cos(t) ** 2, 0.0, 2 * math.pi) == pytest.approx(
        0.5, rel=1e-6
    )
    p = np.sin(t) * np.cos(t)
    # Only the positive lobes count: (1/2π) ∫ max(½ sin 2t, 0) dt = 1/(2π).
    assert average_positive_power(t, p, 0.0, 2 * math.pi) == pytest.approx(
        1 / (2 * math.pi), rel=1e-6
    )
    # Step averages of a held hinge moment H_k on β = sin t: exact per step.
    beta = np.sin(t)
    h = np.cos(t[:-1])
    step = h * np.diff(beta) / np.diff(t)
    assert average_positive_step_power(t, step, 0.0, 2 * math.pi) == pytest.approx(0.5, rel=1e-6)


def test_response_window_of_a_decaying_pitch() -> None:
    t = np.linspace(0.0, 100.0, 10001)
    sigma = 0.1
    t1, t2 = response_window(t, 0.01 * np.exp(-sigma * t))
    assert t1 == 0.0
    assert t2 == pytest.approx(math.log(10.0) / sigma, abs=0.011)
    assert response_window(t, 0.01 * np.exp(sigma * t))[1] is None


def test_hinge_moment_and_power_in_si(
    plant: tuple[AeroelasticModel, float],
    flap: FlapActuator,
) -> None:
    model, vf = plant
    r = run_simulation(
        model,
        1.05 * vf,
        _settings(CASE_I),
        flap,
        LqrController(),
        None,
        PAPER_SCALES,
        speed_ratio=1.05,
    )
    doc = r.to_json()
    b, w = 35 * 0.0254, 110.0
    m = math.pi * 1.225 * b**2 * 25.6
    moment_unit = m * b**2 * w**2
    assert doc["peak_hinge_moment"] == pytest.approx(
        np.max(np.abs(r.hinge_moment)) * moment_unit, rel=1e-12
    )
    assert np.allclose(r.power, r.hinge_moment * r.flap_rate)
    assert np.allclose(r.power_coefficient, r.power * math.pi * 25.6 / (2 * r.speed**2))
    # Eq. 17 average with held hinge moments, recomputed from the raw arrays.
    t, h, beta = r.time, r.hinge_moment, r.flap
    sel = (t[:-1] >= r.t1) & (t[:-1] < r.t2)  # type: ignore[operator]
    energy = np.sum(np.maximum(h[:-1] * np.diff(beta), 0.0)[sel])
    p_av = energy / (r.t2 - r.t1)  # type: ignore[operator]
    assert r.average_power == pytest.approx(p_av, rel=1e-12)
    assert doc["average_power"] == pytest.approx(p_av * moment_unit * w, rel=1e-12)
    assert doc["average_power_coefficient"] == pytest.approx(
        p_av * math.pi * 25.6 / (2 * r.speed**2), rel=1e-12
    )
    assert doc["peak_flap_rate"] == pytest.approx(np.max(np.abs(r.flap_rate)) * w)
    for key in (
        "name",
        "speed",
        "peak_plunge",
        "peak_pitch",
        "peak_flap",
        "peak_flap_rate",
        "peak_hinge_moment",
        "average_power",
        "saturated",
        "t1",
        "t2",
        "mach",
        "speed_ratio",
        "time_saturated",
        "average_power_coefficient",
    ):
        assert key in doc
    json.dumps(doc)
    assert doc["outcome"] == "decayed" and not doc["saturated"]


def test_default_time_step_is_converged(
    plant: tuple[AeroelasticModel, float],
    flap: FlapActuator,
) -> None:
    """Δt̄ = 0.04: peaks within 1% and average power within 1% of Δt̄ = 0.005 (saturated)."""
    model, vf = plant
    results = []
    for dt in (DEFAULT_TIME_STEP, 0.005):
        r = run_simulation(
            model,
            vf,
            _settings(CASE_II, duration=60.0, time_step=dt),
            flap,
            LqrController(),
            None,
            PAPER_SCALES,
        )
        results.append(r.to_json())
    coarse, fine = results
    assert coarse["saturated"] and fine["saturated"]
    for key in (
        "peak_plunge",
        "peak_pitch",
        "peak_flap",
        "peak_flap_rate",
        "peak_hinge_moment",
        "average_power",
    ):
        assert coarse[key] == pytest.approx(fine[key], rel=1e-2), key


def test_default_time_step_used(plant: tuple[AeroelasticModel, float], flap: FlapActuator) -> None:
    model, vf = plant
    r = run_simulation(
        model, vf, _settings(CASE_I, duration=4.0), flap, LqrController(), None, PAPER_SCALES
    )
    assert r.response.time_step == DEFAULT_TIME_STEP
    assert r.to_json()["duration"] == pytest.approx(4.0)


# -- gust -------------------------------------------------------------------------------------


def test_gust_steady_load_is_the_angle_of_attack_load(
    plant: tuple[AeroelasticModel, float],
) -> None:
    """A steady gust α_g loads the section like α = α_g (uniform downwash): RFA plunge column."""
    model, _ = plant
    rfa = model.rfa
    steady = rfa.c1[:, 0] - rfa.d @ np.linalg.solve(rfa.r, rfa.e[:, 0])  # Q_ξ(s̄)/s̄ at 0
    # −C_l per radian ≈ −2π for both; they differ by the fit (the plunge column's slope at
    # k → 0 is not a fitted value, the α column's C₀ is).
    assert steady[0] == pytest.approx(rfa.c0[0, 1], rel=5e-2)
    assert steady[0] == pytest.approx(-2 * math.pi, rel=5e-2)
    bg = gust_input(model, 2.0)
    assert bg.shape == (18, 2) and np.all(bg[:3] == 0.0)


def test_gust_response_starts_with_upward_lift(
    plant: tuple[AeroelasticModel, float],
    flap: FlapActuator,
) -> None:
    model, vf = plant
    s = _settings(
        {"kind": "1-cos", "amplitude": "12.5 ft/s", "length_semichords": 20.0}, duration=60.0
    )
    r = run_simulation(model, 0.9 * vf, s, flap, LqrController(), None, PAPER_SCALES)
    early = r.time < 20.0 / (0.9 * vf)  # during the gust
    assert np.min(r.plunge[early]) < 0.0 < np.max(np.abs(r.plunge))  # h down positive: lifts
    assert abs(r.plunge[early][np.argmax(np.abs(r.plunge[early]))]) > 0.0
    assert r.plunge[early][np.argmax(np.abs(r.plunge[early]))] < 0.0
    assert r.to_json()["outcome"] == "decayed"


def test_observer_requested_without_one(
    plant: tuple[AeroelasticModel, float], flap: FlapActuator
) -> None:
    model, vf = plant
    with pytest.raises(AnalysisError, match="observer"):
        run_simulation(
            model, vf, _settings(CASE_I, observer=True), flap, LqrController(), None, PAPER_SCALES
        )


def test_result_is_frozen(plant: tuple[AeroelasticModel, float], flap: FlapActuator) -> None:
    model, vf = plant
    r = run_simulation(
        model, vf, _settings(CASE_I, duration=2.0), flap, LqrController(), None, PAPER_SCALES
    )
    assert isinstance(r, SimulationResult)
    with pytest.raises(AttributeError):
        r.speed = 1.0  # type: ignore[misc]


def test_zoh_matches_expm_for_the_plant(plant: tuple[AeroelasticModel, float]) -> None:
    model, vf = plant
    a, b = model.system_matrix(vf), model.input_matrix(E_BETA)
    phi, gam = zoh(a, b, 0.04)
    assert np.allclose(phi, scipy.linalg.expm(0.04 * a), rtol=1e-12, atol=1e-14)
    # Γ = A⁻¹ (Φ − I) B when A is invertible.
    assert np.allclose(gam, np.linalg.solve(a, (phi - np.eye(18)) @ b), rtol=1e-8, atol=1e-14)


def test_impulsive_rate_stop_keeps_limits_with_coarse_steps(
    plant: tuple[AeroelasticModel, float],
) -> None:
    """Coarse steps, flap started at its stops: the deflection and rate intervals can be
    disjoint, and the impulsive stop branch must still keep every limit."""
    from aeroscale.model.timeloop import SAT_IMPULSE

    model, vf = plant
    b = model.input_matrix(E_BETA)
    rng = np.random.default_rng(0)
    lim = ActuatorLimits(deflection=0.01, rate=0.004, hinge_moment=0.002)
    impulses = 0
    for _ in range(60):
        a = model.system_matrix(vf * rng.uniform(0.5, 1.2))
        x0 = np.zeros(18)
        x0[:6] = rng.normal(scale=0.02, size=6)
        x0[2] = 0.0099 * np.sign(x0[2])
        x0[5] = 0.0039 * np.sign(x0[2])
        dt = rng.uniform(0.05, 1.0)
        out = simulate(
            a,
            b,
            np.zeros((1, 18)),
            x0,
            time_step=dt,
            duration=20 * dt,
            flap_index=2,
            rate_index=5,
            limits=lim,
        )
        _assert_within(out.states, out.actuator_moment, lim)
        impulses += int(np.count_nonzero(out.saturation & SAT_IMPULSE))
    assert impulses > 0


def test_the_deflection_stop_keeps_rounding_at_rounding_level(
    plant: tuple[AeroelasticModel, float],
) -> None:
    """Two runs one rounding apart stay one rounding apart while the flap sits on its stop.

    The stop locks the flap (β = β_max, β' = 0, constrained dynamics) instead of solving each
    step for the moment that lands β exactly on β_max — an inversion of the sampled plant
    whose sampling zero near −1 amplified a 1e-16 difference to 4e-3 over this record
    (measured with the old stop). Bound 1e-12: 1e-16 times a conditioning of the stable
    sampled loop of at most ~1e4; measured 6e-15.
    """
    model, vf = plant
    a, b = model.system_matrix(1.05 * vf), model.input_matrix(E_BETA)
    gain = LqrController().gain(a, b)
    lim = ActuatorLimits(deflection=0.005, rate=0.05, hinge_moment=1.0)
    x0 = np.zeros(18)
    x0[1] = 0.01
    kw = {"time_step": 0.04, "duration": 100.0, "flap_index": 2, "rate_index": 5}
    one = simulate(a, b, gain, x0, limits=lim, **kw)  # type: ignore[arg-type]
    two = simulate(a, b, gain, x0 * (1.0 + 2.0**-52), limits=lim, **kw)  # type: ignore[arg-type]
    on_stop = (one.saturation[:, 0] & SAT_DEFLECTION) != 0
    assert np.count_nonzero(on_stop) > 1000  # on the stop most of the record ...
    assert np.count_nonzero(np.diff(on_stop.astype(int))) > 10  # ... landing and leaving it
    _assert_within(one.states, one.actuator_moment, lim)
    assert np.all(np.isfinite(one.states))
    # Locked on the stop: the flap exactly at the (margined) limit with zero rate.
    after = one.states[1:][on_stop[:-1]]
    locked = after[:, 5] == 0.0
    assert np.count_nonzero(locked) > 1000
    assert np.abs(after[locked, 2]) == pytest.approx(0.005, rel=1e-11)
    scale = np.max(np.abs(one.states))
    assert np.max(np.abs(one.states - two.states)) / scale <= 1e-12


def test_a_control_that_does_not_accelerate_the_flap_is_an_analysis_error() -> None:
    # The control pushes q1 only; q1' drags the flap (q2'' = q1'), so Γβ, Γβ' > 0 over a step
    # but B_β' = 0: the locked-stop projection P = I − B e_β'ᵀ/B_β' would divide by zero.
    a = np.zeros((4, 4))
    a[0, 2] = a[1, 3] = 1.0
    a[3, 2] = 1.0
    b = np.array([[0.0], [0.0], [1.0], [0.0]])
    lim = ActuatorLimits(deflection=0.1, rate=0.1, hinge_moment=1.0)
    with pytest.raises(AnalysisError, match="does not accelerate the flap"):
        simulate(
            a,
            b,
            np.zeros((1, 4)),
            np.zeros(4),
            time_step=0.1,
            duration=1.0,
            flap_index=1,
            rate_index=3,
            limits=lim,
        )


# -- the general loop: stepped laws and several inputs ----------------------------------------


class _GainAsStepped(SteppedLaw):
    """u = −K x̂ written as a stepped law (it records what the loop gave it)."""

    def __init__(self, gain: np.ndarray):
        self.gain = np.atleast_2d(gain)
        self.started: DiscretePlant | None = None
        self.steps = 0

    def start(self, plant: DiscretePlant, initial_estimate: np.ndarray) -> None:
        self.started = plant
        self.steps = 0

    def step(self, estimate: np.ndarray) -> np.ndarray:
        self.steps += 1
        return -(self.gain @ estimate)


@pytest.mark.parametrize("limits", [None, ActuatorLimits(0.01, 0.004, 0.002)])
def test_a_stepped_law_reproduces_the_static_gain(
    plant: tuple[AeroelasticModel, float], limits: ActuatorLimits | None
) -> None:
    """The general loop (stepped law) against the fused static-gain loop on the same plant,
    unsaturated and through every stop (tight limits: rate, landing, locked, released).
    Same arithmetic in another order: agreement to 1e-9 of the state's scale (measured
    ~1e-13; rounding amplified by the closed loop over 2 500 steps)."""
    model, vf = plant
    a, b = model.system_matrix(1.05 * vf), model.input_matrix(E_BETA)
    gain = LqrController().gain(a, b)
    x0 = np.zeros(18)
    x0[1] = 0.01
    loop_plant = plant_of(a, b, flap_index=2, rate_index=5, limits=limits)
    kw = {"time_step": 0.04, "duration": 100.0}
    fused = timeloop.simulate(loop_plant, StaticGain(gain), x0, **kw)  # type: ignore[arg-type]
    law = _GainAsStepped(gain)
    general = timeloop.simulate(loop_plant, law, x0, **kw)  # type: ignore[arg-type]
    assert law.started is not None and law.started.time_step == pytest.approx(0.04)
    assert law.steps == len(general.time)
    scale = np.max(np.abs(fused.states))
    assert np.max(np.abs(general.states - fused.states)) <= 1e-9 * scale
    assert np.array_equal(general.saturation != 0, fused.saturation != 0)
    if limits is not None:
        assert np.any(fused.saturation & SAT_DEFLECTION)


def test_a_second_input_without_a_surface_is_clipped_and_acts(
    plant: tuple[AeroelasticModel, float],
) -> None:
    """A pitch-moment input beside the flap: the general loop clips it to its magnitude
    limit, keeps the flap's stops, and with a zero gain on it equals the one-input loop."""
    model, vf = plant
    directions = np.array([[0.0, 0.0], [0.0, 1.0], [1.0, 0.0]])
    a, b2 = model.system_matrix(1.05 * vf), model.input_matrix(directions)
    gain1 = LqrController().gain(a, b2[:, :1])
    flap_lim = ActuatorLimits(0.01, 0.004, 0.002)
    pitch_lim = ActuatorLimits(math.inf, math.inf, 1e-4)
    x0 = np.zeros(18)
    x0[1] = 0.01

    def two() -> Plant:
        return Plant(
            a=a,
            b_u=b2,
            b_w=np.zeros((18, 0)),
            c=np.zeros((0, 18)),
            state_names=state_names(3, 18),
            input_names=("flap.hinge_moment", "pitch.moment"),
            limits=(flap_lim, pitch_lim),
            surfaces=(2, None),
            dof=3,
        )

    kw = {"time_step": 0.04, "duration": 60.0}
    one = timeloop.simulate(
        plant_of(a, b2[:, :1], flap_index=2, rate_index=5, limits=flap_lim),
        StaticGain(gain1),
        x0,
        **kw,  # type: ignore[arg-type]
    )
    idle = timeloop.simulate(two(), StaticGain(np.vstack([gain1, 0 * gain1])), x0, **kw)  # type: ignore[arg-type]
    assert np.max(np.abs(idle.states - one.states)) <= 1e-9 * np.max(np.abs(one.states))
    pushing = np.vstack([gain1, np.eye(18)[4:5] * 10.0])  # a strong pitch-rate damper
    out = timeloop.simulate(two(), StaticGain(pushing), x0, **kw)  # type: ignore[arg-type]
    assert out.actuator_moment.shape == (len(out.time), 2)
    assert np.max(np.abs(out.actuator_moment[:, 1])) == pytest.approx(1e-4, rel=1e-12)
    assert np.any(out.saturation[:, 1] & SAT_HINGE)
    _assert_within(out.states, out.actuator_moment[:, 0], flap_lim)


def test_two_surface_moving_inputs_are_refused(plant: tuple[AeroelasticModel, float]) -> None:
    model, vf = plant
    a, b = (
        model.system_matrix(vf),
        model.input_matrix(np.array([[0.0, 0.0], [0.0, 0.0], [1.0, 1.0]])),
    )
    lim = ActuatorLimits(0.01, 0.004, 0.002)
    both = Plant(
        a=a,
        b_u=b,
        b_w=np.zeros((18, 0)),
        c=np.zeros((0, 18)),
        state_names=state_names(3, 18),
        input_names=("flap.hinge_moment", "tab.hinge_moment"),
        limits=(lim, lim),
        surfaces=(2, 2),
        dof=3,
    )
    with pytest.raises(AnalysisError, match=r"flap\.hinge_moment, tab\.hinge_moment each move"):
        timeloop.simulate(
            both, StaticGain(np.zeros((2, 18))), np.zeros(18), time_step=0.1, duration=1.0
        )


def test_the_plugin_guide_examples_run(
    plant: tuple[AeroelasticModel, float], flap: FlapActuator
) -> None:
    """docs/plugins.md's actuator, stepped-law controller and observer examples, run through
    run_simulation: the guide shows code that works with today's contracts."""
    import re
    from pathlib import Path

    guide = (Path(__file__).parents[1] / "docs" / "plugins.md").read_text()
    section = guide[guide.index("### `actuator`, `controller`, `observer`") :]
    namespace: dict[str, object] = {}
    for block in re.findall(r"```python\n(.*?)```", section, re.S):
        exec(block, namespace)
    model, vf = plant
    sim = _settings(CASE_I, duration=20.0)
    stepped = run_simulation(
        model, 0.9 * vf, sim, flap, namespace["Cautious"](), namespace["MeasureAll"](), PAPER_SCALES
    )  # type: ignore[operator]
    assert stepped.response.estimates is not None and stepped.outcome != "diverged"
    no_surface = run_simulation(
        model,
        0.9 * vf,
        sim,
        namespace["PitchMoment"](),
        namespace["Cautious"](),
        None,
        PAPER_SCALES,
    )  # type: ignore[operator]
    assert no_surface.surfaces == (None,)
    assert np.max(np.abs(no_surface.hinge_moment)) <= 2e-3


def test_a_failing_stepped_law_or_estimator_names_its_plugin(
    plant: tuple[AeroelasticModel, float], flap: FlapActuator
) -> None:
    """Provider code called inside the time loop goes through provider_call: a bug in a
    stepped law's step() or an estimator's predict() is a plugin error naming the section."""
    from aeroscale_estimation.kalman import KalmanObserver

    from aeroscale.errors import PluginError

    class Broken(_GainAsStepped):
        def step(self, estimate: np.ndarray) -> np.ndarray:
            raise ZeroDivisionError("bug in step")

    class BrokenLqr(LqrController):
        kind = "broken-lqr"

        def design(self, plant: Plant) -> SteppedLaw:  # type: ignore[override]
            return Broken(np.zeros((1, plant.n_states)))

    class BrokenKalman(KalmanObserver):
        kind = "broken-kalman"

        def estimator(self, plant: Plant, time_step: float, initial_state: np.ndarray):  # type: ignore[no-untyped-def]
            inner = super().estimator(plant, time_step, initial_state)

            def predict(control: np.ndarray) -> None:
                raise RuntimeError("bug in predict")

            inner.predict = predict  # type: ignore[method-assign]
            return inner

    model, vf = plant
    sim = _settings(CASE_I, duration=1.0)
    with pytest.raises(PluginError, match=r"\[controller\] broken-lqr failed: ZeroDivisionError"):
        run_simulation(model, vf, sim, flap, BrokenLqr(), None, PAPER_SCALES)
    with pytest.raises(PluginError, match=r"\[observer\] broken-kalman failed: RuntimeError"):
        run_simulation(model, vf, sim, flap, LqrController(), BrokenKalman(), PAPER_SCALES)
