"""``aeroscale report`` on the full-scale closed-loop case (dlm, 9 simulations, Kalman).

The report recomputes the run from the folder's resolved case (the results document does not
hold the arrays the figures need), then draws 8 figures and writes one HTML page. This script
times the whole command, a plain ``aeroscale run`` of the same case (so the difference is the
page itself), and ``aeroscale run --report`` (the page from the run in memory, nothing
recomputed).

Run: ``.venv/bin/python benchmarks/bench_report.py`` (medians of 3 runs after one warm-up).
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
from pathlib import Path

from _timing import median_seconds, report

ROOT = Path(__file__).resolve().parent.parent
AEROSCALE = Path(sys.executable).with_name("aeroscale")
CASE = ROOT / "cases" / "presente2001" / "full_scale_control.toml"


def main() -> None:
    def run(*args: str) -> None:
        subprocess.run([str(AEROSCALE), *args], check=True, capture_output=True, cwd=ROOT)

    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp) / "full_scale_control"
        run("run", str(CASE), "-o", str(folder), "--no-record")
        report(
            "aeroscale report full_scale_control (recompute + page)",
            median_seconds(lambda: run("report", str(folder), "-o", f"{tmp}/r.html"), 3),
        )
        report(
            "aeroscale run full_scale_control --no-record",
            median_seconds(lambda: run("run", str(CASE), "-o", str(folder), "--no-record"), 3),
        )
        report(
            "aeroscale run full_scale_control --no-record --report",
            median_seconds(
                lambda: run("run", str(CASE), "-o", str(folder), "--no-record", "--report"), 3
            ),
        )


if __name__ == "__main__":
    main()
