"""Extras a run adds for recordings: aerodynamic comparison and the DLM convergence study."""

from __future__ import annotations

import numpy as np
import pytest

from aeroscale.case.load import load_case
from aeroscale.engine import run
from tests.conftest import CASES


@pytest.fixture(scope="module")
def full_scale_results():
    case = load_case(CASES / "presente2001" / "full_scale.toml")
    aero = case.providers["aerodynamics"].instance
    aero.settings = aero.settings.model_copy(update={"convergence_study": True})
    return run(case)


def test_convergence_study_is_opt_in():
    case = load_case(CASES / "presente2001" / "full_scale.toml")
    assert "convergence" not in run(case).extras


def test_dlm_is_compared_with_theodorsen(full_scale_results):
    comparison = full_scale_results.extras["aero_comparison"]
    mach = full_scale_results.open_loop.locus_mach
    dlm = comparison[f"dlm (M = {mach:.4f})"]
    theodorsen = comparison["theodorsen"]
    assert dlm.shape == theodorsen.shape == (comparison["k"].size, 3, 3)
    # Steady lift slope: Prandtl–Glauert factor 1/β between the two at k = 0.
    beta = np.sqrt(1 - mach**2)
    assert dlm[0, 0, 1].real == pytest.approx(theodorsen[0, 0, 1].real / beta, rel=1e-3)


def test_convergence_study_converges(full_scale_results):
    study = full_scale_results.extras["convergence"]
    for levels in (1, 2, 3):
        errors = study[f"error_levels_{levels}"]
        assert np.all(np.diff(errors) < 0), levels  # more panels, smaller error
    # The raw 1/4–3/4 lattice is first order; three Richardson levels beat 1e-3 at N₀.
    raw = study["error_levels_1"]
    assert raw[0] / raw[1] == pytest.approx(2.0, rel=0.15)
    assert study["error_levels_3"][0] < 1e-3


def test_theodorsen_case_has_no_comparison(incompressible_case):
    assert "aero_comparison" not in run(incompressible_case).extras
