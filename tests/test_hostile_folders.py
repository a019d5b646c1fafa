"""Hostile output folders and output paths: files read back are untrusted, -o never loses data.

- ``-o`` (``report``, ``scale``) onto an input of the command, a manifest-listed file of a
  run folder, or a file aeroscale did not write: refused (exit 4) naming the file, the folder
  untouched; ``--force`` replaces a foreign file but never an input.
- ``results.json``, ``similarity.json``, ``study.csv``, the manifest and a study's cache
  entries read back from a folder: a size cap, a depth limit and a schema
  (:mod:`aeroscale.folder_files`); a bad one is exit 4 naming the file and the key's path; a
  damaged cache entry is noted and recomputed, and an interrupted re-run keeps a complete
  ``study.csv``.
- ``--set`` keys and values nested past the case files' limit: exit 2 naming the option.
- Names: ``[[simulation]] name`` follows the ``[case] name`` rule; ``scale --name`` is
  reported as the option; a bad ``[study]`` spec at its key's own line.
"""

from __future__ import annotations

import contextlib
import csv
import io
import json
import os
import shutil
from pathlib import Path
from typing import Any

import pytest

import aeroscale.study.evaluate as evaluate_module
from aeroscale.cli import main
from aeroscale.output_folder import MANIFEST
from tests.conftest import CASES

RUN_CASE = CASES / "textbook" / "hodges_pierce.toml"
STUDY_CASE = CASES / "presente2001" / "incompressible.toml"
FULL = CASES / "presente2001" / "full_scale.toml"


def cli(argv: list[str]) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            main(argv)
        except SystemExit as done:
            code = done.code
    return (code if isinstance(code, int) else 1), out.getvalue(), err.getvalue()


def snapshot(folder: Path) -> dict[str, bytes]:
    return {
        str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()
    }


@pytest.fixture(scope="module")
def pristine_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("pristine") / "run"
    code, _, err = cli(["run", str(RUN_CASE), "-o", str(folder), "--no-record"])
    assert code == 0, err
    return folder


@pytest.fixture
def run_folder(pristine_run: Path, tmp_path: Path) -> Path:
    folder = tmp_path / "run"
    shutil.copytree(pristine_run, folder)
    return folder


def _study(folder: Path) -> list[str]:
    return [
        "sweep",
        str(STUDY_CASE),
        "-o",
        str(folder),
        "--no-record",
        "-j",
        "1",
        "--vary",
        "section.mass_ratio=10:50:5",
    ]


def _rows(folder: Path) -> list[dict[str, str]]:
    with (folder / "study.csv").open() as stream:
        return list(csv.DictReader(stream))


@pytest.fixture(scope="module")
def pristine_study(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A complete sweep with its cache, swept once for the module (as pristine_run)."""
    folder = tmp_path_factory.mktemp("pristine-study") / "study"
    code, _, err = cli(_study(folder))
    assert code == 0, err
    return folder


@pytest.fixture
def swept(pristine_study: Path, tmp_path: Path) -> Path:
    """``tmp_path/study``: a copy of the complete sweep, as ``sweep`` left it, to damage."""
    folder = tmp_path / "study"
    shutil.copytree(pristine_study, folder)
    return folder


# --- -o never replaces data -------------------------------------------------------------------


@pytest.mark.parametrize("name", ["results.json", "case.resolved.toml", MANIFEST])
@pytest.mark.parametrize("force", [False, True])
def test_report_never_writes_over_a_file_of_the_run_it_reads(run_folder, name, force):
    before = snapshot(run_folder)
    argv = ["report", str(run_folder), "-o", str(run_folder / name)]
    code, out, err = cli(argv + ["--force"] * force)
    assert code == 4, err
    assert f"-o {run_folder / name}: is an input of 'aeroscale report'" in err
    assert "Traceback" not in err and out == ""
    assert snapshot(run_folder) == before


def test_report_through_a_link_to_an_input_is_refused(run_folder, tmp_path):
    link = tmp_path / "page.html"
    link.symlink_to(run_folder / "results.json")
    before = snapshot(run_folder)
    code, _, err = cli(["report", str(run_folder), "-o", str(link), "--force"])
    assert code == 4 and f"is {run_folder / 'results.json'}, an input" in err, err
    assert snapshot(run_folder) == before and link.is_symlink()


@pytest.mark.usefixtures("figures_left_out")  # tests/conftest.py: the page, not its figures
def test_report_over_another_runs_file_or_a_case_needs_force(run_folder, tmp_path):
    other = tmp_path / "other"
    shutil.copytree(run_folder, other)
    case = tmp_path / "mine.toml"
    case.write_text(RUN_CASE.read_text())
    for target, reason in (
        (other / "results.json", "is results.json of the aeroscale output folder"),
        (case, "the file exists and was not written by 'aeroscale report'"),
    ):
        before = target.read_bytes()
        code, _, err = cli(["report", str(run_folder), "-o", str(target)])
        assert code == 4 and reason in err and "--force" in err, err
        assert target.read_bytes() == before
    code, _, err = cli(["report", str(run_folder), "-o", str(case), "--force"])
    assert code == 0, err
    assert b'<meta name="generator" content="aeroscale ' in case.read_bytes()


@pytest.mark.usefixtures("figures_left_out")  # tests/conftest.py: the page, not its figures
def test_report_replaces_its_own_page_and_refuses_a_users(run_folder):
    page = run_folder / "report.html"
    code, _, err = cli(["report", str(run_folder)])
    assert code == 0, err
    code, _, err = cli(["report", str(run_folder)])  # an earlier report: replaced
    assert code == 0, err
    page.write_text("<p>my own notes</p>")
    code, _, err = cli(["report", str(run_folder)])
    assert code == 4 and f"{page}: the file exists and was not written" in err, err
    assert page.read_text() == "<p>my own notes</p>"


@pytest.mark.usefixtures("figures_left_out", "fits_shared")  # tests/conftest.py: the page
def test_report_over_another_runs_own_report_needs_force(run_folder, tmp_path):
    other = tmp_path / "other"
    code, _, err = cli(["run", str(RUN_CASE), "-o", str(other), "--no-record", "--report"])
    assert code == 0, err
    code, _, err = cli(["report", str(other)])  # its own report: replaced
    assert code == 0, err
    before = (other / "report.html").read_bytes()
    code, _, err = cli(["report", str(run_folder), "-o", str(other / "report.html")])
    assert code == 4 and "its .aeroscale-manifest.json lists it" in err, err
    assert (other / "report.html").read_bytes() == before


def test_a_pipe_as_the_page_is_refused_without_waiting(run_folder, tmp_path):
    pipe = tmp_path / "page.html"
    os.mkfifo(pipe)
    code, _, err = cli(["report", str(run_folder), "-o", str(pipe)])
    assert code == 4 and "was not written by 'aeroscale report'" in err, err


def test_scale_refuses_a_manifest_listed_file(run_folder):
    target = run_folder / "case.resolved.toml"
    before = snapshot(run_folder)
    argv = ["scale", str(FULL), "--length", "1:6", "--preset", "mach", "-o", str(target)]
    code, _, err = cli(argv)
    assert code == 4 and "its .aeroscale-manifest.json lists it" in err and "--force" in err
    assert snapshot(run_folder) == before


# --- results.json and similarity.json are untrusted -------------------------------------------


def _mutated(document: dict[str, Any], path: str, value: Any) -> dict[str, Any]:
    node = document
    parts = path.split(".")
    for part in parts[:-1]:
        node = node[part]
    node[parts[-1]] = value
    return document


HOSTILE_RESULTS = [
    ("[" * 5000 + "]" * 5000, "nested more than 50 levels deep"),
    ('{"a":' * 5000 + "1" + "}" * 5000, "nested more than 50 levels deep"),
    ('{"case": "x", "notes": ' + "[" * 60 + "]" * 60 + "}", "nested more than 50 levels deep"),
    ('{"notes": ["' + "x" * (5 * 2**20) + '"]}', "larger than 4 MiB"),
    (b"\xff\xfe{}", "not UTF-8 text"),
    ("{", "results.json:1: not valid JSON"),
    ("[1, 2]", "results.json: expected an object, got an array"),
]
MISTYPED_RESULTS = [
    ("scales", "none", 'scales: expected an object or null, got "none"'),
    ("scales.density", 10**400, "scales.density: expected a number or null"),
    ("open_loop", [], "open_loop: expected an object or null, got an array"),
    ("open_loop.flutter", "x", 'open_loop.flutter: expected an object or null, got "x"'),
    ("open_loop.flutter.speed", "fast", "open_loop.flutter.speed: expected a number or null"),
    ("open_loop.crossings", 5, "open_loop.crossings: expected an array, got 5"),
    ("open_loop.searched_speeds", [[1]], "open_loop.searched_speeds[0]: expected a number"),
    ("closed_loop", [{"max_real_part": "x"}], "closed_loop[0].max_real_part: expected a number"),
    ("simulations", [{"name": 5}], "simulations[0].name: expected a string, got 5"),
    ("notes", "abc", 'notes: expected an array, got "abc"'),
    ("software", "x", 'software: expected an object, got "x"'),
    ("case", 5, "case: expected a string, got 5"),
    ("open_loop.crossings", [{}] * 10_001, "open_loop.crossings: 10001 entries, more than"),
]


def _assert_refused(folder: Path, before: dict[str, bytes], code: int, out: str, err: str) -> None:
    assert code == 4, err
    assert "Traceback" not in err and out == ""
    assert len(err.splitlines()) == 1, err  # one line, naming the file
    assert snapshot(folder) == before  # no report.html, nothing else touched


@pytest.mark.parametrize(("content", "message"), HOSTILE_RESULTS)
def test_hostile_results_json(run_folder, content, message):
    data = content if isinstance(content, bytes) else content.encode()
    (run_folder / "results.json").write_bytes(data)
    before = snapshot(run_folder)
    code, out, err = cli(["report", str(run_folder)])
    _assert_refused(run_folder, before, code, out, err)
    assert f"{run_folder / 'results.json'}" in err and message in err, err


@pytest.mark.parametrize(("path", "value", "message"), MISTYPED_RESULTS)
def test_mistyped_results_json_names_the_key(run_folder, path, value, message):
    document = json.loads((run_folder / "results.json").read_text())
    if path == "open_loop.flutter.speed" and not document["open_loop"]["flutter"]:
        document["open_loop"]["flutter"] = {}
    (run_folder / "results.json").write_text(json.dumps(_mutated(document, path, value)))
    before = snapshot(run_folder)
    code, out, err = cli(["report", str(run_folder)])
    _assert_refused(run_folder, before, code, out, err)
    assert f"{run_folder / 'results.json'}: {message}" in err, err


def test_a_negative_density_in_scales_is_shown_not_a_traceback(run_folder):
    document = json.loads((run_folder / "results.json").read_text())
    document["scales"]["density"] = -1.0  # a number: the schema passes it; the page copes
    (run_folder / "results.json").write_text(json.dumps(document))
    code, _, err = cli(["report", str(run_folder)])
    assert code == 0, err


def test_a_deep_resolved_case_costs_the_case_table_only(run_folder):
    (run_folder / "case.resolved.toml").write_text("a = " + "[" * 3000 + "]" * 3000 + "\n")
    code, _, err = cli(["report", str(run_folder)])
    assert code == 0, err
    page = (run_folder / "report.html").read_text()
    assert "nested too deep" in page


@pytest.mark.parametrize(
    ("content", "message"),
    [
        ('{"groups": ' + "[" * 5000 + "]" * 5000 + "}", "nested more than 50 levels deep"),
        ('{"groups": "none"}', 'groups: expected an array, got "none"'),
        ('{"outputs": [{"full": "big"}]}', "outputs[0].full: expected a number or null"),
        ('{"outputs": [], "attribution": [{"share": 1}]}', "attribution[0]: no key 'output'"),
        ('{"outputs": [], "factors": {"length": "1:6"}}', "factors.length: expected a number"),
    ],
)
def test_hostile_similarity_json(tmp_path, content, message):
    (tmp_path / "similarity.json").write_text(content)
    before = snapshot(tmp_path)
    code, out, err = cli(["report", str(tmp_path)])
    _assert_refused(tmp_path, before, code, out, err)
    assert f"{tmp_path / 'similarity.json'}: {message}" in err, err


def test_a_pipe_as_the_similarity_recording_is_noted_not_read(tmp_path):
    folder = tmp_path / "similarity"
    shutil.copytree(Path(__file__).parent / "fixtures" / "report" / "similarity", folder)
    os.mkfifo(folder / "similarity.rrd")
    code, _, err = cli(["report", str(folder), "-o", str(tmp_path / "page.html")])
    assert code == 0, err
    page = (tmp_path / "page.html").read_text()
    assert "similarity.rrd is not a regular file: no time histories" in page


def test_an_oversized_study_csv_is_refused_unread(tmp_path, monkeypatch):
    import aeroscale.folder_files as folder_files

    monkeypatch.setattr(folder_files, "MAX_TABLE_BYTES", 1000)
    (tmp_path / "study.csv").write_text("a,b\n" + "1,2\n" * 1000)
    code, _, err = cli(["report", str(tmp_path)])
    assert code == 4 and "study.csv: larger than 1000 bytes" in err, err


# --- the manifest -----------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("content", "reason"),
    [
        ("[" * 5000 + "]" * 5000, "is damaged: nested more than 50 levels deep"),
        ('{"format": "aeroscale-output/1", "files": "results.json"}', "is damaged: files:"),
        ('{"format": 1, "files": []}', "is damaged: format: expected a string"),
        ('{"format": "aeroscale-output/1", "files": ["../x"]}', "names a file outside"),
        ("x" * (2 * 2**20), "is damaged: larger than 1 MiB"),
    ],
)
def test_a_damaged_manifest_makes_a_folder_foreign(run_folder, content, reason):
    (run_folder / MANIFEST).write_text(content)
    before = snapshot(run_folder)
    code, _, err = cli(["run", str(RUN_CASE), "-o", str(run_folder), "--no-record"])
    assert code == 4 and "is not an aeroscale output folder" in err and reason in err, err
    assert "Traceback" not in err
    assert snapshot(run_folder) == before


# --- the study cache --------------------------------------------------------------------------


DAMAGED_ENTRIES = [
    "[" * 5000 + "]" * 5000,
    '{"status": "ok", "outputs": {"flutter_speed": "fast"}}',
    '{"status": "ok", "outputs": {}, "notes": "abc"}',
    '{"status": "done", "outputs": {}}',
    '{"status": "ok", "outputs": [], "exit_code": 0}',
]


def test_damaged_cache_entries_are_noted_and_recomputed(swept):
    folder = swept  # swept once for the module, copied here
    complete = _rows(folder)
    entries = sorted((folder / ".cache").glob("*.json"))
    assert len(entries) == 5
    for entry, content in zip(entries, DAMAGED_ENTRIES, strict=True):
        entry.write_text(content)
    code, out, err = cli(_study(folder))
    assert code == 0, err
    assert "note: 5 damaged cache entries ignored and recomputed" in err
    assert "5 computed, 0 from the cache" in out
    assert _rows(folder) == complete
    code, out, err = cli(_study(folder))  # written again: all from the cache now
    assert code == 0 and "0 computed, 5 from the cache" in out and "damaged" not in err


def test_an_edited_cache_value_is_found_by_its_digest(swept):
    folder = swept  # swept once for the module, copied here
    complete = _rows(folder)
    entry = sorted((folder / ".cache").glob("*.json"))[0]
    data = json.loads(entry.read_text())
    data["outputs"]["flutter_speed"] = 99.0  # well typed: only the digest tells
    entry.write_text(json.dumps(data))
    code, out, err = cli(_study(folder))
    assert code == 0 and "1 computed" in out, err
    assert "its key or digest does not match its content" in err
    assert _rows(folder) == complete


def test_a_cache_entry_that_is_a_folder_never_stops_a_sweep(swept):
    folder = swept  # swept once for the module, copied here
    entry = sorted((folder / ".cache").glob("*.json"))[0]
    entry.unlink()
    entry.mkdir()
    code, _, err = cli(_study(folder))
    assert code == 0 and "is a folder" in err and "cannot be written" in err, err
    assert len(_rows(folder)) == 5 and entry.is_dir()


def test_a_rerun_after_a_crash_keeps_the_complete_table(swept, monkeypatch):
    """A complete sweep; its cache damaged; the re-run interrupted before any variant finished:
    the complete study.csv is kept (not replaced by a header-only one)."""
    folder = swept  # swept once for the module, copied here
    complete = _rows(folder)
    for entry in (folder / ".cache").glob("*.json"):
        entry.write_text("[" * 5000 + "]" * 5000)

    def interrupted(case: Any) -> Any:
        raise KeyboardInterrupt

    monkeypatch.setattr(evaluate_module, "evaluate", interrupted)
    code, _, err = cli(_study(folder))
    assert code == 130, err
    assert "the earlier" in err and "with 5 rows is kept" in err, err
    assert _rows(folder) == complete
    monkeypatch.undo()
    code, out, err = cli(_study(folder))
    assert code == 0 and "5 computed" in out, err
    assert _rows(folder) == complete


# --- --set nesting ----------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("setting", "what"),
    [
        ("section.mass_ratio=" + "[" * 5000 + "]" * 5000, "arrays or inline tables in the value"),
        ("a=" + "{b=" * 3000 + "1" + "}" * 3000, "arrays or inline tables in the value"),
        ("a=" + "{b=" * 60 + "1" + "}" * 60, "the key's parts and the value's levels together"),
        (".".join(["a"] * 3000) + "=1", "a key of 3000 parts"),
        (".".join(["a"] * 51) + "=1", "a key of 51 parts"),
    ],
)
def test_deep_set_options_are_case_errors_naming_the_option(setting, what):
    code, out, err = cli(["check", str(RUN_CASE), "--set", setting])
    assert code == 2, err
    assert "Traceback" not in err and out == ""
    first = err.splitlines()[0]
    assert first.startswith(f"--set {setting[:20]}") and len(first) < 250, first
    assert f"nested more than 50 levels deep ({what})" in first


# --- names and lines --------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("name", "message"),
    [("", "must not be empty"), ("a\x1b[31mred", "must not contain control characters")],
)
def test_simulation_names_follow_the_case_name_rule(tmp_path, name, message):
    case = tmp_path / "sim.toml"
    case.write_text(
        f'schema = 1\nextends = "{CASES / "presente2001" / "full_scale_control.toml"}"\n\n'
        f"[[simulation]]\nname = {json.dumps(name)}\n"
        'disturbance = { kind = "pitch-rate", value = "10 deg/s" }\n'
        "speed_ratios = [1.0]\nduration = 10\n"
    )
    code, _, err = cli(["check", str(case)])
    assert code == 2 and f"{case}:5: [simulation] name: {message}" in err, err
    assert "\x1b" not in err


@pytest.mark.parametrize(
    ("name", "message"),
    [
        ("", "--name '': the model's [case] name must not be empty"),
        ("a\x1b[31mb", "--name 'a\\x1b[31mb': the model's [case] name must not contain control"),
    ],
)
def test_scale_name_is_reported_as_the_option(tmp_path, name, message):
    target = tmp_path / "model.toml"
    argv = ["scale", str(FULL), "--length", "1:6", "--preset", "mach", "-o", str(target)]
    code, _, err = cli([*argv, "--name", name])
    assert code == 4 and message in err, err
    assert "\x1b" not in err and not target.exists() and str(target) + ":" not in err


def test_a_bad_study_spec_is_reported_at_its_own_line(tmp_path):
    case = tmp_path / "studied.toml"
    case.write_text(
        f'schema = 1\nextends = "{STUDY_CASE}"\n\n[study]\nseed = 1\n\n[study.vary]\n'
        '"section.damping_ratio" = "0:0.1:3"\n"section.mass_ratio" = "10::5"\n'
    )
    for command in ("check", "sweep"):
        argv = [command, str(case)] + (["-o", str(tmp_path / "out")] if command == "sweep" else [])
        code, _, err = cli(argv)
        assert code == 2, err
        assert f"{case}:9: [study] vary: section.mass_ratio: cannot read '10::5'" in err, err
    assert not (tmp_path / "out").exists()


def test_the_guard_is_one_function():
    """Every command that writes a named file goes through folder.check_output_file."""
    root = Path(__file__).resolve().parent.parent / "aeroscale" / "cli"
    users = sorted(p.name for p in root.glob("*.py") if "check_output_file(" in p.read_text())
    assert users == ["reports.py", "scale.py"], users
