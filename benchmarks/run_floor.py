"""Where ``aeroscale run CASE --json --no-record`` spends its CPU, item by item: what it pays
before its first numeric line (the floor), the numerics, and the writing.

Each repetition is a fresh interpreter that imports the run path's libraries one group at a
time in the order the run needs them, then runs the command itself (``aeroscale.cli.main``)
with its stages timed from inside: typer's parsing (up to ``run_command``), loading and
validating the case, the numerics (``aeroscale.engine.run``) and the rest (writing the folder
and printing the JSON). Items are CPU seconds (``time.process_time``) of that process; an
import already paid by an earlier item is not paid again, so the items add up to the run
(less the interpreter's own start, measured apart as ``python -c pass`` whole-process).
The medians over the repetitions are printed.

Run::

    .venv/bin/python benchmarks/run_floor.py [-n 7] [CASE]

(default CASE: cases/presente2001/full_scale.toml). Set ``OPENBLAS_NUM_THREADS`` as for the
whole-process comparisons (docs/performance.md).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
DEFAULT_CASE = ROOT / "cases" / "presente2001" / "full_scale.toml"

#: Import groups in the order the run path first needs them, with what each stands for.
GROUPS = (
    ("numpy", ("numpy",)),
    (
        "scipy.linalg, scipy.special (the loads' Bessel functions)",
        ("scipy.linalg", "scipy.special"),
    ),
    (
        "typer, pluggy, importlib.metadata (CLI, plugins)",
        ("typer", "typer.main", "pluggy", "importlib.metadata"),
    ),
    (
        "pydantic's model machinery (typer's adapters, settings)",
        ("typer._adapters", "aeroscale.settings"),
    ),
    ("aeroscale's case schema and loader", ("aeroscale.case.schema", "aeroscale.case.load")),
    ("aeroscale's run path (engine, open loop, results)", ("aeroscale.cli.run",)),
)


def one(case: str) -> dict[str, float]:
    """One repetition in this (fresh) interpreter."""
    import importlib
    import time

    clock = time.process_time
    items: dict[str, float] = {}
    for label, modules in GROUPS:
        start = clock()
        for module in modules:
            importlib.import_module(module)
        items[label] = clock() - start

    from aeroscale import plugins
    from aeroscale.cli import main
    from aeroscale.cli import run as cli_run

    start = clock()
    plugins.default_registry()
    items["the registry (every built-in plugin imported, entry points read)"] = clock() - start

    marks: dict[str, float] = {}

    def timed(name: str, function: Any) -> Any:
        def wrapper(*args: Any, **kwargs: Any) -> Any:
            begin = clock()
            marks.setdefault(f"{name} start", begin)
            try:
                return function(*args, **kwargs)
            finally:
                marks[name] = marks.get(name, 0.0) + clock() - begin

        return wrapper

    cli_run.run_command = timed("command", cli_run.run_command)
    cli_run.load_case = timed("load", cli_run.load_case)
    cli_run.run = timed("numerics", cli_run.run)
    with tempfile.TemporaryDirectory() as folder:
        argv = ["run", case, "--json", "--no-record", "-o", str(Path(folder) / "out")]
        begin = clock()
        saved = sys.stdout
        sys.stdout = open(os.devnull, "w")  # restored below
        try:
            main(argv)
        except SystemExit as exc:
            assert exc.code == 0, exc.code
        finally:
            sys.stdout.close()
            sys.stdout = saved
        end = clock()
    items["typer: the command's parsing and coercion"] = marks["command start"] - begin
    items["loading and validating the case"] = marks["load"]
    items["numerics (aeroscale.engine.run)"] = marks["numerics"]
    items["writing the folder, the JSON"] = (
        end - marks["command start"] - marks["load"] - marks["numerics"]
    )
    return items


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("-n", "--runs", type=int, default=7)
    parser.add_argument("--one", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("case", nargs="?", default=str(DEFAULT_CASE))
    args = parser.parse_args()
    if args.one:
        print(json.dumps(one(args.case)))
        return
    runs: list[dict[str, float]] = []
    starts: list[float] = []
    for _ in range(args.runs):
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        subprocess.run([sys.executable, "-c", "pass"], check=True)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        starts.append(after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime)
        done = subprocess.run(
            [sys.executable, __file__, "--one", args.case],
            check=True,
            capture_output=True,
            text=True,
        )
        runs.append(json.loads(done.stdout.strip().splitlines()[-1]))
    print(f"{args.case}: CPU seconds, median of {args.runs} fresh interpreters")
    total = statistics.median(starts)
    print(f"{total:8.3f}  the interpreter's start (python -c pass, whole process)")
    floor = total
    for label in runs[0]:
        value = statistics.median(r[label] for r in runs)
        total += value
        if not label.startswith(("numerics", "writing")):
            floor += value
        print(f"{value:8.3f}  {label}")
        if label == "loading and validating the case":
            print(f"{floor:8.3f}  = before the first numeric line")
    print(f"{total:8.3f}  = the run (sum of the medians)")


if __name__ == "__main__":
    main()
