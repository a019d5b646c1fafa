"""Import budgets: what a command may import, checked in a fresh interpreter.

Each test runs one ``aeroscale`` command in process (the console script's ``main`` inside
``python -c``) in a new subprocess and then reads ``sys.modules``: a heavy library on the
wrong path costs every user of that path its import time on every run (filterpy alone brings
``scipy.stats``, about 0.5 s of CPU: docs/performance.md). A module-level import of a heavy
library added anywhere on the path — the core, a provider, a library update that imports
more — fails the test of that path, whoever adds it; the last test shows that it does.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path
from typing import Any

import pytest

ROOT = Path(__file__).resolve().parent.parent
CASES = ROOT / "cases" / "presente2001"
INCOMPRESSIBLE = CASES / "incompressible.toml"

#: The project's heavy dependencies (README, "Heavy imports"), plus the SciPy subpackages
#: that the listed ones pull in and ``ambiance`` (0.4 s; imported only for an ISA atmosphere).
HEAVY = (
    "filterpy",
    "scipy.stats",
    "scipy.signal",
    "scipy.optimize",
    "scipy.interpolate",
    "scipy.integrate",
    "scipy.ndimage",
    "matplotlib",
    "pint",
    "osqp",
    "rerun",
    "pyarrow",
    "jinja2",
    "dask",
    "distributed",
    "pandas",
    "control",
    "CoolProp",
    "ambiance",
)
#: An open-loop run needs none of them: numpy, scipy.linalg, scipy.special (the Bessel
#: functions of the loads), pydantic (the case) and typer.
OPEN_LOOP = HEAVY
#: The Kalman observer runs filterpy's filter, and filterpy imports scipy.stats (which brings
#: scipy.optimize, scipy.interpolate, scipy.integrate and scipy.ndimage); nothing else.
KALMAN_ALLOWED = (
    "filterpy",
    "scipy.stats",
    "scipy.optimize",
    "scipy.interpolate",
    "scipy.integrate",
    "scipy.ndimage",
)
CLOSED_LOOP_KALMAN = tuple(name for name in HEAVY if name not in KALMAN_ALLOWED)
#: LQR on exact states: the Riccati solution is the project's own (Potter's method), the
#: time loop hand-written; no filterpy. The stability margins of each closed-loop point
#: (aeroscale/model/margins.py) polish their crossings with Brent's method and the disk
#: margin's peak with a bounded scalar minimisation: scipy.optimize, and only it.
CLOSED_LOOP = tuple(name for name in HEAVY if name != "scipy.optimize")
#: Writing the Rerun recording imports rerun and its pyarrow; no figures, so no matplotlib.
RECORDING = tuple(name for name in HEAVY if name not in ("rerun", "pyarrow"))
#: ``aeroscale report`` of a stored run reads ``arrays.parquet`` (pyarrow) and renders the page
#: (jinja2); its figures are the project's own SVG (aeroscale/report/svg.py), so neither
#: matplotlib nor any SciPy solver: no analysis runs.
REPORT = (*(name for name in HEAVY if name not in ("pyarrow", "jinja2")), "scipy.linalg")
#: ``aeroscale --help`` imports typer and pluggy, not the numerics or the case model.
HELP = (*HEAVY, "numpy", "scipy", "pydantic")

PROBE = textwrap.dedent(
    """
    import contextlib, importlib.machinery, importlib.metadata, io, json, os, sys
    # Each scan of the installed distributions' entry points, by group (pydantic's plugin
    # lookup is one, the registry's another): counted before anything imports the function.
    scans = []
    entry_points = importlib.metadata.entry_points
    def counted(**params):
        scans.append(params.get("group"))
        return entry_points(**params)
    importlib.metadata.entry_points = counted
    # Packages under AEROSCALE_PROBE_FIRST shadow the installed ones: the editable install's
    # finder runs ahead of sys.path, so the path finder goes first here, with them in front.
    for root in filter(None, os.environ.get("AEROSCALE_PROBE_FIRST", "").split(os.pathsep)):
        sys.path.insert(0, root)
        sys.meta_path.insert(0, importlib.machinery.PathFinder)
    from aeroscale.cli import main
    sys.argv = ["aeroscale", *json.loads(sys.argv[1])]
    code = 0
    with contextlib.redirect_stdout(io.StringIO()):
        try:
            main()
        except SystemExit as exc:
            code = exc.code
    print(json.dumps({"code": code, "modules": sorted(sys.modules), "scans": scans}))
    """
)


def imported_by(*args: str, pythonpath: Path | None = None) -> set[str]:
    """The modules in ``sys.modules`` after ``aeroscale ARGS`` ran (successfully) in a fresh
    interpreter, optionally with ``pythonpath`` ahead of the installed sources."""
    return set(probe(*args, pythonpath=pythonpath)["modules"])


def probe(*args: str, pythonpath: Path | None = None, code: str = PROBE) -> dict[str, Any]:
    """What ``code`` (by default :data:`PROBE`: ``aeroscale ARGS``, successfully) reports from
    a fresh interpreter: its modules and its entry-point scans."""
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1")
    if pythonpath is not None:
        env["AEROSCALE_PROBE_FIRST"] = str(pythonpath)
    done = subprocess.run(
        [sys.executable, "-c", code, json.dumps(list(args))],
        capture_output=True,
        text=True,
        check=False,
        timeout=300,
        cwd=ROOT,
        env=env,
    )
    assert done.returncode == 0, done.stderr
    found: dict[str, Any] = json.loads(done.stdout.strip().splitlines()[-1])
    assert found["code"] == 0, done.stderr
    return found


def over_budget(modules: set[str], forbidden: tuple[str, ...]) -> list[str]:
    """The forbidden packages (or subpackages) present in ``modules``."""
    return sorted(
        name for name in forbidden if any(m == name or m.startswith(name + ".") for m in modules)
    )


def write_case(folder: Path, name: str, body: str) -> Path:
    path = folder / f"{name}.toml"
    path.write_text(f'schema = 1\nextends = "{INCOMPRESSIBLE.as_posix()}"\n\n{body}')
    return path


LQR = """
[actuator]
kind = "flap"
max_deflection = "4 deg"
max_rate = "90 deg/s"
max_hinge_moment = "729.3 lbf*in/in"

[controller]
kind = "lqr"
state_weight = 1.0
control_weight = 1.0
cost_ratio = 100.0
"""


def closed_loop_case(folder: Path, observer: bool) -> Path:
    body = LQR
    if observer:
        body += '\n[observer]\nkind = "kalman"\nprocess_noise = 0.0\nmeasurement_noise = 1.0\n'
    body += textwrap.dedent(
        f"""
        [[simulation]]
        name = "case-I"
        disturbance = {{ kind = "pitch-rate", value = "10 deg/s" }}
        speed_ratios = [1.025]
        duration = 20.0
        observer = {"true" if observer else "false"}
        """
    )
    return write_case(folder, "kalman" if observer else "lqr", body)


def test_open_loop_p_run_imports_no_heavy_library(tmp_path):
    modules = imported_by("run", str(INCOMPRESSIBLE), "--no-record", "--json", "-o", str(tmp_path))
    assert over_budget(modules, OPEN_LOOP) == []
    assert "numpy" in modules  # the probe saw the run


#: What only a closed loop needs: the margins, the plant with its actuators, the time loops.
CLOSED_LOOP_ONLY = (
    "aeroscale.analysis.closedloop",
    "aeroscale.analysis.margins",
    "aeroscale.analysis.plant",
    "aeroscale.analysis.simulate",
)


def test_open_loop_run_imports_no_closed_loop_analysis(tmp_path):
    found = probe("run", str(INCOMPRESSIBLE), "--no-record", "--json", "-o", str(tmp_path))
    assert over_budget(set(found["modules"]), CLOSED_LOOP_ONLY) == []


def test_a_run_scans_the_entry_points_once_for_aeroscale_plugins(tmp_path):
    # pydantic's own plugin lookup (its first model) scans every distribution again; the CLI
    # turns it off. The registry's scan, for the aeroscale group, is the one a run needs.
    found = probe("run", str(INCOMPRESSIBLE), "--no-record", "--json", "-o", str(tmp_path))
    assert found["scans"] == ["aeroscale"]


def test_the_probe_sees_pydantic_s_plugin_lookup():
    # The same counter outside the CLI: building a pydantic model scans for group "pydantic".
    code = PROBE.split("from aeroscale.cli import main")[0] + textwrap.dedent(
        """
        os.environ.pop("PYDANTIC_DISABLE_PLUGINS", None)
        import pydantic
        class Model(pydantic.BaseModel):
            x: int = 0
        print(json.dumps({"code": 0, "modules": [], "scans": scans}))
        """
    )
    assert "pydantic" in probe(code=code)["scans"]


def test_open_loop_pk_run_imports_no_heavy_library(tmp_path):
    case = write_case(tmp_path, "pk", '[stability]\nmethod = "pk"\n')
    modules = imported_by("run", str(case), "--no-record", "--json", "-o", str(tmp_path / "o"))
    assert over_budget(modules, OPEN_LOOP) == []


def test_closed_loop_on_exact_states_imports_no_heavy_library(tmp_path):
    case = closed_loop_case(tmp_path, observer=False)
    modules = imported_by("run", str(case), "--no-record", "--json", "-o", str(tmp_path / "o"))
    assert over_budget(modules, CLOSED_LOOP) == []
    assert "aeroscale.analysis.closedloop" in modules  # the probe saw the closed loop


def test_closed_loop_with_kalman_imports_only_filterpy_and_what_it_needs(tmp_path):
    case = closed_loop_case(tmp_path, observer=True)
    modules = imported_by("run", str(case), "--no-record", "--json", "-o", str(tmp_path / "o"))
    assert over_budget(modules, CLOSED_LOOP_KALMAN) == []
    assert "filterpy" in modules  # the probe saw the simulation with the observer


def test_recording_imports_rerun_and_nothing_else_heavy(tmp_path):
    modules = imported_by("run", str(INCOMPRESSIBLE), "--json", "-o", str(tmp_path))
    assert over_budget(modules, RECORDING) == []
    assert "rerun" in modules and any(p.suffix == ".rrd" for p in tmp_path.iterdir())


def test_report_of_a_stored_run_imports_no_matplotlib_and_no_solver(tmp_path):
    """The page of a stored closed-loop run with a Kalman simulation (every figure family
    but the LCO diagram: loci, RFA, margins, Nyquist, time histories, estimates)."""
    case = closed_loop_case(tmp_path, observer=True)
    folder, page = tmp_path / "run", tmp_path / "page.html"
    imported_by("run", str(case), "--no-record", "--arrays", "-o", str(folder))
    modules = imported_by("report", str(folder), "-o", str(page))
    assert over_budget(modules, REPORT) == []
    assert page.read_text().count("<svg") >= 8  # the probe saw the figures drawn


def test_help_imports_no_numerics():
    assert over_budget(imported_by("--help"), HELP) == []


def test_a_module_level_import_in_a_provider_is_caught(tmp_path):
    # A module-level heavy import in a provider: a copy of the control plugin whose _qp module
    # imports filterpy at module level, put ahead of the installed one. The open-loop budget
    # must fail on it (registry loading imports every built-in plugin's module).
    source = ROOT / "plugins" / "aeroscale_control"
    if not source.is_dir():  # pragma: no cover - installed from a wheel
        pytest.skip("needs the source tree's plugins folder")
    copy = tmp_path / "plugins" / "aeroscale_control"
    shutil.copytree(source, copy, ignore=shutil.ignore_patterns("__pycache__"))
    qp = copy / "_qp.py"
    qp.write_text(qp.read_text() + "\nimport filterpy.common  # noqa: E402, F401\n")
    modules = imported_by(
        "run",
        str(INCOMPRESSIBLE),
        "--no-record",
        "--json",
        "-o",
        str(tmp_path / "o"),
        pythonpath=tmp_path / "plugins",
    )
    assert any(m.startswith("aeroscale_control") for m in modules)
    assert "filterpy" in over_budget(modules, OPEN_LOOP)
    assert "scipy.stats" in over_budget(modules, OPEN_LOOP)
