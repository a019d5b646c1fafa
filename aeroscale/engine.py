"""Run what a case asks for and return :class:`~aeroscale.results.Results` (no I/O here).

The analyses themselves live in :mod:`aeroscale.analysis` (open loop, matched point, closed
loop); this module puts them in order and turns numerical failures into analysis errors
(docs/architecture.md). The public entry point is :func:`aeroscale.run`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from aeroscale.analysis.openloop import aerodynamic_extras, aeroelastic_system, open_loop
from aeroscale.case.model import Case
from aeroscale.case.resolved_toml import with_fitted_lags
from aeroscale.errors import AeroscaleError, AnalysisError
from aeroscale.providers import AerodynamicsProvider, provider_call
from aeroscale.registry import Registry
from aeroscale.results import ClosedLoopPoint, Results

if TYPE_CHECKING:
    from aeroscale.analysis.closedloop import Progress

__all__ = ["reference_aerodynamics", "run"]


def reference_aerodynamics(registry: Registry | None = None) -> AerodynamicsProvider | None:
    """The incompressible reference a Mach-dependent provider is compared with in the extras:
    the first registered aerodynamics provider that declares itself one
    (:attr:`AerodynamicsProvider.reference`), with its default settings; ``None`` if none.

    ``registry`` defaults to the process-wide one.
    """
    if registry is None:
        # Lazy: building the registry loads every plugin; only a run that reaches the
        # extras with a Mach-dependent provider needs it.
        from aeroscale.plugins import default_registry

        registry = default_registry()
    for registration in registry.registrations():
        provider = registration.provider
        if (
            issubclass(provider, AerodynamicsProvider)
            and provider.reference
            and not provider.mach_dependent
        ):
            try:
                registry.get(provider.section_name, provider.kind)
            except (KeyError, AeroscaleError):  # claimed twice: not usable
                continue
            with provider_call(provider):
                return provider()
    return None


def _no_progress(stage: str, done: int, total: int) -> None:
    return None


def _overflowed(stage: str, exc: FloatingPointError) -> AnalysisError:
    return AnalysisError(
        f"{stage} left the floating-point range ({exc})",
        "a setting is far outside its physical range; see the plausibility rules in "
        "docs/case-files.md",
    )


def run(case: Case, progress: Progress | None = None, lco_map: Any = None) -> Results:
    """Everything the case declares: open-loop stability, the ``[lco]`` analysis, then control
    and simulations.

    ``progress`` is called after each stage (open loop, closed-loop locus, each simulated
    speed) with the number of stages done and their total; it does no numerics. ``lco_map``
    runs the limit-cycle analysis's tasks (:data:`aeroscale.analysis.lco.MapTasks`; default:
    in this process).
    """
    tell = progress or _no_progress
    total = 2 + sum(len(sim.speed_ratios) for sim in case.simulations)
    tell("open-loop stability", 0, total)
    system = aeroelastic_system(case)
    # Floating-point overflow or an invalid operation is an error here, not a warning: no
    # tested case meets one (the suite turns warnings into errors), so one met means a value
    # far outside its physical range has reached the numerics; a result from it would be
    # inf or NaN. (The time loop relaxes this locally: it cuts a diverging record itself.)
    with np.errstate(over="raise", invalid="raise"):
        try:
            ol = open_loop(case, system)
        except np.linalg.LinAlgError as exc:
            raise AnalysisError(
                f"linear algebra failed during the stability analysis: {exc}",
                "check the section parameters and the speed interval",
            ) from exc
        except FloatingPointError as exc:
            raise _overflowed("the stability analysis", exc) from exc
        reference = reference_aerodynamics() if system.aerodynamics.mach_dependent else None
        extras = aerodynamic_extras(system, ol, reference)
        lco, lco_arrays = None, []
        if "lco" in case.settings:
            # Lazy: only a case with an [lco] table needs the nonlinear analyses.
            from aeroscale.analysis.lco import case_lco, serial_map

            analysis = case_lco(
                case,
                system,
                ol,
                map_tasks=lco_map or serial_map,
                progress=lambda stage, done, count: tell(f"{stage} ({done}/{count})", 1, total),
            )
            lco, lco_arrays = analysis.to_json(), analysis.arrays()
        tell("closed loop", 1, total)
        rows: list[dict[str, Any]] = []
        loci: list[Any] = []
        simulations: list[Any] = []
        notes: list[str] = []
        added: Any = None
        if case.provider("controller") is not None and case.provider("actuator") is not None:
            # Lazy: the margins, the plant and the time loops are a closed loop's alone
            # (closed_loop returns nothing without a controller and an actuator).
            from aeroscale.analysis.closedloop import closed_loop

            try:
                rows, loci, simulations, notes, added = closed_loop(case, system, ol, tell, total)
            except FloatingPointError as exc:
                raise _overflowed("the closed-loop analysis", exc) from exc
    tell("done", total, total)
    return Results(
        case_name=case.name,
        settings=with_fitted_lags(case.settings, ol.rfa.lags),
        scales=case.scales,
        open_loop=ol,
        closed_loop=[ClosedLoopPoint.from_row(row) for row in rows],
        closed_loop_flutter=None if added is None else added.flutter,
        loop_responses=[] if added is None else list(added.responses),
        closed_loop_loci=loci,
        simulations=simulations,
        extras=extras,
        notes=[*case.notes, *ol.notes, *(lco or {}).get("lco_notes", []), *notes],
        section=case.section,
        lco=lco,
        lco_arrays=lco_arrays,
    )
