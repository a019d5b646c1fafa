"""Static figure of a parameter study (``aeroscale sweep --figures``), with matplotlib.

* one varied key: the flutter boundary — V̄_F (and V̄_D) against the key, and the flutter
  Mach number and frequency ratio against it;
* two keys: filled contours of V̄_F and of the flutter Mach number over the two keys
  (``tricontourf``, so a sample works as well as a grid), the variants marked;
* more keys: V̄_F against each key (a scatter).

Called with the plain study data of ``RecorderProvider.record_study`` (docs/plugins.md).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray


def _floats(values: Sequence[Any]) -> NDArray[np.float64]:
    return np.array(
        [
            float(v) if isinstance(v, float | int) and not isinstance(v, bool) else math.nan
            for v in values
        ]
    )


def _label(study: dict[str, Any], key: str) -> str:
    unit = study["units"].get(key)
    return f"{key} [{unit}]" if unit else key


def write_study_figure(study: dict[str, Any], path: Path) -> None:
    """Draw the study into the PNG ``path``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    keys: list[str] = study["keys"]
    columns = study["columns"]
    speed = _floats(columns["flutter_speed"])
    mach = _floats(columns["flutter_mach"])
    if len(keys) == 1:
        fig, (ax_v, ax_m) = plt.subplots(1, 2, figsize=(11, 4.5))
        x = _floats(columns[keys[0]])
        order = np.argsort(x, kind="stable")
        ax_v.plot(x[order], speed[order], "o-", ms=3, label="flutter V̄_F")
        divergence = _floats(columns["divergence_speed"])
        if np.isfinite(divergence).any():
            ax_v.plot(x[order], divergence[order], "s--", ms=3, label="divergence V̄_D")
        ax_v.set(xlabel=_label(study, keys[0]), ylabel="V̄ = V/(ω_α b)", title="critical speeds")
        ax_v.legend(fontsize=8)
        ax_m.plot(x[order], mach[order], "o-", ms=3, color="C3", label="flutter Mach")
        ax_m.set(xlabel=_label(study, keys[0]), ylabel="M_F", title="flutter Mach and frequency")
        ratio = ax_m.twinx()
        frequency = _floats(columns["flutter_frequency_ratio"])
        ratio.plot(x[order], frequency[order], "^:", ms=3, color="C2", label="ω_F/ω_α")
        ratio.set_ylabel("ω_F/ω_α")
        lines = ax_m.get_lines() + ratio.get_lines()
        ax_m.legend(lines, [str(line.get_label()) for line in lines], fontsize=8)
    elif len(keys) == 2:
        fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
        x, y = _floats(columns[keys[0]]), _floats(columns[keys[1]])
        for ax, values, title in ((axes[0], speed, "flutter V̄_F"), (axes[1], mach, "flutter Mach")):
            keep = np.isfinite(values)
            if keep.sum() >= 3 and np.ptp(x[keep]) > 0 and np.ptp(y[keep]) > 0:
                filled = ax.tricontourf(x[keep], y[keep], values[keep], levels=14)
                fig.colorbar(filled, ax=ax)
            ax.plot(x[keep], y[keep], "k.", ms=2)
            ax.plot(x[~keep], y[~keep], "rx", ms=4, label="no flutter / failed")
            ax.set(xlabel=_label(study, keys[0]), ylabel=_label(study, keys[1]), title=title)
    else:
        fig, axes = plt.subplots(1, len(keys), figsize=(4 * len(keys), 4), squeeze=False)
        for ax, key in zip(axes[0], keys, strict=True):
            ax.plot(_floats(columns[key]), speed, ".", ms=3)
            ax.set(xlabel=_label(study, key), ylabel="V̄_F")
    fig.suptitle(f"study of {study['name']}")
    fig.tight_layout()
    fig.savefig(Path(path), dpi=110, format="png")
    plt.close(fig)
