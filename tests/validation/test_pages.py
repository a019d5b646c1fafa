"""The committed pages of docs/validation are what aeroscale.validation renders.

Like tests/test_docs.py for docs/case-files.md, but here rendering needs the studies (minutes),
so it runs with ``pytest -m validation``. The text must be identical; each number may differ
by one unit in its last printed digit (a value on a rounding boundary, e.g. 0.84445, can print
either way after a harmless change in the last bits, such as a BLAS summation order).
"""

from __future__ import annotations

import re
from typing import Any

import pytest

from tests.conftest import ROOT

pytestmark = pytest.mark.validation

NUMBER = re.compile(r"\d+(?:\.\d+)?")
REGENERATE = "run `.venv/bin/python -m aeroscale.validation` and commit the pages"


def same_page(committed: str, rendered: str) -> str | None:
    """None if the pages agree (see the module docstring), else the first difference."""
    if NUMBER.split(committed) != NUMBER.split(rendered):
        for n, (a, b) in enumerate(
            zip(committed.splitlines(), rendered.splitlines(), strict=False)
        ):
            if NUMBER.split(a) != NUMBER.split(b):
                return f"line {n + 1}: committed {a[:200]!r}, rendered {b[:200]!r}"
        return "the pages differ in length"
    for a, b in zip(NUMBER.findall(committed), NUMBER.findall(rendered), strict=True):
        if a == b:
            continue
        decimals = len(a.partition(".")[2])
        if "." in a and "." in b and len(b.partition(".")[2]) == decimals:
            if abs(float(a) - float(b)) <= 1.000001 * 10.0**-decimals:
                continue
        if "." not in a and "." not in b and abs(int(a) - int(b)) <= 1:
            continue
        return f"number {a} committed, {b} rendered"
    return None


def test_same_page_tolerates_only_last_digit_flips() -> None:
    assert same_page("V̄ = 0.8444 at M 0.70", "V̄ = 0.8445 at M 0.70") is None
    assert same_page("V̄ = 0.8444", "V̄ = 0.8446") is not None
    assert same_page("V̄ = 0.8444", "V̄ = 0.844") is not None
    assert same_page("flutter at 2.3", "divergence at 2.3") is not None


def test_open_loop_page_is_up_to_date(open_loop: Any) -> None:
    from aeroscale.validation import open_loop_page

    committed = (ROOT / "docs" / "validation" / "presente2001.md").read_text(encoding="utf-8")
    difference = same_page(committed, open_loop_page.page(open_loop))
    assert difference is None, (
        f"docs/validation/presente2001.md is stale ({difference}): {REGENERATE}"
    )


def test_control_page_is_up_to_date(control: Any) -> None:
    from aeroscale.validation import control_page

    committed = (ROOT / "docs" / "validation" / "presente2001-control.md").read_text(
        encoding="utf-8"
    )
    difference = same_page(committed, control_page.page(control))
    assert difference is None, (
        f"docs/validation/presente2001-control.md is stale ({difference}): {REGENERATE}"
    )
