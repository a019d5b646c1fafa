"""Shared pieces of the Rerun writer: timelines, colours, entity names, bulk logging.

Imports ``rerun``: only :mod:`aeroscale_rerun._writer`, :mod:`aeroscale_rerun._extras`,
:mod:`aeroscale_rerun._simulations` and :mod:`aeroscale_rerun._study` may import this module,
and only from inside ``RerunRecorder.record`` or ``RerunRecorder.record_study``.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import rerun as rr
import rerun.blueprint as rrb
from numpy.typing import ArrayLike, NDArray

#: V̄ of a sweep. Rerun has no dimensionless float timeline: V̄ is stored as a duration, so the
#: viewer shows V̄ = 2.45 as "2.45s".
SPEED = "speed"
#: Index of the sweep point (0, 1, …), to step through a sweep one speed at a time.
SWEEP_STEP = "sweep_step"
#: Reduced frequency k = ωb/V of the RFA fit (stored as a duration, like ``speed``).
REDUCED_FREQUENCY = "reduced_frequency"
#: Nondimensional time t̄ = ω_α t of the simulations (stored as a duration).
T_BAR = "t_bar"
#: Dimensional time t = t̄/ω_α in seconds.
TIME_S = "time_s"
#: Step of an iteration (matched-point iterations).
ITERATION = "iteration"
#: Row index of generic numeric extras.
INDEX = "index"

#: Load rows {−C_l, 2C_m, 2C_h} and motion columns {ξ, α, β} of Q (Eq. 1).
LOAD_LABELS = ("−C_l", "2C_m", "2C_h")
DOF_LABELS = ("ξ", "α", "β")

#: Matplotlib's ``tab20`` colours, darker shade first.
PALETTE = np.array(
    [
        (31, 119, 180),
        (255, 127, 14),
        (44, 160, 44),
        (214, 39, 40),
        (148, 103, 189),
        (140, 86, 75),
        (227, 119, 194),
        (127, 127, 127),
        (188, 189, 34),
        (23, 190, 207),
        (174, 199, 232),
        (255, 187, 120),
        (152, 223, 138),
        (255, 152, 150),
        (197, 176, 213),
        (196, 156, 148),
        (247, 182, 210),
        (199, 199, 199),
        (219, 219, 141),
        (158, 218, 229),
    ],
    dtype=np.uint8,
)
#: Real part, imaginary part.
RE_COLOUR, IM_COLOUR = PALETTE[0], PALETTE[1]


def colours(indices: ArrayLike) -> NDArray[np.uint8]:
    """RGB colours, shape (len(indices), 3), cycling through :data:`PALETTE`."""
    return np.asarray(PALETTE[np.asarray(indices, dtype=int) % len(PALETTE)])


def slug(name: object) -> str:
    """A safe entity-path part: letters, digits, ``_``, ``-`` and ``.`` only."""
    text = re.sub(r"[^A-Za-z0-9_.\-]+", "_", str(name)).strip("_")
    return text or "unnamed"


def unique_slugs(names: Sequence[object]) -> list[str]:
    """:func:`slug` of each name, made unique by appending ``_2``, ``_3``, … to repeats."""
    seen: dict[str, int] = {}
    out: list[str] = []
    for name in names:
        base = slug(name)
        seen[base] = seen.get(base, 0) + 1
        out.append(base if seen[base] == 1 else f"{base}_{seen[base]}")
    return out


def element(i: int, j: int) -> str:
    """Entity name of Q's element (i, j), 1-based as in the paper: ``Q12``."""
    return f"Q{i + 1}{j + 1}"


def element_label(i: int, j: int) -> str:
    """Human label of Q's element (i, j): ``2C_m per ξ``."""
    load = LOAD_LABELS[i] if i < len(LOAD_LABELS) else f"load {i + 1}"
    dof = DOF_LABELS[j] if j < len(DOF_LABELS) else f"q{j + 1}"
    return f"{load} per {dof}"


def duration_index(timeline: str, values: ArrayLike) -> rr.TimeColumn:
    """A duration timeline column holding a float abscissa (V̄, k, t̄ or seconds)."""
    return rr.TimeColumn(timeline, duration=np.asarray(values, dtype=float))


def time_index(t_bar: ArrayLike, pitch_frequency: float) -> list[rr.TimeColumn]:
    """The ``t_bar`` and ``time_s`` (t = t̄/ω_α) columns of the times ``t_bar``."""
    return [
        duration_index(T_BAR, t_bar),
        duration_index(TIME_S, np.asarray(t_bar) / pitch_frequency),
    ]


def send_scalars(
    rec: rr.RecordingStream,
    path: str,
    indexes: list[rr.TimeColumn],
    values: ArrayLike,
) -> None:
    """Log ``values`` (N,) or (N, n_series) as scalars against ``indexes``, in one call."""
    data = np.asarray(values, dtype=float)
    if data.ndim == 1:
        data = data[:, None]
    rec.send_columns(path, indexes=indexes, columns=rr.Scalars.columns(scalars=data))


@dataclass
class Layout:
    """Blueprint parts gathered while logging, in the order they are added.

    Attributes
    ----------
    tabs : list
        Top-level tabs (containers or views, each with a name).
    notes : list of str
        Lines for the results document (e.g. extras that were not recorded).
    """

    tabs: list[rrb.Container | rrb.View] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)


def grid(views: Sequence[rrb.Container | rrb.View], columns: int, name: str) -> rrb.Grid:
    """A named grid of ``views`` with ``columns`` columns."""
    return rrb.Grid(*views, grid_columns=max(1, columns), name=name)
