"""The Python API: what ``import aeroscale`` offers (docs/api.md).

Each function is what a command does, without its files and terminal output: the same loader,
the same engine, the same errors (:mod:`aeroscale.errors`; the CLI maps them to exit codes).

>>> import aeroscale
>>> case = aeroscale.load("cases/textbook/hodges_pierce.toml")
>>> results = aeroscale.run(case)
>>> flutter = results.open_loop.flutter
>>> round(flutter.speed, 2), round(flutter.frequency_ratio, 2)  # V̄_F = V/(b ω_α), ω/ω_α
(2.19, 0.65)
>>> round(flutter.speed_si)  # m/s (b = 1 m, ω_α = 100 rad/s)
219
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from aeroscale.errors import ScalingError, UsageError

if TYPE_CHECKING:  # the types only; each function imports what it runs on first use
    from aeroscale.case.model import Case
    from aeroscale.registry import Registry
    from aeroscale.results import Results
    from aeroscale.scaling.design import Design
    from aeroscale.scaling.options import ScalingOptions
    from aeroscale.scaling.rules import Rule
    from aeroscale.scaling.similarity import Similarity
    from aeroscale.study.result import Study

__all__ = ["design", "load", "report", "run", "scale", "similarity", "sweep"]


def load(source: str | os.PathLike[str], *, set: Mapping[str, Any] | None = None) -> Case:
    """Load and validate a case, as ``aeroscale check`` does.

    Parameters
    ----------
    source : str or path
        A case file, or case-file text: a ``str`` holding a line break is text (its
        ``extends`` is relative to the working folder), any other ``str`` or path a file.
    set : mapping, optional
        Dotted key → value, applied after every file of the ``extends`` chain: the ``--set``
        layer (:meth:`Case.modify`); a problem it causes names ``--set KEY=VALUE``.

    Returns
    -------
    Case
        Validated and immutable; ``case.modify({...})`` makes a changed copy.

    Raises
    ------
    CaseError
        With every problem (``.problems``), each at its ``file:line`` or the ``--set`` that
        set it.
    PluginError
        If a provider the case names failed to load.

    Examples
    --------
    >>> import aeroscale
    >>> case = aeroscale.load("cases/textbook/hodges_pierce.toml", set={"section.mass_ratio": 30})
    >>> case.section.mass_ratio
    30.0
    >>> try:
    ...     aeroscale.load("cases/textbook/hodges_pierce.toml", set={"section.mas_ratio": 30})
    ... except aeroscale.CaseError as error:
    ...     print(error.problems[0].format())
    --set section.mas_ratio=30: [section] mas_ratio: unknown key (did you mean 'mass_ratio'?)
    """
    from aeroscale.case.load import load_case, load_case_text
    from aeroscale.case.modifier import modifier_of

    if set is not None and not isinstance(set, Mapping):
        raise UsageError(
            f"aeroscale.load: set= expects a mapping of dotted keys to values, got {set!r} "
            '(e.g. {"section.mass_ratio": 30})'
        )
    modifiers = [modifier_of(key, value) for key, value in (set or {}).items()]
    if isinstance(source, str) and "\n" in source:
        return load_case_text(source, "<case>", None, modifiers=modifiers)
    if not isinstance(source, str | os.PathLike):
        raise UsageError(f"aeroscale.load: expected a path or case-file text, got {source!r}")
    return load_case(Path(source), modifiers=modifiers)


def run(case: Case, *, record: str | os.PathLike[str] | None = None) -> Results:
    """Run everything the case declares, as ``aeroscale run`` does (no files written).

    Parameters
    ----------
    case : Case
        From :func:`load`.
    record : path, optional
        Also write a Rerun recording of the results there (``.rrd``; written whole or not at
        all).

    Returns
    -------
    Results
        Typed: ``results.open_loop.flutter.speed`` (V̄), ``.speed_si`` (m/s),
        ``results.closed_loop[i].max_real_part``, ``results.simulations[j].peak...``;
        ``results.to_json()`` is the results document of ``results.json``.

    Raises
    ------
    AnalysisError
        If the analysis could not be carried out (e.g. no flutter to scale closed-loop speeds
        by).
    PluginError
        If a provider failed.
    """
    from aeroscale.case.model import Case
    from aeroscale.engine import run as run_case

    if not isinstance(case, Case):
        raise UsageError(f"aeroscale.run: expected a Case (aeroscale.load), got {case!r}")
    results = run_case(case)
    if record is not None:
        _record(results, Path(record))
    return results


def _record(results: Results, path: Path) -> None:
    from aeroscale.output_folder import write_atomically
    from aeroscale.plugins import default_registry
    from aeroscale.providers import RecorderProvider
    from aeroscale.run_output import recorder_call

    try:
        provider = default_registry().get("recorder", "rerun").provider
    except KeyError:
        raise UsageError("record=: no 'rerun' recorder is installed") from None
    assert issubclass(provider, RecorderProvider)
    with recorder_call(provider):
        recorder = provider()

    def record(temporary: Path) -> None:
        with recorder_call(recorder):
            recorder.record(results, temporary)

    write_atomically(path, record, "")


def sweep(
    case: Case,
    vary: Mapping[str, str | Sequence[float]] | None = None,
    *,
    sample: str | None = None,
    seed: int | None = None,
    jobs: int = 1,
    scheduler: str | None = None,
    folder: str | os.PathLike[str] | None = None,
) -> Study:
    """A parameter study of ``case``, as ``aeroscale sweep`` runs it.

    Parameters
    ----------
    case : Case
        The base case (its modifiers, if any, stay under each variant's).
    vary : mapping
        Dotted key → range, as ``--vary KEY=SPEC`` takes it (``"10:50:5"``,
        ``"log:0.1:10:5"``, ``"20,30,40"``; docs/studies.md) or a list of numbers; merged
        with the case's own ``[study] vary``.
    sample : str, optional
        ``"lhs:N"`` or ``"sobol:N"`` instead of the full grid.
    seed : int, optional
        Of the sample.
    jobs : int
        Worker processes (1: in this process).
    scheduler : str, optional
        A Dask scheduler address, ``tcp://HOST:PORT`` (the ``[dask]`` extra).
    folder : path, optional
        An output folder, as ``aeroscale sweep -o FOLDER``: ``study.csv``, ``study.parquet``
        and the cache of computed variants are written there (docs/studies.md), so a study
        run again in the same folder computes only the variants not cached yet. Without it,
        nothing is written and every variant is computed.

    Returns
    -------
    Study
        ``study.table`` (the columns of ``study.csv``), ``study.to_pandas()``.

    Raises
    ------
    UsageError
        For a key or range that cannot be varied (naming it as ``--vary KEY=SPEC``), or a
        ``folder`` that is not new, empty or an earlier output folder.

    Examples
    --------
    >>> import aeroscale
    >>> case = aeroscale.load("cases/textbook/hodges_pierce.toml")
    >>> study = aeroscale.sweep(case, {"section.mass_ratio": [10, 20, 40]})
    >>> [round(v, 2) for v in study.table["flutter_speed"]]
    [1.64, 2.19, 2.99]
    """
    from aeroscale.case.model import Case
    from aeroscale.study.executors import executor
    from aeroscale.study.plan import case_plan, option_entry
    from aeroscale.study.result import Study
    from aeroscale.study.runner import StudyRun
    from aeroscale.study.variant import VariantLoader

    if not isinstance(case, Case):
        raise UsageError(f"aeroscale.sweep: expected a Case (aeroscale.load), got {case!r}")
    loader = VariantLoader(case)
    options = [option_entry(f"{key}={_spec(spec)}") for key, spec in (vary or {}).items()]
    plan = case_plan(case, options, sample, seed, sample_option=lambda text: f"sample={text!r}")
    if folder is None:
        table = StudyRun(plan, loader).run(executor(jobs, scheduler))
    else:
        from aeroscale.study.study_folder import sweep_in_folder

        table = sweep_in_folder(
            Path(folder), plan, loader, lambda: executor(jobs, scheduler, len(plan.points))
        ).table
    return Study(case.name, plan.names, table, plan.is_grid)


def _spec(spec: str | Sequence[float]) -> str:
    if isinstance(spec, str):
        return spec
    return ",".join(repr(float(v)) for v in spec)


def scale(
    case: Case,
    *,
    length: str | float,
    preset: str | None = "mach",
    velocity: str | float | None = None,
    density: str | float | None = None,
    gas: str | None = None,
    damping: str = "kept",
    name: str | None = None,
) -> Case:
    """A scaled model of ``case``, as ``aeroscale scale`` derives it (docs/scaling.md).

    Parameters
    ----------
    case : Case
        The full-scale case. Loaded from a file without modifiers, the model extends that
        file (``model.to_toml()`` or the command's file); modified (:meth:`Case.modify`,
        ``set=``) or loaded from text, the model extends its resolved document
        (``case.to_toml()``), held in memory.
    length : str or float
        Model : full scale, ``"1:6"`` or ``1/6``.
    preset : str, optional
        ``"mach"``, ``"geometric"``, ``"froude"``, ``"heavy-gas"``, or ``None`` with explicit
        ``velocity`` and ``density`` factors.
    velocity, density, gas, damping, name
        As the command's options.

    Returns
    -------
    Case
        The model; ``model.to_toml()`` is its resolved case, and
        ``aeroscale.similarity(case, model)`` compares the two.

    Raises
    ------
    UsageError
        For factors the rule cannot honour.
    """
    from aeroscale.case.chain import parse_layer
    from aeroscale.case.load import Source, load_case_text
    from aeroscale.errors import ScalingError
    from aeroscale.plugins import default_registry
    from aeroscale.scaling.derive import scaled_case_text
    from aeroscale.scaling.options import ScalingOptions

    texts = {
        k: None if v is None else str(v)
        for k, v in [("length", length), ("velocity", velocity), ("density", density)]
    }
    options = ScalingOptions(preset, **texts, gas=gas, damping=damping)
    registry = default_registry()
    rule = _scaling_rule(options, case, registry)
    model_name = name or options.model_name(case.name)
    # a case as written in a file is extended by path; a modified or text case by its
    # resolved document, held in memory (the model then has no file of its own)
    in_memory = case.path is None or case.source is None or bool(case.source.modifiers)
    full_label = f"<full scale {case.name!r}, resolved>"
    full_path = case.path if case.path is not None else Path(f"{case.name}.toml")
    beside = (case.path.parent if case.path is not None else Path.cwd()) / f"{model_name}.toml"
    try:
        text = scaled_case_text(
            full_path,
            rule,
            preset,
            scaling_table=options.table(),
            output_path=beside,
            name=model_name,
            description=options.description(case.name),
            damping=damping,
            full=case,
            extends=full_label if in_memory else None,
        )
    except ScalingError as exc:
        raise UsageError(f"length={options.length!r}: {exc} ({exc.hint})") from None
    if not in_memory:
        return load_case_text(text, f"<scaled model of {full_path}>", beside.resolve(), registry)
    label = f"<scaled model of {case.name!r}>"
    layers = (parse_layer(text, label), parse_layer(case.to_toml(), full_label))
    return Source(layers, None, registry=registry).load()


def _scaling_rule(options: ScalingOptions, case: Case, registry: Registry) -> Rule:
    """The options' rule for ``case``; a bad option is a UsageError naming it (``key='...'``)."""
    from aeroscale.scaling.derive import DAMPING_CHOICES

    if options.damping not in DAMPING_CHOICES:
        raise UsageError(
            f"damping={options.damping!r}: expected one of {', '.join(DAMPING_CHOICES)}"
        )
    texts = options.factor_texts()
    try:
        options.factors()
    except ScalingError as exc:
        raise UsageError(f"{exc.key}={texts[exc.key or 'length']!r}: {exc} ({exc.hint})") from None
    try:
        return options.rule(case.scales, registry)
    except ScalingError as exc:
        given = {"preset": options.preset, "gas": options.gas, **texts}
        key = exc.key if exc.key in given else "preset"
        hint = f" ({exc.hint})" if exc.hint else ""
        raise UsageError(f"{key}={given[key]!r}: {exc}{hint}") from None


def similarity(
    full: Case, model: Case, *, rtol: float | None = None, attribution: bool = True
) -> Similarity:
    """Run a full-scale case and its model and compare them output by output, as
    ``aeroscale similarity FULL MODEL`` does (docs/similarity.md).

    Parameters
    ----------
    full, model : Case
    rtol : float, optional
        Relative tolerance of ``held`` (default 1e-6).
    attribution : bool
        Also restore each broken Π group in the model and attribute the discrepancies.

    Returns
    -------
    Similarity
        ``groups`` (the ledger), ``outputs`` (``full``, ``model_at_full_scale``,
        ``relative_error``, ``held``), ``attribution``; ``to_json()`` is
        ``similarity.json``.

    Raises
    ------
    CaseError
        If the two differ in structure.
    """
    from aeroscale.scaling.similarity import HELD_RTOL
    from aeroscale.scaling.solutions import compare_cases

    tolerance = HELD_RTOL if rtol is None else float(rtol)
    if not (tolerance > 0.0 and tolerance < float("inf")):
        raise UsageError(f"rtol={rtol!r}: give a positive relative tolerance (e.g. 1e-6)")
    return compare_cases(full, model, rtol=tolerance, attribution=attribution)


def design(
    full: Case,
    facility: str | os.PathLike[str],
    *,
    objective: str = "maximize:reynolds_number",
    keep: str | Sequence[str] | None = None,
    allow_broken: str | Sequence[str] | None = None,
    outputs: str | None = None,
    at: float | None = None,
    pareto: str | None = None,
    jobs: int = 1,
    scheduler: str | None = None,
    name: str | None = None,
    model_path: str | os.PathLike[str] | None = None,
) -> Design:
    """The wind-tunnel model of ``full`` for a facility, as ``aeroscale design`` chooses it
    (docs/design.md): gas, pressure, temperature, length, velocity, actuator.

    Parameters
    ----------
    full : Case
        The full-scale case, loaded from its file without modifiers (the model ``extends``
        that file).
    facility : path
        The facility file (``[facility]``, docs/design.md §2).
    objective, keep, allow_broken, outputs, at, pareto, jobs, scheduler, name
        As the command's options (``objective="minimize:error:flutter_speed"``,
        ``keep=["froude_number"]``, ``allow_broken=["actuator.max_rate"]``).
    model_path : path, optional
        Where the model will be written (the ``extends`` path of ``design.model_text`` is
        relative to it; default: ``model.toml`` beside the full-scale case).

    Returns
    -------
    Design
        ``candidate`` (gas state, factors, actuator, design quantities), ``value`` of the
        objective, ``active`` constraints with sensitivities, ``model_text`` (MODEL.toml) and
        ``to_json()`` (``design.json``). Nothing is written.

    Raises
    ------
    UsageError
        For an option the design cannot use (named as its keyword), or a case held in memory.
    CaseError
        For a facility file with a problem, or a design that cannot be built (the binding
        limits named).
    """
    from aeroscale.case.model import Case
    from aeroscale.scaling.design import DesignError
    from aeroscale.scaling.design_case import DesignOptionError, case_error, design_case, request
    from aeroscale.scaling.facility import load_facility

    if not isinstance(full, Case):
        raise UsageError(f"aeroscale.design: expected a Case (aeroscale.load), got {full!r}")
    if full.path is None or full.source is None or full.source.modifiers:
        raise UsageError(
            "aeroscale.design: the model extends the full-scale case's file, so load it from "
            "its file without modifiers (aeroscale.load(path))"
        )
    try:
        options = request(
            objective=objective,
            pareto=pareto,
            at=at,
            keep=keep,
            allow_broken=allow_broken,
            outputs=outputs,
            jobs=jobs,
            scheduler=scheduler,
            name=name,
        )
        target = Path(model_path) if model_path is not None else full.path.with_name("model.toml")
        return design_case(full.path, full, load_facility(Path(facility)), options, output=target)
    except DesignOptionError as exc:
        raise UsageError(exc.spelled(f"{exc.option.replace('-', '_')}=")) from None
    except DesignError as exc:
        raise case_error(exc, full.path, Path(facility)) from None


def report(source: Results | str | os.PathLike[str], path: str | os.PathLike[str]) -> Path:
    """Write the HTML report (docs/report.md) of results in memory, or of a run, study or
    similarity folder, to ``path`` (written whole or not at all); returns ``path``.

    Raises
    ------
    UsageError
        If ``path`` is a folder, an existing file that is not a report (a case file, a
        results file, a user's own file: never replaced), or cannot be written; or the
        folder is not an aeroscale output folder.
    """
    from aeroscale.report.page import write_report

    return write_report(source, path)
