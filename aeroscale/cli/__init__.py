"""Command-line interface. :func:`main` is the one place where errors become messages and
exit codes; the commands themselves stay thin."""

from __future__ import annotations

import sys
from collections.abc import Sequence

from aeroscale.errors import (
    EXIT_ANALYSIS,
    EXIT_INTERRUPTED,
    EXIT_OK,
    EXIT_USAGE,
    AeroscaleError,
    AnalysisError,
    CaseError,
)


def report(error: AeroscaleError) -> None:
    """Print an aeroscale error for a user: one line per problem, no traceback."""
    if isinstance(error, CaseError):
        for problem in error.problems:
            print(problem.format(), file=sys.stderr)
        count = len(error.problems)
        print(
            f"aeroscale: {count} problem{'s' * (count != 1)} in the case; nothing was run",
            file=sys.stderr,
        )
    elif isinstance(error, AnalysisError):
        print(f"aeroscale: analysis failed: {error}", file=sys.stderr)
    else:
        print(f"aeroscale: {error}", file=sys.stderr)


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
