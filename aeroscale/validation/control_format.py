"""Closed loop: helpers of the page."""

from __future__ import annotations

from typing import Any

# ---------------------------------------------------------------------------------------------
# The document
# ---------------------------------------------------------------------------------------------


def pzt_factor_range(r4: list[dict[str, Any]]) -> tuple[float, float]:
    """Smallest and largest factor Eq. (21) would need to give Table 4, over plants B and D."""
    needed = [
        x[plant][key]
        for x in r4
        for plant in ("B", "D")
        for key in ("needed_vs_ratio", "needed_vs_paper_pzt")
    ]
    return min(needed), max(needed)
