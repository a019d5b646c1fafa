"""Shared fixtures."""

from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
CASES = ROOT / "cases"
#: The paper's cases as the full single files they were before `extends` (for text edits).
FULL_CASES = ROOT / "tests" / "fixtures" / "presente2001_full"


@pytest.fixture(scope="session")
def registry():
    from aeroscale.plugins import default_registry

    return default_registry()


@pytest.fixture(scope="session")
def textbook_case():
    from aeroscale.case.load import load_case

    return load_case(CASES / "textbook" / "hodges_pierce.toml")


@pytest.fixture(scope="session")
def incompressible_case():
    from aeroscale.case.load import load_case

    return load_case(CASES / "presente2001" / "incompressible.toml")


def run_cli(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    """``aeroscale ARGV`` in process: (exit code, stdout, stderr)."""
    from aeroscale.cli import main

    with pytest.raises(SystemExit) as exit_info:
        main(argv)
    out, err = capsys.readouterr()
    code = exit_info.value.code
    return (code if isinstance(code, int) else 1), out, err
