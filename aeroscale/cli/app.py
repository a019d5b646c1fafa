"""The typer application; each command lives in its own module and imports heavy code lazily."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer
from typer.core import TyperCommand


class _Command(TyperCommand):
    """A command whose usage line names a required argument plainly (``CASE``), as Unix usage
    lines do, instead of typer's ``{CASE}``."""

    def collect_usage_pieces(self, ctx: typer.Context) -> list[str]:  # type: ignore[override]
        pieces = super().collect_usage_pieces(ctx)
        return [p[1:-1] if p.startswith("{") and p.endswith("}") else p for p in pieces]


class _App(typer.Typer):
    """Every command of the app uses :class:`_Command` unless it asks for another class."""

    def command(self, *args: Any, **kwargs: Any) -> Any:
        kwargs.setdefault("cls", _Command)
        return super().command(*args, **kwargs)


app = _App(
    name="aeroscale",
    help="Aeroservoelastic analysis and aeroelastic scaling of typical wing sections.",
    add_completion=True,  # --install-completion / --show-completion for bash, zsh, fish
    context_settings={"help_option_names": ["-h", "--help"]},
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
)


def _version(value: bool) -> None:
    if value:
        from aeroscale import __version__

        print(f"aeroscale {__version__}")
        raise typer.Exit()


@app.callback()
def _main(
    version: Annotated[
        bool,
        typer.Option("--version", callback=_version, is_eager=True, help="Print the version."),
    ] = False,
) -> None:
    """Aeroservoelastic analysis and aeroelastic scaling of typical wing sections."""


CaseArgument = Annotated[
    Path, typer.Argument(help="The case file (TOML).", show_default=False, metavar="CASE")
]


@app.command()
def run(
    case: CaseArgument,
    output: Annotated[
        Path | None,
        typer.Option("--output", "-o", help="Output folder (default: runs/<case file stem>)."),
    ] = None,
    json_only: Annotated[
        bool, typer.Option("--json", help="Print the results document on stdout, nothing else.")
    ] = False,
    record: Annotated[
        bool, typer.Option("--record/--no-record", help="Write the Rerun recording.")
    ] = True,
    figures: Annotated[
        bool, typer.Option("--figures", help="Also write static PNG figures (matplotlib).")
    ] = False,
) -> None:
    """Run a case: stability, control and simulations; write results.json and a recording."""
    from aeroscale.cli.run import run_command

    run_command(case, output, json_only, record, figures)


@app.command()
def check(case: CaseArgument) -> None:
    """Validate a case and print it resolved (units normalised, defaults filled, providers)."""
    from aeroscale.cli.check import check_command

    check_command(case)


@app.command()
def plugins() -> None:
    """List every provider kind with its plugin and version, and plugins that failed."""
    from aeroscale.cli.plugins import plugins_command

    raise typer.Exit(plugins_command())


@app.command()
def schema() -> None:
    """Print the JSON Schema of case files, including installed plugins' settings."""
    from aeroscale.cli.schema import schema_command

    schema_command()


@app.command()
def view(
    recording: Annotated[
        Path, typer.Argument(help="A .rrd recording.", show_default=False, metavar="RECORDING")
    ],
) -> None:
    """Open a Rerun recording in the Rerun viewer."""
    from aeroscale.cli.view import view_command

    view_command(recording)
