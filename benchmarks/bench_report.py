"""``aeroscale report`` on the full-scale closed-loop case (dlm, 9 simulations, Kalman).

A run folder holds ``arrays.parquet`` (docs/arrays.md), so the report draws its 10 figures
from the stored arrays (the SVG writer, aeroscale/report/svg.py; no matplotlib) and runs no
analysis; a folder without it (an older run, or ``--no-record``) is recomputed from the
resolved case. This script times, process start to exit: the report from the stored arrays
(the folder written by the default ``run``, as a user has it), the report of the same folder
without the arrays (recomputed), the run alone (``--no-record``), the default run (with the
recording and the arrays) and ``run --report`` (the page from the run in memory). Each figure
is the median of 3 runs after one warm-up: wall time, the child's CPU time (user + system,
``os.wait4``; on a shared machine the steadier one) and its peak resident memory.

Run: ``.venv/bin/python benchmarks/bench_report.py``.
"""

from __future__ import annotations

import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
AEROSCALE = Path(sys.executable).with_name("aeroscale")
CASE = ROOT / "cases" / "presente2001" / "full_scale_control.toml"


def _once(args: tuple[str, ...]) -> tuple[float, float, float]:
    """Wall seconds, CPU seconds and peak memory (MiB) of one ``aeroscale ARGS``."""
    start = time.perf_counter()
    child = subprocess.Popen([str(AEROSCALE), *args], cwd=ROOT, stdout=subprocess.DEVNULL,
                             stderr=subprocess.DEVNULL)  # fmt: skip
    _, status, usage = os.wait4(child.pid, 0)
    if os.waitstatus_to_exitcode(status) != 0:
        raise SystemExit(f"aeroscale {' '.join(args)} failed")
    wall = time.perf_counter() - start
    return wall, usage.ru_utime + usage.ru_stime, usage.ru_maxrss / 1024.0


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        stored, old = Path(tmp) / "stored", Path(tmp) / "old"
        _once(("run", str(CASE), "-o", str(stored)))
        shutil.copytree(stored, old)
        (old / "arrays.parquet").unlink()
        commands = {
            "aeroscale report (from arrays.parquet)": ("report", str(stored), "-o", f"{tmp}/a.htm"),
            "aeroscale report (no arrays: recomputed)": ("report", str(old), "-o", f"{tmp}/b.html"),
            "aeroscale run --no-record": ("run", str(CASE), "-o", f"{tmp}/r1", "--no-record"),
            "aeroscale run (recording + arrays)": ("run", str(CASE), "-o", f"{tmp}/r2"),
            "aeroscale run --no-record --report": (
                "run", str(CASE), "-o", f"{tmp}/r3", "--no-record", "--report",
            ),
        }  # fmt: skip
        times = {}
        for label, args in commands.items():
            _once(args)  # warm-up
            samples = [_once(args) for _ in range(3)]
            wall, cpu, memory = (statistics.median(s[k] for s in samples) for k in range(3))
            times[label] = (wall, cpu)
            print(f"{label:45s} wall {wall:6.2f} s   cpu {cpu:6.2f} s   peak {memory:5.0f} MiB")
        report = times["aeroscale report (from arrays.parquet)"]
        for against in ("aeroscale run --no-record", "aeroscale run (recording + arrays)"):
            run = times[against]
            print(f"ratio report / {against[10:]}: wall {report[0] / run[0]:.2f}, "
                  f"cpu {report[1] / run[1]:.2f}")  # fmt: skip


if __name__ == "__main__":
    main()
