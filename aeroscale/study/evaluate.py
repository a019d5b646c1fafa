"""One variant's analysis as a row of named numbers (runs in a worker; no I/O).

Column names (documented in ``docs/studies.md``), all from the results document of
docs/architecture.md §5:

* ``flutter_speed`` (V̄_F), ``flutter_frequency_ratio`` (ω_F/ω_α), ``flutter_mach``,
  ``flutter_speed_si`` (m/s), ``divergence_speed`` (V̄_D), ``divergence_mach`` — empty when not
  found in the searched interval;
* with a controller, per closed-loop speed ratio r (written with ``%g``):
  ``closed_loop@r.max_real_part`` and ``closed_loop@r.stable``;
* per simulation NAME and speed ratio r: ``NAME@r.peak_plunge``, ``.peak_pitch`` (rad),
  ``.peak_flap`` (rad), ``.peak_flap_rate`` (rad/s), ``.peak_hinge_moment`` (N·m/m),
  ``.average_power`` (W/m), ``.saturated``;

then ``notes`` (the run's notes, joined by ``"; "``), ``status`` and ``error``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from aeroscale.case.model import Case
from aeroscale.errors import EXIT_ANALYSIS, AeroscaleError, AnalysisError, CaseError

#: Outputs every row has (empty when not found), in this order.
OPEN_LOOP_COLUMNS = (
    "flutter_speed",
    "flutter_frequency_ratio",
    "flutter_mach",
    "flutter_speed_si",
    "divergence_speed",
    "divergence_mach",
)
CLOSED_LOOP_FIGURES = ("max_real_part", "stable")
SIMULATION_FIGURES = (
    "peak_plunge",
    "peak_pitch",
    "peak_flap",
    "peak_flap_rate",
    "peak_hinge_moment",
    "average_power",
    "saturated",
)

#: A row's status: computed, the variant is not a valid case, or its analysis failed.
OK, INVALID, FAILED = "ok", "invalid", "failed"

#: Bumped when the columns or their meaning change, so cached rows of an older layout are
#: not reused.
ROW_FORMAT = 2

Value = float | bool | None


@dataclass(frozen=True)
class Outcome:
    """What one variant produced.

    Attributes
    ----------
    status : str
        ``"ok"``, ``"invalid"`` or ``"failed"``.
    outputs : dict
        Column name → number, bool or ``None``.
    error : str or None
        The one-line message the CLI would print for this variant alone.
    exit_code : int
        The exit code ``aeroscale run`` would give this variant.
    notes : tuple of str
        The run's notes (e.g. "flutter: no subsonic matched point ...").
    cacheable : bool
        The same resolved variant always gives this outcome: a result, an invalid case or a
        failed analysis; not a plugin failure or an unexpected error, which may be transient.
    """

    status: str
    outputs: dict[str, Value] = field(default_factory=dict)
    error: str | None = None
    exit_code: int = 0
    notes: tuple[str, ...] = ()
    cacheable: bool = True


def error_outcome(error: AeroscaleError) -> Outcome:
    """The outcome of a variant that raised ``error``."""
    status = INVALID if isinstance(error, CaseError) else FAILED
    return Outcome(
        status,
        error=one_line(error),
        exit_code=error.exit_code,
        cacheable=isinstance(error, CaseError | AnalysisError),
    )


def one_line(error: AeroscaleError) -> str:
    """An error as the CLI prints it, on one line."""
    if isinstance(error, CaseError):
        return "; ".join(p.format() for p in error.problems)
    if isinstance(error, AnalysisError):
        return f"analysis failed: {error}"
    return str(error)


def evaluate(case: Case) -> Outcome:
    """Run ``case`` and pick its row's figures; an error becomes the row's status (only an
    interrupt escapes)."""
    from aeroscale.engine import run

    try:
        document = run(case).to_json()
    except AeroscaleError as error:
        return error_outcome(error)
    except Exception as error:  # a bug in one variant must not lose the rest of a study
        message = f"internal error: {type(error).__name__}: {error}"
        return Outcome(FAILED, error=message, exit_code=EXIT_ANALYSIS, cacheable=False)
    return Outcome(OK, outputs=row_outputs(document), notes=tuple(document.get("notes", ())))


def row_outputs(document: dict[str, Any]) -> dict[str, Value]:
    """The study columns of one results document (docs/architecture.md §5)."""
    open_loop = document["open_loop"]
    flutter = open_loop.get("flutter") or {}
    divergence = open_loop.get("divergence") or {}
    out: dict[str, Value] = {
        "flutter_speed": flutter.get("speed"),
        "flutter_frequency_ratio": flutter.get("frequency_ratio"),
        "flutter_mach": flutter.get("mach"),
        "flutter_speed_si": flutter.get("speed_si"),
        "divergence_speed": divergence.get("speed"),
        "divergence_mach": divergence.get("mach"),
    }
    for row in document.get("closed_loop", []):
        prefix = f"closed_loop@{row['speed_ratio']:g}"
        for name in CLOSED_LOOP_FIGURES:
            out[f"{prefix}.{name}"] = row.get(name)
    for simulation in document.get("simulations", []):
        ratio = simulation.get("speed_ratio")
        prefix = f"{simulation['name']}@{ratio:g}" if ratio is not None else simulation["name"]
        for name in SIMULATION_FIGURES:
            out[f"{prefix}.{name}"] = simulation.get(name)
    return out
