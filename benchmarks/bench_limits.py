"""Calibrate and check the resource estimates of ``aeroscale/resources.py`` against real runs.

Runs ``cases/presente2001/full_scale_control.toml`` with every duration 200 and 2000 (9
simulated speeds, 18 states) and prints, for each, the estimated and the measured wall time
and recording size. Run: ``.venv/bin/python benchmarks/bench_limits.py`` (one run each: the
point is the ratio of estimate to measurement, not the time itself).
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
AEROSCALE = Path(sys.executable).with_name("aeroscale")
CASE = ROOT / "cases" / "presente2001" / "full_scale_control.toml"


def main() -> None:
    from aeroscale.case.load import load_case
    from aeroscale.resources import case_seconds, recording_bytes

    with tempfile.TemporaryDirectory() as tmp:
        for duration in (200.0, 2000.0):
            case_file = Path(tmp) / f"d{duration:g}.toml"
            case_file.write_text(
                CASE.read_text().replace("duration = 200.0", f"duration = {duration}")
            )
            case = load_case(case_file)
            out = Path(tmp) / f"out{duration:g}"
            start = time.perf_counter()
            subprocess.run(
                [str(AEROSCALE), "run", str(case_file), "-o", str(out)],
                check=True,
                capture_output=True,
            )
            seconds = time.perf_counter() - start
            size = sum(p.stat().st_size for p in out.glob("*.rrd"))
            print(
                f"duration {duration:6g}: time estimated {case_seconds(case):6.1f} s, "
                f"measured {seconds:6.1f} s (process start included); recording estimated "
                f"{recording_bytes(case) / 1e6:6.1f} MB, written {size / 1e6:6.1f} MB"
            )


if __name__ == "__main__":
    main()
