"""Command-line interface. This module is the one place where errors become messages and exit
codes: :func:`main` for a command, :func:`each_case` for each case of a command that takes
several; the commands themselves stay thin."""

from __future__ import annotations

import os
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from aeroscale.errors import (
    EXIT_INTERRUPTED,
    EXIT_OK,
    EXIT_TERMINATED,
    EXIT_USAGE,
    AeroscaleError,
    CaseError,
    error_lines,
)


def report(error: AeroscaleError, case: str | None = None) -> None:
    """Print an aeroscale error for a user: one line per problem, no traceback.

    ``case`` names the case file when a command handles several.
    """
    lines = error_lines(error)
    if isinstance(error, CaseError):
        for line in lines:
            print(line, file=sys.stderr)
        count = len(error.problems)
        where = f"in {case}" if case else "in the case"
        print(
            f"aeroscale: {count} problem{'s' * (count != 1)} {where}; nothing was run",
            file=sys.stderr,
        )
    else:
        prefix = f"aeroscale: {case}: " if case else "aeroscale: "
        print(prefix + lines[0], file=sys.stderr)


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
    messages = error_lines(error, labelled=False)
    return {"exit_code": error.exit_code, "kind": type(error).__name__, "messages": messages}


class Terminated(BaseException):
    """SIGTERM or SIGINT, raised in the main thread so that every ``finally`` and cleanup
    runs (staging folders removed, the output lock released). Not a KeyboardInterrupt:
    typer would turn that into a silent exit status."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum


def _terminate(signum: int, frame: object) -> None:
    raise Terminated(signum)


def main(argv: Sequence[str] | None = None) -> None:
    """Entry point of the ``aeroscale`` console script.

    Exit codes (``aeroscale.errors``): 0 ok, 1 analysis failed, 2 invalid case, 3 plugin
    failed, 4 usage (including an output folder that may not be written or is locked by
    another run), 130 interrupted (SIGINT), 143 terminated (SIGTERM). An interrupted or
    terminated run keeps nothing half-written.
    """
    import signal
    import threading

    previous = {}
    if threading.current_thread() is threading.main_thread():
        for signum in (signal.SIGTERM, signal.SIGINT):
            previous[signum] = signal.signal(signum, _terminate)
    # pydantic looks for plugins of its own (a scan of every installed distribution's entry
    # points) when it builds its first model; a command's case models use none, and the
    # registry's scan for aeroscale's plugins is the one a command needs. A user's own
    # setting is kept.
    plugins = os.environ.get(_PYDANTIC_PLUGINS)
    os.environ.setdefault(_PYDANTIC_PLUGINS, "__all__")
    try:
        code = _main(argv)
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)
        if plugins is None:
            os.environ.pop(_PYDANTIC_PLUGINS, None)
    sys.exit(code)


#: The environment variable that turns pydantic's plugin lookup off ("__all__").
_PYDANTIC_PLUGINS = "PYDANTIC_DISABLE_PLUGINS"


def _main(argv: Sequence[str] | None) -> int:
    import signal

    _degrade_unencodable_output()
    import typer
    from typer._click.exceptions import ClickException
    from typer._click.exceptions import UsageError as ClickUsageError
    from typer.exceptions import Abort, Exit

    from aeroscale.cli.app import app

    command = typer.main.get_command(app)
    args = list(sys.argv[1:] if argv is None else argv)
    not_utf8 = [arg for arg in args if not _is_utf8(arg)]
    if not_utf8:
        shown = not_utf8[0].encode("utf-8", "surrogateescape").decode("ascii", "backslashreplace")
        print(
            f"aeroscale: the argument '{shown}' is not valid UTF-8: aeroscale's files (JSON, "
            "TOML, HTML, Parquet, recordings) hold their paths and names as UTF-8; rename the "
            "file or folder, or choose another name",
            file=sys.stderr,
        )
        return EXIT_USAGE
    try:
        result = command.main(args=args, prog_name="aeroscale", standalone_mode=False)
        code = result if isinstance(result, int) else EXIT_OK
    except ClickUsageError as exc:
        exc.show()
        code = EXIT_USAGE
    except ClickException as exc:
        exc.show()
        code = EXIT_USAGE
    except Exit as exc:
        code = int(getattr(exc, "exit_code", EXIT_OK) or 0)
    except (Abort, KeyboardInterrupt):  # outside a command (see app._Command.invoke)
        print("aeroscale: interrupted", file=sys.stderr)
        code = EXIT_INTERRUPTED
    except Terminated as exc:
        interrupted = exc.signum == signal.SIGINT
        print(f"aeroscale: {'interrupted' if interrupted else 'terminated'}", file=sys.stderr)
        code = EXIT_INTERRUPTED if interrupted else EXIT_TERMINATED
    except AeroscaleError as exc:
        report(exc)
        code = exc.exit_code
    return code


def _is_utf8(arg: str) -> bool:
    """An argument Python decoded without surrogates (bytes that are not UTF-8 become
    lone surrogates under the filesystem encoding's surrogateescape)."""
    try:
        arg.encode("utf-8")
    except UnicodeEncodeError:
        return False
    return True


def _degrade_unencodable_output() -> None:
    """Under an encoding that cannot show V̄, ω or °, (``PYTHONIOENCODING=ascii``, a C
    locale), print replacement characters instead of failing with UnicodeEncodeError."""
    for stream in (sys.stdout, sys.stderr):
        reconfigure = getattr(stream, "reconfigure", None)
        if reconfigure is not None and getattr(stream, "errors", "strict") == "strict":
            try:
                reconfigure(errors="backslashreplace")
            except (ValueError, OSError):  # pragma: no cover - a closed or detached stream
                pass
