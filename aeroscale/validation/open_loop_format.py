"""Open loop: number formatting for the page."""

from __future__ import annotations

import numpy as np

from aeroscale.validation.open_loop_setup import pct


def fixed(x: float, n: int = 4) -> str:
    return "—" if x is None or not np.isfinite(x) else f"{x:.{n}f}"


def percent(x: float, ref: float, n: int = 1) -> str:
    return f"{pct(x, ref):+.{n}f} %"


def shape(mode: np.ndarray) -> str:
    parts = []
    for name, c in zip(("ξ", "α", "β"), mode, strict=False):
        parts.append(f"{name} {abs(c):.3f}∠{np.degrees(np.angle(c)):+.0f}°")
    return ", ".join(parts)
