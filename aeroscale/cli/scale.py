"""``aeroscale scale``: write the case file of a scaled model of a full-scale case."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from aeroscale.errors import ScalingError, UsageError

if TYPE_CHECKING:  # the types only; the command imports what it runs on first use
    from aeroscale.case.model import Case
    from aeroscale.scaling.options import ScalingOptions


def scale_command(
    full_path: Path,
    output: Path,
    length: str | None,
    preset: str | None,
    velocity: str | None,
    density: str | None,
    gas: str | None,
    damping: str,
    name: str | None,
    force: bool,
) -> None:
    from aeroscale.case.load import load_case, load_case_text
    from aeroscale.plugins import default_registry
    from aeroscale.scaling.derive import scaled_case_text
    from aeroscale.scaling.options import ScalingOptions

    options = ScalingOptions(preset, length, velocity, density, gas, damping)
    _check_options(output, options, name, force)
    full = load_case(full_path)
    _check_not_an_input(output, full.chain)
    registry = default_registry()
    try:
        rule = options.rule(full.scales, registry)
    except ScalingError as exc:
        option = f"--{exc.key}" if exc.key else "--preset"
        raise UsageError(f"{option}: {exc} ({exc.hint})") from None
    try:
        text = scaled_case_text(
            full_path,
            rule,
            preset,
            scaling_table=options.table(),
            output_path=output,
            name=name if name is not None else options.model_name(full.name),
            description=options.description(full.name),
            damping=damping,
            full=full,
        )
    except ScalingError as exc:  # a scaled value out of range: the factors are the cause
        given = " ".join(f"--{k} {v}" for k, v in options.factor_texts().items() if v is not None)
        raise UsageError(f"{given}: {exc} ({exc.hint})") from None
    # The file must load as written before it is written (nothing half-made is left behind).
    model = load_case_text(text, str(output), output.resolve(), registry)
    broken = _broken_groups(full, model)
    try:
        _write_atomically(output, text)
    except OSError as exc:  # as for run's outputs (aeroscale.run_output): the option's fault
        raise UsageError(f"-o {output}: cannot write the model: {exc.strerror}") from None
    print(f"written: {output}")
    f = rule.factors
    print(f"factors: length {f.length:.6g}, velocity {f.velocity:.6g}, density {f.density:.6g}")
    if broken:
        print(f"broken groups ({len(broken)}): " + ", ".join(broken))
    else:
        print("every Π group kept")


def _check_options(output: Path, options: ScalingOptions, name: str | None, force: bool) -> None:
    """The options that need no case: ``-o``, ``--name``, ``--damping`` and the factors."""
    from aeroscale.output_folder import check_output_file
    from aeroscale.scaling.derive import DAMPING_CHOICES
    from aeroscale.settings import printable_name

    if output.is_dir():
        raise UsageError(f"-o {output}: is a folder; name the model's .toml file")
    # A scaled model invites edits below its header, so no existing file is replaced
    # without --force (ours=None); FULL and its chain, the inputs, are refused even with
    # --force once FULL is loaded (_check_not_an_input).
    check_output_file(output, "-o", "scale", force=force)
    if not output.parent.is_dir():
        raise UsageError(f"-o {output}: the folder {output.parent} does not exist")
    if name is not None:  # the [case] name rule, reported as the option (no file exists yet)
        try:
            printable_name(name)
        except ValueError as exc:
            message, _, hint = str(exc).partition("; hint: ")
            raise UsageError(
                f"--name {name!r}: the model's [case] name {message}"
                + (f" ({hint})" if hint else "")
            ) from None
    if options.damping not in DAMPING_CHOICES:
        raise UsageError(
            f"--damping {options.damping}: expected one of {', '.join(DAMPING_CHOICES)}"
        )
    try:
        options.factors()
    except ScalingError as exc:
        text = options.factor_texts()[exc.key or "length"]
        raise UsageError(f"--{exc.key} {text}: {exc} ({exc.hint})") from None


def _check_not_an_input(output: Path, chain: Sequence[str]) -> None:
    """The model extends FULL and its bases: ``--force`` must not replace one of them."""
    target = output.resolve()
    for file in chain:
        if Path(file).resolve() == target:
            raise UsageError(
                f"-o {output}: is {'the full-scale case' if file == chain[0] else 'a base'}"
                f" {file}, which the model extends; name a new file"
            )


def _broken_groups(full: Case, model: Case) -> list[str]:
    """The Π groups the model breaks, with their ratio model / full scale."""
    from aeroscale.scaling.ledger import BROKEN, compare

    return [
        f"{row.name} (x {row.ratio:.6g})" if row.ratio is not None else row.name
        for row in compare(full, model)
        if row.status == BROKEN
    ]


def _write_atomically(path: Path, text: str) -> None:
    from aeroscale.output_folder import write_atomically

    write_atomically(path, lambda temporary: temporary.write_text(text, encoding="utf-8"), "")
