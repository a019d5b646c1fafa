"""``aeroscale check``: validate and print the resolved case."""

from __future__ import annotations

import sys
from pathlib import Path

from aeroscale.case.load import load_case
from aeroscale.case.render import render_resolved


def check_command(path: Path) -> None:
    case = load_case(path)
    print(render_resolved(case), end="")
    for note in case.notes:
        print(f"note: {note}", file=sys.stderr)
