"""The p-k flutter search: process start to JSON and in process.

Run: ``.venv/bin/python benchmarks/bench_pk.py`` (medians; ``--in-process``: only the
in-process root loci, with their counts of frozen-k eigenproblems). The cases are the shipped ones
with ``method = "pk"`` (and, for the hinge case, c = 0.59, not on a coarse lattice edge),
written to a temporary folder.
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from _timing import median_seconds, report

ROOT = Path(__file__).resolve().parent.parent
AEROSCALE = Path(sys.executable).with_name("aeroscale")
CASES = ROOT / "cases" / "presente2001"


def variant(folder: Path, name: str, source: str, *replacements: tuple[str, str]) -> Path:
    """``source`` with ``method = "pk"`` as ``folder/name.toml``; a case extending
    ``full_scale.toml`` extends the p-k variant ``full_scale_pk.toml`` (write that first)."""
    text = (CASES / source).read_text().replace('method = "p"', 'method = "pk"')
    text = text.replace('extends = "full_scale.toml"', 'extends = "full_scale_pk.toml"')
    for old, new in replacements:
        assert old in text, old
        text = text.replace(old, new)
    path = folder / f"{name}.toml"
    path.write_text(text)
    return path


def in_process() -> None:
    from aeroscale.analysis.openloop import aeroelastic_system, pk_system
    from aeroscale.case.load import load_case
    from aeroscale.model import stability as st

    for name, mach in (("incompressible", 0.0), ("full_scale", 0.665)):
        case = load_case(CASES / f"{name}.toml")
        system = aeroelastic_system(case)
        low, high = case.stability.speeds
        problem, start = pk_system(system, mach, low, high)  # loads table built (and cached)

        def locus(problem=problem, start=start, high=high) -> None:
            found, _, _ = st.pk_sweep(problem, start, high)
            st.pk_crossings(problem, found)

        target = 0.030 if mach == 0.0 else 0.150
        label = f"in-process p-k root locus + crossings, {name} ({system.aerodynamics.kind})"
        report(label, median_seconds(locus, repeats=7), target)
        report("  the same, CPU time", median_seconds(locus, 7, clock=time.process_time), target)
        frozen, cells = _evaluations(problem, locus)
        print(f"  frozen-k eigenproblems: {frozen} eigenvalue-only, {cells} certified cells")


def _evaluations(problem, work) -> tuple[int, int]:
    """How many frozen-k eigenproblems ``work()`` solves (the sweep's unit of cost): those
    for eigenvalues only, and the certified scan's cells (``eig`` and the enclosure)."""
    from aeroscale.model import pk_enclosure

    count = cells = 0
    frozen = type(problem).frozen
    enclose = pk_enclosure.enclose

    def counted(self, speeds, omegas):
        nonlocal count
        count += np.size(speeds)
        return frozen(self, speeds, omegas)

    def counted_cells(*args):
        nonlocal cells
        out = enclose(*args)
        cells += out.centre.size
        return out

    type(problem).frozen = counted
    pk_enclosure.enclose = counted_cells
    try:
        work()
    finally:
        type(problem).frozen = frozen
        pk_enclosure.enclose = enclose
    return count, cells


def main() -> None:
    """Each row's median wall time. On a shared machine compare with ``main`` by
    ``benchmarks/paired.py --vs`` instead (docs/performance.md, "The p-k flutter search")."""

    def run(*args: str) -> None:
        subprocess.run([str(AEROSCALE), *args], check=True, capture_output=True, cwd=ROOT)

    with tempfile.TemporaryDirectory() as folder:
        tmp = Path(folder)
        out = str(tmp / "out")
        full = str(variant(tmp, "full_scale_pk", "full_scale.toml"))
        incompressible = str(variant(tmp, "incompressible_pk", "incompressible.toml"))
        report(
            "plain numpy/scipy p-k script (benchmarks/plain_pk.py), process start to JSON",
            median_seconds(
                lambda: subprocess.run(
                    [sys.executable, str(ROOT / "benchmarks" / "plain_pk.py")],
                    check=True,
                    capture_output=True,
                ),
                repeats=5,
            ),
        )
        report(
            "aeroscale run incompressible (pk) --json --no-record",
            median_seconds(lambda: run("run", incompressible, "--json", "--no-record", "-o", out)),
            0.6,
        )
        report(
            "  the same with the Rerun recording",
            median_seconds(lambda: run("run", incompressible, "--json", "-o", out)),
            1.0,
        )
        report(
            "aeroscale run full_scale (dlm, matched, pk) --json --no-record",
            median_seconds(lambda: run("run", full, "--json", "--no-record", "-o", out), 3),
            1.5,
        )
        hinge = str(
            variant(tmp, "hinge_059_pk", "full_scale.toml", ("hinge = 0.8", "hinge = 0.59"))
        )
        report(
            "aeroscale run 3-DOF dlm, hinge c = 0.59 (pk) --json --no-record",
            median_seconds(lambda: run("run", hinge, "--json", "--no-record", "-o", out), 3),
            1.5,
        )
    in_process()
    np.seterr(all="ignore")


if __name__ == "__main__":
    if "--in-process" in sys.argv:
        in_process()
    else:
        main()
