"""Command-line interface. This module is the one place where errors become messages and exit
codes: :func:`main` for a command, :func:`each_case` for each case of a command that takes
several; the commands themselves stay thin."""

from __future__ import annotations

import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from aeroscale.errors import (
    EXIT_ANALYSIS,
    EXIT_INTERRUPTED,
    EXIT_OK,
    EXIT_USAGE,
    AeroscaleError,
    AnalysisError,
    CaseError,
)


def report(error: AeroscaleError, case: str | None = None) -> None:
    """Print an aeroscale error for a user: one line per problem, no traceback.

    ``case`` names the case file when a command handles several.
    """
    prefix = f"aeroscale: {case}: " if case else "aeroscale: "
    if isinstance(error, CaseError):
        for problem in error.problems:
            print(problem.format(), file=sys.stderr)
        count = len(error.problems)
        where = f"in {case}" if case else "in the case"
        print(
            f"aeroscale: {count} problem{'s' * (count != 1)} {where}; nothing was run",
            file=sys.stderr,
        )
    elif isinstance(error, AnalysisError):
        print(f"{prefix}analysis failed: {error}", file=sys.stderr)
    else:
        print(f"{prefix}{error}", file=sys.stderr)


@dataclass(frozen=True)
class Outcome:
    """What one case of a several-case command gave: its value, or the error it raised."""

    path: Path
    value: Any = None
    error: AeroscaleError | None = None

    @property
    def exit_code(self) -> int:
        return EXIT_OK if self.error is None else self.error.exit_code


def each_case(
    paths: Sequence[Path], action: Callable[[Path], Any], *, several: bool | None = None
) -> tuple[list[Outcome], int]:
    """Apply ``action`` to every case; one failing case does not stop the others.

    Each error is reported here, as :func:`main` reports one (with several cases, the case's
    file is named in its last line). Returns the outcomes in order and the worst (highest)
    exit code. Ctrl-C stops all of them.
    """
    several = len(paths) > 1 if several is None else several
    outcomes: list[Outcome] = []
    for path in paths:
        try:
            outcomes.append(Outcome(path, value=action(path)))
        except AeroscaleError as exc:
            report(exc, str(path) if several else None)
            outcomes.append(Outcome(path, error=exc))
    failed = [o for o in outcomes if o.error is not None]
    if several and failed:
        names = ", ".join(f"{o.path} (exit {o.exit_code})" for o in failed)
        print(f"aeroscale: {len(failed)} of {len(paths)} cases failed: {names}", file=sys.stderr)
    return outcomes, max((o.exit_code for o in outcomes), default=EXIT_OK)


def error_json(error: AeroscaleError) -> dict[str, Any]:
    """An error as data, for ``--json`` outputs that hold several cases."""
    if isinstance(error, CaseError):
        messages = [problem.format() for problem in error.problems]
    else:
        messages = [str(error)]
    return {"exit_code": error.exit_code, "kind": type(error).__name__, "messages": messages}


def main(argv: Sequence[str] | None = None) -> None:
    """Entry point of the ``aeroscale`` console script."""
    import typer
    from typer._click.exceptions import ClickException
    from typer._click.exceptions import UsageError as ClickUsageError
    from typer.exceptions import Abort, Exit

    from aeroscale.cli.app import app

    command = typer.main.get_command(app)
    args = list(sys.argv[1:] if argv is None else argv)
    try:
        result = command.main(args=args, prog_name="aeroscale", standalone_mode=False)
        code = result if isinstance(result, int) else EXIT_OK
        if code == EXIT_INTERRUPTED:  # typer turns Ctrl-C into this code without a word
            print("aeroscale: interrupted", file=sys.stderr)
    except ClickUsageError as exc:
        exc.show()
        code = EXIT_USAGE
    except ClickException as exc:
        exc.show()
        code = EXIT_USAGE
    except Exit as exc:
        code = int(getattr(exc, "exit_code", EXIT_OK) or 0)
    except Abort:
        print("aeroscale: interrupted", file=sys.stderr)
        code = EXIT_ANALYSIS
    except KeyboardInterrupt:
        print("aeroscale: interrupted", file=sys.stderr)
        code = EXIT_ANALYSIS
    except AeroscaleError as exc:
        report(exc)
        code = exc.exit_code
    sys.exit(code)
