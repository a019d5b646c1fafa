"""Every ready case in cases/ is validated and run."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from aeroscale.case.load import load_case
from aeroscale.engine import run
from tests._golden import Context, differences, golden_path
from tests.conftest import CASES

ALL_CASES = sorted(p for p in CASES.rglob("*.toml") if p.parent.name != "facilities")
#: The shipped cases whose run alone takes 8–20 s of CPU on an idle core (an optimised 8-lag
#: minimum-state fit; a closed loop with a Kalman observer over three simulations; MPC's QPs;
#: Conner's freeplay section with its [lco] sweep, shooting and continuation):
#: golden-checked with ``-m slow``, which CI runs, and by CI's other-CPU pass, which runs this
#: file whole (.ci/run). Every other case keeps the default suite's golden check.
SLOW_CASES = {
    "presente2001/minimum_state.toml",
    "presente2001/asm_control.toml",
    "presente2001/mpc_tight_limit.toml",
    "conner1997/freeplay.toml",
}


def _case_params(paths: list[Path]) -> list[Any]:
    return [
        pytest.param(
            p,
            id=str(p.relative_to(CASES)),
            marks=[pytest.mark.slow] if str(p.relative_to(CASES)) in SLOW_CASES else [],
        )
        for p in paths
    ]


@pytest.fixture(scope="module")
def run_case(shipped):
    """``path → (case, results document)``, each case run once for the session's tests
    (tests/conftest.py ShippedRuns: other modules read the same shipped runs)."""
    return shipped.document


def test_there_are_cases():
    assert len(ALL_CASES) >= 2


@pytest.mark.parametrize("path", _case_params(ALL_CASES))
def test_case_validates_and_runs(path, run_case):
    case, document = run_case(path)
    json.dumps(document, allow_nan=False)  # strictly valid JSON
    assert document["case"] == case.name
    flutter = document["open_loop"]["flutter"]
    # Every ready case is built to flutter inside its searched interval.
    assert flutter is not None
    low, high = case.stability.speeds
    assert low < flutter["speed"] < high
    # The golden tolerances of quantities at the flutter point are relative to V̄_F > 1
    # (tests/_golden.py).
    assert flutter["speed"] > 1.0
    assert flutter["speed_si"] == pytest.approx(case.scales.speed(flutter["speed"]))
    for simulation in document["simulations"]:
        assert simulation["name"]
    # Behaviour unchanged: the document reproduces the frozen one (tests/_golden.py says how
    # and when to regenerate it, and why the tolerance).
    golden = json.loads(golden_path(path).read_text())
    assert differences(golden, document, context=Context.of(case)) == []


@pytest.mark.parametrize(
    ("key", "factor"),
    [("mass_ratio", 1.0 + 1e-4), ("damping_ratio", 1.0 + 1e-2)],
)
def test_a_small_change_of_physics_fails_the_golden_comparison(key, factor):
    """The golden tolerances (derived from each solver's tolerance, tests/_golden.py) absorb
    round-off but not physics: 1e-4 of the mass ratio, or 1% of the structural damping
    ratio (0.002 → 0.00202), moves the incompressible case's flutter point and mode shape
    beyond them."""
    from aeroscale.case.load import load_case_text

    path = CASES / "presente2001" / "incompressible.toml"
    case = load_case(path)
    value = case.settings["section"][key] * factor
    text = f'schema = 1\nextends = "{path.name}"\n\n[section]\n{key} = {value!r}\n'
    changed = load_case_text(text, "changed.toml", path.parent / "changed.toml")
    assert changed.settings["section"][key] == value
    document = run(changed).to_json()
    golden = json.loads(golden_path(path).read_text())
    found = differences(golden, document, context=Context.of(case))
    assert any(d.startswith(".open_loop.flutter.speed:") for d in found), found
    assert any(".open_loop.flutter.mode_shape." in d for d in found), found


CONTROL_CASES = [p for p in ALL_CASES if "[actuator]" in p.read_text()]


@pytest.mark.parametrize("path", _case_params(CONTROL_CASES))
def test_simulated_responses_respect_the_actuator_limits(path, run_case):
    case, document = run_case(path)
    limits = case.settings["actuator"]
    if isinstance(limits, list):  # [[actuator]]: the flap comes first (each input's limits:
        limits = limits[0]  # tests/test_multi_actuator.py)
    assert document["simulations"]
    for simulation in document["simulations"]:
        # The saturation model guarantees the limits at every sample; allow round-off only.
        assert simulation["peak_flap"] <= limits["max_deflection"] * (1 + 1e-9)
        assert simulation["peak_flap_rate"] <= limits["max_rate"] * (1 + 1e-9)
        assert simulation["peak_hinge_moment"] <= limits["max_hinge_moment"] * (1 + 1e-9)
    # LQR with full-state feedback stabilises the linear plant at every simulated speed.
    assert document["closed_loop"] and all(row["stable"] for row in document["closed_loop"])
