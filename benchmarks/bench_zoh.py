"""Cost of the zero-order hold: the hand-written one (``aeroscale.model.discrete.zoh``) against
``scipy.signal.cont2discrete`` and ``control.c2d`` on the 18-state paper plant (Δt̄ = 0.04).

All three compute the same expm of [[A, B], [0, 0]]Δt̄ (tests/test_simulation.py checks the
results agree to round-off); the difference is their system-object and input handling.
CPU-time medians (``time.process_time``), so the load of a shared machine counts less.

    .venv/bin/python benchmarks/bench_zoh.py
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks._timing import median_seconds
from tests._control_plant import flutter_speed, paper_model


def main() -> None:
    import control
    import scipy.signal

    from aeroscale.model.discrete import zoh

    model = paper_model()
    a = model.system_matrix(flutter_speed(model))
    b = model.input_matrix(np.array([[0.0], [0.0], [1.0]]))
    c, d = np.eye(18), np.zeros((18, 1))
    sys_c = control.ss(a, b, c, d)
    cases = [
        ("zoh (aeroscale, one expm)", lambda: zoh(a, b, 0.04)),
        ("scipy.signal.cont2discrete(method='zoh')",
         lambda: scipy.signal.cont2discrete((a, b, c, d), 0.04, method="zoh")),
        ("control.c2d(ss, method='zoh'), ss built", lambda: control.c2d(sys_c, 0.04, "zoh")),
        ("control.c2d(control.ss(A, B, C, D))",
         lambda: control.c2d(control.ss(a, b, c, d), 0.04, "zoh")),
    ]  # fmt: skip
    for label, work in cases:
        seconds = median_seconds(work, repeats=201, warmup=5, clock=time.process_time)
        print(f"{label:48s} {seconds * 1e6:9.1f} µs")


if __name__ == "__main__":
    main()
