"""Output folders never lose a user's file.

A run replaces only the files its manifest lists, takes a lock (a second run fails at once,
naming the first), and removes its own staging folder, also when terminated; stale staging
folders of dead processes are removed by the next run. Concurrency and signals are tested
with real processes.
"""

from __future__ import annotations

import json
import os
import re
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from aeroscale.output_folder import MANIFEST, read_manifest
from tests.conftest import ROOT, run_cli

GOOD = ROOT / "cases" / "presente2001" / "incompressible.toml"


_cli = run_cli


def _run(output, capsys, *extra):
    return _cli(["run", str(GOOD), "-o", str(output), "--no-record", *extra], capsys)


def test_a_user_file_survives_a_re_run(capsys, tmp_path):
    output = tmp_path / "out"
    assert _run(output, capsys)[0] == 0
    (output / "notes.txt").write_text("my notes\n")
    code, _, err = _run(output, capsys)
    assert code == 0, err
    assert (output / "notes.txt").read_text() == "my notes\n"
    assert read_manifest(output) == ["case.resolved.toml", "results.json"]


def test_a_stray_marker_does_not_make_a_folder_replaceable(capsys, tmp_path):
    output = tmp_path / "out"
    output.mkdir()
    for marker in (".aeroscale-run", MANIFEST):
        (output / marker).write_text("written by aeroscale; safe to replace\n")  # not a manifest
    (output / "thesis.tex").write_text("years of work\n")
    code, out, err = _run(output, capsys)
    assert code == 4 and out == ""
    assert "is not an aeroscale output folder" in err
    assert (output / "thesis.tex").read_text() == "years of work\n"


def test_a_file_the_run_did_not_write_is_never_overwritten(capsys, tmp_path):
    output = tmp_path / "out"
    assert _run(output, capsys)[0] == 0
    manifest = json.loads((output / MANIFEST).read_text())
    manifest["files"] = ["case.resolved.toml"]  # results.json is now the user's own
    (output / MANIFEST).write_text(json.dumps(manifest))
    (output / "results.json").write_text("mine\n")
    code, _, err = _run(output, capsys)
    assert code == 4
    assert "results.json exists and was not written by aeroscale" in err
    assert (output / "results.json").read_text() == "mine\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]  # no staging or lock left


def test_files_of_the_previous_run_it_no_longer_writes_are_removed(capsys, tmp_path):
    output = tmp_path / "out"
    assert _cli(["run", str(GOOD), "-o", str(output)], capsys)[0] == 0  # with a recording
    recording = output / "presente2001-incompressible.rrd"  # named after the case
    assert recording.exists()
    assert _run(output, capsys)[0] == 0  # --no-record
    assert not recording.exists()


def test_a_manifest_naming_a_file_outside_the_folder_is_not_a_manifest(tmp_path):
    (tmp_path / MANIFEST).write_text(
        json.dumps({"format": "aeroscale-output/1", "files": ["../precious"]})
    )
    assert read_manifest(tmp_path) is None


def test_stale_partials_of_dead_processes_are_removed(capsys, tmp_path):
    dead = subprocess.run(
        [sys.executable, "-c", "import os; print(os.getpid())"],
        capture_output=True,
        text=True,
        check=True,
    )
    pid = int(dead.stdout)  # that process has exited
    host = socket.gethostname().split(".")[0]
    stale = tmp_path / f".out.{host}-{pid}.abc123.partial"
    stale.mkdir()
    (stale / "results.json").write_text("half\n")
    alive = tmp_path / f".out.{host}-{os.getppid()}.def456.partial"  # a live process: kept
    alive.mkdir()
    code, _, err = _run(tmp_path / "out", capsys)
    assert code == 0, err
    assert not stale.exists()
    assert alive.exists()


def _run_args(output):
    return ["run", str(GOOD), "-o", str(output), "--no-record"]


def _child(stage, ready, output):
    return subprocess.Popen(
        [
            sys.executable,
            "-m",
            "tests._slow_run",
            stage,
            str(ready),
            *_run_args(output),
        ],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def _wait_for(path, process, timeout=120.0):
    deadline = time.monotonic() + timeout
    while not path.exists():
        assert process.poll() is None, process.communicate()
        assert time.monotonic() < deadline, "the child never got ready"
        time.sleep(0.05)


def test_a_second_concurrent_run_fails_at_once_naming_the_first(tmp_path):
    output = tmp_path / "out"
    ready = tmp_path / "ready"
    first = _child("analysis", ready, output)
    try:
        _wait_for(ready, first)
        started = time.monotonic()
        second = subprocess.run(
            [str(Path(sys.executable).with_name("aeroscale")), *_run_args(output)],
            cwd=ROOT,
            capture_output=True,
            text=True,
            timeout=120,
        )
        assert second.returncode == 4, second.stderr
        assert f"another aeroscale run is writing to it (pid {first.pid} on " in second.stderr
        assert "started 20" in second.stderr
        assert time.monotonic() - started < 30  # at once: it did not wait, nor analyse
    finally:
        first.send_signal(signal.SIGTERM)
        first.communicate(timeout=60)
    assert not output.exists()


def test_sigterm_leaves_no_partial_folder_and_no_lock(tmp_path):
    output = tmp_path / "out"
    ready = tmp_path / "ready"
    child = _child("recording", ready, output)
    _wait_for(ready, child)
    assert [p for p in tmp_path.iterdir() if p.name.endswith(".partial")]  # it was staging
    child.send_signal(signal.SIGTERM)
    _, err = child.communicate(timeout=60)
    assert child.returncode == 143, err
    assert err.strip().splitlines()[-1] == "aeroscale: terminated"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ready"]


def test_sigint_exits_130_keeping_nothing_half_written(tmp_path):
    output = tmp_path / "out"
    ready = tmp_path / "ready"
    child = _child("recording", ready, output)
    _wait_for(ready, child)
    child.send_signal(signal.SIGINT)
    _, err = child.communicate(timeout=60)
    assert child.returncode == 130, err
    assert err.strip().splitlines()[-1] == "aeroscale: interrupted"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ready"]


def test_sigterm_stops_a_pooled_sweep_keeping_its_finished_rows(tmp_path):
    """One path for a signal: main's handler raises, the sweep writes its finished rows, the
    pool's workers (sleeping in a variant) are terminated at once, no traceback."""
    study = tmp_path / "study"
    ready = tmp_path / "ready"
    argv = ["sweep", str(GOOD), "--vary", "section.mass_ratio=10,20,30,40", "-o", str(study)]
    argv += ["--no-record", "-j", "2"]
    child = subprocess.Popen(
        [sys.executable, "-m", "tests._slow_run", "sweep", str(ready), *argv],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    _wait_for(ready, child)
    started = time.monotonic()
    child.send_signal(signal.SIGTERM)
    _, err = child.communicate(timeout=60)
    assert time.monotonic() - started < 30  # not the 60 s the workers sleep
    assert child.returncode == 143, err
    lines = err.strip().splitlines()
    assert lines[-1] == "aeroscale: terminated" and "Traceback" not in err, err
    assert re.search(r"\d of 4 variants finished", err), err
    assert (study / "study.csv").exists() and (study / MANIFEST).exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ready", "study"]  # no lock, no staging


def test_a_symbolic_link_to_nothing_is_refused_before_the_analysis(capsys, tmp_path):
    link = tmp_path / "out"
    link.symlink_to(tmp_path / "nowhere")
    code, _, err = _run(link, capsys)
    assert code == 4
    assert err.strip() == f"aeroscale: {link}: is a symbolic link to nothing; choose another -o"
    assert link.is_symlink() and not (tmp_path / "nowhere").exists()


def test_a_symbolic_link_to_a_folder_is_written_through(capsys, tmp_path):
    target = tmp_path / "real"
    target.mkdir()
    link = tmp_path / "out"
    link.symlink_to(target)
    for _ in range(2):
        code, _, err = _run(link, capsys)
        assert code == 0, err
    assert link.is_symlink()
    assert read_manifest(target) == ["case.resolved.toml", "results.json"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out", "real"]


@pytest.mark.usefixtures("figures_left_out", "fits_shared")  # tests/conftest.py: the page
def test_run_report_is_listed_in_the_manifest_and_removed_by_a_run_without_it(tmp_path):
    """``run --report`` stages report.html with the other files: the manifest lists it, and a
    later run without ``--report`` removes it rather than leave a page of older results."""
    from aeroscale.cli import main
    from aeroscale.output_folder import read_manifest
    from tests.conftest import CASES

    case = str(CASES / "textbook" / "hodges_pierce.toml")
    folder = tmp_path / "run"

    def run(*options: str) -> None:
        with pytest.raises(SystemExit) as exit_info:
            main(["run", case, "-o", str(folder), "--no-record", "--json", *options])
        assert exit_info.value.code == 0

    run("--report")
    assert "report.html" in (read_manifest(folder) or [])
    assert (folder / "report.html").stat().st_size > 0
    run()
    assert not (folder / "report.html").exists()
    assert "report.html" not in (read_manifest(folder) or [])
