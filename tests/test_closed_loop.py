"""Closed-loop stability and root locus through the engine."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from aeroscale.analysis.closedloop import closed_loop
from aeroscale.analysis.openloop import aeroelastic_system, open_loop
from aeroscale.case.load import load_case
from aeroscale.errors import AnalysisError
from tests.conftest import CASES

CONTROL = CASES / "presente2001" / "full_scale_control.toml"


@pytest.fixture(scope="module")
def control_case():
    return load_case(CONTROL)


@pytest.fixture(scope="module")
def analysed(control_case):
    system = aeroelastic_system(control_case)
    ol = open_loop(control_case, system)
    return system, ol, closed_loop(control_case, system, ol)[:3]


def test_rows_at_each_distinct_speed_ratio(analysed, control_case):
    _, ol, (rows, _, simulations) = analysed
    ratios = sorted({r for s in control_case.simulations for r in s.speed_ratios})
    assert [row["speed_ratio"] for row in rows] == ratios
    for row in rows:
        assert row["speed"] == pytest.approx(row["speed_ratio"] * ol.flutter.speed)
    assert len(simulations) == sum(len(s.speed_ratios) for s in control_case.simulations)


def test_lqr_stabilises_what_is_open_loop_unstable(analysed):
    system, ol, (rows, _, _) = analysed
    model = system.model(ol.locus_mach)
    above = rows[-1]
    open_growth = np.max(np.linalg.eigvals(model.system_matrix(above["speed"])).real)
    assert open_growth > 0 > above["max_real_part"]


def test_closed_loop_locus_is_stable_wherever_a_gain_exists(analysed):
    _, ol, (_, (locus,), _) = analysed
    assert locus.eigenvalues.shape == ol.locus.eigenvalues.shape
    finite = np.all(np.isfinite(locus.eigenvalues), axis=1)
    assert finite.mean() > 0.9
    assert np.all(locus.eigenvalues[finite].real < 0)


def test_fixed_design_speed_is_reported(control_case, analysed):
    controller = control_case.providers["controller"].instance
    resolved = dataclasses.replace(
        control_case.providers["controller"],
        instance=type(controller)(controller.settings.model_copy(update={"design_speed": 2.0})),
    )
    fixed = dataclasses.replace(
        control_case, providers={**control_case.providers, "controller": resolved}
    )
    # The section, flow and aerodynamics are the shipped case's: its system and open loop
    # (the analysed fixture's) are this case's, whatever the controller.
    system, ol, _ = analysed
    rows, _, _, _, _ = closed_loop(fixed, system, ol)
    assert {row["design_speed"] for row in rows} == {2.0}


def test_control_without_flutter_in_the_interval_is_an_analysis_error(control_case):
    narrow = dataclasses.replace(
        control_case, stability=control_case.stability.model_copy(update={"speeds": [0.1, 1.0]})
    )
    system = aeroelastic_system(narrow)
    with pytest.raises(AnalysisError, match="widen"):
        closed_loop(narrow, system, open_loop(narrow, system))


def test_mach_is_reported_as_in_the_open_loop(control_case, shipped):
    _, document = shipped.document(CONTROL)  # engine.run of the shipped case, once a session
    flutter = document["open_loop"]["flutter"]
    for block in (*document["closed_loop"], *document["simulations"]):
        # dlm: "mach" is the aerodynamics' Mach number (the flutter point's), as in open_loop.
        assert block["mach"] == pytest.approx(flutter["aerodynamic_mach"])
        assert block["aerodynamic_mach"] == pytest.approx(flutter["aerodynamic_mach"])
        assert block["flight_mach"] == pytest.approx(control_case.scales.mach(block["speed"]))


def test_pk_closed_loop_uses_the_plant_flutter_speed(control_case):
    pk = dataclasses.replace(
        control_case, stability=control_case.stability.model_copy(update={"method": "pk"})
    )
    system = aeroelastic_system(pk)
    ol = open_loop(pk, system)
    rows, _, _, notes, _ = closed_loop(pk, system, ol)
    neutral = rows[0]  # speed ratio 1.0: the RFA plant's own neutral point
    assert neutral["speed_ratio"] == 1.0 and neutral["speed"] != pytest.approx(ol.flutter.speed)
    model = system.model(ol.locus_mach)
    growth = np.max(np.linalg.eigvals(model.system_matrix(neutral["speed"])).real)
    assert abs(growth) < 1e-6
    assert any("plant's own flutter speed" in note for note in notes)
