"""Presente & Friedmann, Tables 1-2 (open loop): ``docs/validation/presente2001.md``.

Each test asserts one statement of that page. Where aeroscale reproduces the paper, the
tolerance is the paper's printed digits widened by a stated numerical error; where it does not
(the flutter speeds as printed, §1 of the page), the first-principles answer is kept and the
test asserts that the documented gap stays what the page says it is.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

pytestmark = pytest.mark.validation

#: Table 2 as printed.
PAPER_VF_FULL, PAPER_VF_GSM = 2.441, 2.579
PAPER_VD_FULL, PAPER_VD_GSM = 2.636, 3.244
PAPER_MF_FULL, PAPER_MF_GSM = 0.702, 0.123
PAPER_WF_FULL, PAPER_WF_GSM = 46.89, 55.84  # printed "Hz"; read as rad/s


def pct(value: float, reference: float) -> float:
    return 100.0 * (value / reference - 1.0)


def test_matched_divergence_reproduces_table2(open_loop_context: dict[str, Any]) -> None:
    # The paper prints 4 digits (±0.0005 = ±0.02 % on 2.636); the doublet lattice's default
    # table is within 1.4e-4 of the converged loads (docs/validation/dlm-convergence.md,
    # three Richardson levels): 0.034 % together, bound 0.05 %. The page's "+0.03 %" and
    # "+0.01 %" sit inside it.
    c = open_loop_context
    assert abs(pct(c["full_matched_p"]["vd"], PAPER_VD_FULL)) < 0.05
    assert abs(pct(c["gsm_matched_p"]["vd"], PAPER_VD_GSM)) < 0.05


def test_divergence_at_the_stated_mach_does_not_reproduce(
    open_loop_context: dict[str, Any],
) -> None:
    # The page's claim that the paper's V̄_D is a *matched-point* divergence: at the stated
    # M = 0.702 it is +4.5 % off (documented); assert the gap stays 4.5 ± 0.5 %, far outside
    # the 0.05 % agreement of the matched value.
    gap = pct(open_loop_context["full_fixed_p"]["vd"], PAPER_VD_FULL)
    assert 4.0 < gap < 5.0


def test_flutter_as_printed_is_five_percent_low(open_loop_context: dict[str, Any]) -> None:
    # Documented disagreement (page §1, "The flutter gap, as printed"): with Table 1 as printed
    # aeroscale's matched flutter speeds are -5.5 % (full scale) and -4.8 % (GSM) below the
    # paper's; aeroscale keeps the first-principles answer. The page quotes the gaps to 0.1 %;
    # ±0.3 points lets the solver or lattice move by a few 1e-3 (far below the gap itself)
    # and still catches any change that closes or widens it.
    c = open_loop_context
    assert pct(c["full_matched_p"]["vf"], PAPER_VF_FULL) == pytest.approx(-5.5, abs=0.3)
    assert pct(c["gsm_matched_p"]["vf"], PAPER_VF_GSM) == pytest.approx(-4.8, abs=0.3)


def test_paper_speeds_and_machs_are_consistent(open_loop_context: dict[str, Any]) -> None:
    # V = V̄ ω_α b and M = V/a at ISA sea level from the paper's own V̄_F give its V_F column
    # (printed to 0.1 ft/s: ±0.05, and V̄_F's 4 digits carry ±0.02 % = ±0.16 ft/s) and its
    # M_F column (printed to 3 decimals: ±0.0005, plus V̄_F's ±0.02 %).
    c = open_loop_context
    assert c["paper_full"]["v_check"] == pytest.approx(783.2, abs=0.2)
    assert c["paper_gsm"]["v_check"] == pytest.approx(137.9, abs=0.1)
    assert c["paper_full"]["m_check"] == pytest.approx(PAPER_MF_FULL, abs=0.001)
    assert c["paper_gsm"]["m_check"] == pytest.approx(PAPER_MF_GSM, abs=0.001)


def test_the_flutter_gap_is_not_the_rfa(open_loop_context: dict[str, Any]) -> None:
    # p (Roger state space) against p-k (exact dlm loads) at the paper's Mach: the RFA's fit
    # error, documented +0.09 % (M = 0.123) and +0.45 % (M = 0.702); bounds 0.2 % and 0.6 %
    # are an order of magnitude below the 5 % gap, which therefore cannot be the RFA.
    c = open_loop_context
    assert abs(c["p_vs_pk_gsm"]) < 0.2
    assert abs(c["p_vs_pk_full"]) < 0.6


def test_the_flutter_gap_is_not_the_flap(open_loop_context: dict[str, Any]) -> None:
    # Without the flap V̄_F moves +0.05 % (documented), and one step of each flap parameter
    # moves it < 0.02 %: bounds well below the 5 % gap.
    c = open_loop_context
    assert abs(pct(c["noflap"]["gsm"][0], c["base_reading"]["gsm"][0])) < 0.2
    assert c["flap_sens"] < 0.02


def test_paper_flutter_points_are_well_inside_the_unstable_region(open_loop: Any) -> None:
    # Part of the documented flutter gap (page §1): at the paper's (M, V̄_F) aeroscale's flutter
    # root (p-k, exact loads) grows at σ/ω = +0.083 (M = 0.702) and +0.089 (M = 0.123); a 5 %
    # speed gap, not a marginal one. ±0.01 keeps the documented values (printed to 3 decimals)
    # with room for the lattice, and fails if either root stops being oscillatory.
    full, gsm = open_loop.growth["full"], open_loop.growth["gsm"]
    assert full.imag > 0 and gsm.imag > 0
    assert full.real / full.imag == pytest.approx(0.083, abs=0.01)
    assert gsm.real / gsm.imag == pytest.approx(0.089, abs=0.01)


def test_independent_k_method_equals_p_k(open_loop_context: dict[str, Any]) -> None:
    # An independent k-method (V-g, exact loads) against the engine's p-k: both converge to
    # the 1e-6 solver tolerance; 1e-4 allows the k-method's interpolation in k (documented
    # agreement 2e-7).
    km = open_loop_context["kmethod"]
    assert abs(km["k_v"] - km["pk_v"]) < 1e-4


def test_no_rfa_variant_closes_the_gsm_gap(open_loop_context: dict[str, Any]) -> None:
    # Lags, k range and weighting variants of the Roger fit: none lifts the GSM's V̄_F to
    # within 4 % of the paper's 2.579 (the page's §7 table).
    assert max(open_loop_context["rfa_gsm"]) < PAPER_VF_GSM * 0.96


def test_doublet_lattice_at_mach_zero_is_theodorsen(open_loop_context: dict[str, Any]) -> None:
    # Two independent aerodynamic models (doublet lattice at M = 0, Theodorsen's closed form):
    # the lattice's discretisation error on flutter, documented 0.06 %; bound 0.2 %.
    c = open_loop_context
    assert abs(pct(c["dlm_mach0_p"], c["theodorsen_pk"])) < 0.2


def test_only_the_plunge_readings_reproduce_both_flutter_speeds(
    open_loop_context: dict[str, Any],
) -> None:
    # Of every alternative reading of Table 1 (page §5), exactly the two ω_h readings bring
    # both flutter speeds within 1 % and V̄_D within 0.1 % of the paper.
    c = open_loop_context
    assert len(c["matches"]) == 2
    assert all(c["readings"][n]["group"] == "ω_h" for n in c["matches"])


def test_plunge_reading_reproduces_table2_flutter(open_loop_context: dict[str, Any]) -> None:
    # ω_h/ω_α = 0.25/2π (the Hz/rad/s slip of page §5.5): V̄_F to the paper's 4 digits
    # (±0.02 %) widened by the gap between p and p-k at the GSM's Mach (0.1 %): 0.2 %; M_F
    # printed to 3 decimals: ±0.0005 is ±0.07 % of 0.702 and ±0.4 % of 0.123, bounds 0.2 % and
    # 1 %.
    c = open_loop_context
    assert abs(pct(c["reading_full_p"]["vf"], PAPER_VF_FULL)) < 0.2
    assert abs(pct(c["reading_gsm_p"]["vf"], PAPER_VF_GSM)) < 0.2
    assert abs(pct(c["reading_full_p"]["mach"], PAPER_MF_FULL)) < 0.2
    assert abs(pct(c["reading_gsm_p"]["mach"], PAPER_MF_GSM)) < 1.0


def test_plunge_reading_frequencies(open_loop_context: dict[str, Any]) -> None:
    # Under the plunge reading the GSM's ω_F (as rad/s) lands within 2 % (documented -1.1 %),
    # while the full scale's contradicts it by more than 10 % (documented -16.8 %): the reason
    # the page calls the reading likely, not proven.
    c = open_loop_context
    assert abs(pct(c["reading_gsm_p"]["w_rads"], PAPER_WF_GSM)) < 2.0
    assert pct(c["reading_full_p"]["w_rads"], PAPER_WF_FULL) < -10.0


def test_flutter_is_flat_in_the_plunge_frequency_below_0_0625(
    open_loop_context: dict[str, Any],
) -> None:
    # V̄_F varies < 0.5 % for 0 <= ω_h/ω_α <= 0.0625 (documented 2.5770-2.5856 on the GSM):
    # the paper's speeds say "almost no plunge spring", not "÷2π".
    low = open_loop_context["plateau_low"]
    assert np.ptp(low[:, 1]) / low[0, 1] < 0.005


def test_divergence_scales_with_root_mass_ratio(open_loop: Any) -> None:
    # Closed form: at fixed M the divergence dynamic pressure is the pitch stiffness over the
    # aerodynamic moment slope, so V̄_D² ∝ μ exactly; the ASM's V̄_D ratio equals √μ-ratio to
    # the root finder's tolerance.
    asm = open_loop.asm
    assert abs(asm["ratio_fixed"] - asm["sqrt_mu"]) < 1e-9


def test_flap_branch_is_not_the_first_instability(open_loop: Any) -> None:
    # With ζ = 0 the flap branch goes unstable (a weak potential-flow instability) only above
    # the bending-torsion flutter, at M = 0.702 and at the ASM's point.
    dm = open_loop.damping
    assert dm["flap_onset_M0702"] > dm["bt_M0702"][0]
    assert dm["flap_onset_asm"] > dm["bt_asm"][0]


def test_scaling_conclusion_reproduces(open_loop_context: dict[str, Any]) -> None:
    # The GSM flutters at a higher V̄ than the full scale (matched points): paper 2.579/2.441 =
    # 1.0565; aeroscale 1.0636 (p) and 1.0597 (p-k) with Table 1 as printed (documented). The
    # ratio exceeding 1 is the paper's scaling conclusion; both flutter speeds are ~5 % low
    # alike (the documented gap), so their ratio agrees to 1 %.
    c = open_loop_context
    for method in ("p", "pk"):
        ratio = c[f"gsm_matched_{method}"]["vf"] / c[f"full_matched_{method}"]["vf"]
        assert ratio > 1.0
        assert ratio == pytest.approx(PAPER_VF_GSM / PAPER_VF_FULL, rel=0.01)


def test_every_statement_on_the_page_holds(open_loop_context: dict[str, Any]) -> None:
    # The page lists any statement its numbers stop supporting; the tests above assert each
    # with its tolerance, this one keeps the page's own list empty.
    assert open_loop_context["CHECKS"] == []
