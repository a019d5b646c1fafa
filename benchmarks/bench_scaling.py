"""Dimensional analysis and scaled cases: what [scaling] adds to loading a case, and the cost
of the Π groups, the ledger and a derived document.

Run: ``.venv/bin/python benchmarks/bench_scaling.py`` (each figure is a median of 7 runs).
"""

from __future__ import annotations

from pathlib import Path

from _timing import median_seconds, report

from aeroscale.case.load import load_case
from aeroscale.scaling.derive import scaled_document
from aeroscale.scaling.groups import pi_groups
from aeroscale.scaling.ledger import compare
from aeroscale.scaling.rules import Factors

CASES = Path(__file__).resolve().parent.parent / "cases" / "presente2001"


def main() -> None:
    full_path, model_path = CASES / "full_scale_case_i.toml", CASES / "asm_control.toml"
    load_case(full_path)  # pint registry and plugins, once
    report(
        "load_case full_scale_case_i.toml (no [scaling])",
        median_seconds(lambda: load_case(full_path)),
    )
    report(
        "load_case asm_control.toml ([scaling] + 3 departures)",
        median_seconds(lambda: load_case(model_path)),
    )
    full, model = load_case(full_path), load_case(model_path)
    report("pi_groups (full scale, 34 groups)", median_seconds(lambda: pi_groups(full)))
    report("compare (two-case ledger)", median_seconds(lambda: compare(full, model)))
    report(
        "scaled_document (mach 1:6)",
        median_seconds(lambda: scaled_document(full, Factors(1 / 6, 1.0, 1.0))),
    )


if __name__ == "__main__":
    main()
