"""The public Python API (docs/api.md): ``import aeroscale`` and what it offers.

The API is the CLI's path without its files: the same loader (modifiers with ``--set``
origins), the same engine, the same errors. These tests hold it to that, and run every
example of the API's docstrings and of docs/api.md.
"""

from __future__ import annotations

import doctest
import json
import os
import re
import subprocess
import sys
import types
from pathlib import Path

import pytest

import aeroscale
from aeroscale.case.load import load_case
from aeroscale.engine import run as engine_run
from tests.conftest import ROOT

TEXTBOOK = ROOT / "cases" / "textbook" / "hodges_pierce.toml"
INCOMPRESSIBLE = ROOT / "cases" / "presente2001" / "incompressible.toml"


@pytest.fixture(autouse=True)
def _at_the_root(monkeypatch: pytest.MonkeyPatch) -> None:
    """The examples name case files relative to the repository root."""
    monkeypatch.chdir(ROOT)


def test_import_is_light_and_names_load_on_first_use() -> None:
    code = (
        "import sys, aeroscale\n"
        "heavy = [m for m in ('numpy', 'pydantic', 'aeroscale.api', 'aeroscale.results') "
        "if m in sys.modules]\n"
        "assert heavy == [], heavy\n"
        "assert aeroscale.__version__ and aeroscale.hookimpl\n"
        "aeroscale.load\n"
        "assert 'aeroscale.api' in sys.modules\n"
        "assert set(aeroscale.__all__) <= set(dir(aeroscale))\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True, cwd=ROOT)


def test_every_public_name_has_one_import_path() -> None:
    from aeroscale import _PUBLIC

    for name, module in _PUBLIC.items():
        # defined where __init__ says: `aeroscale.X is <its module>.X`, and nowhere re-exported
        value = getattr(aeroscale, name)
        if name == "report" and isinstance(value, types.ModuleType):
            # Once the aeroscale.report package is imported its name is bound on aeroscale
            # (Python's import system does that); the package is callable and forwards to
            # the API's function, so `aeroscale.report(...)` is the same call either way.
            assert callable(value) and type(value).__call__.__module__ == "aeroscale.report"
            value = getattr(sys.modules[module], name)
        assert getattr(sys.modules[module], name) is value
        assert getattr(value, "__module__", module) == module, name
    with pytest.raises(AttributeError, match="no attribute 'nothing'"):
        aeroscale.nothing  # noqa: B018


def test_load_matches_the_cli_loader_and_set_is_the_set_layer() -> None:
    case = aeroscale.load(TEXTBOOK, set={"section.mass_ratio": 30, "section.pitch.frequency": 50})
    reference = load_case(TEXTBOOK)
    assert case.settings["section"]["mass_ratio"] == 30.0
    assert case.scales.pitch_frequency == 50.0
    assert case.origins[("section", "mass_ratio")].format() == "--set section.mass_ratio=30"
    assert case.origins[("section", "semichord")] == reference.origins[("section", "semichord")]
    assert aeroscale.load(str(TEXTBOOK)).settings == reference.settings


def test_load_takes_case_text() -> None:
    text = TEXTBOOK.read_text(encoding="utf-8")
    case = aeroscale.load(text)
    assert case.settings == load_case(TEXTBOOK).settings
    assert case.origins[("section", "mass_ratio")].format().startswith("<case>:")


def test_modify_returns_a_new_case_with_set_origins() -> None:
    case = aeroscale.load(TEXTBOOK)
    changed = case.modify({"section.mass_ratio": 40})
    again = changed.modify({"section.plunge.frequency_ratio": 0.5})
    assert case.section.mass_ratio == 20.0  # unchanged
    assert (changed.section.mass_ratio, again.section.mass_ratio) == (40.0, 40.0)
    assert again.section.plunge_frequency_ratio == 0.5
    assert again.origins[("section", "plunge", "frequency_ratio")].format() == (
        "--set section.plunge.frequency_ratio=0.5"
    )
    # exactly what the command line's --set gives
    cli = load_case(TEXTBOOK, modifiers=again.source.modifiers)  # type: ignore[union-attr]
    assert cli.settings == again.settings and cli.origins == again.origins


def test_modify_reports_mistakes_as_the_cli_does() -> None:
    case = aeroscale.load(TEXTBOOK)
    with pytest.raises(aeroscale.CaseError) as caught:
        case.modify({"section.mas_ratio": 40, "section.pitch.frequency": "fast"})
    lines = [p.format() for p in caught.value.problems]
    assert (
        "--set section.mas_ratio=40: [section] mas_ratio: unknown key (did you mean "
        "'mass_ratio'?)" in lines
    )
    assert any(line.startswith('--set section.pitch.frequency="fast": ') for line in lines)
    assert all(p.option is not None for p in caught.value.problems)
    assert caught.value.exit_code == 2
    for bad in ({"section.mass_ratio": None}, {"schema": 2}, {"section..x": 1}):
        with pytest.raises(aeroscale.UsageError):
            case.modify(bad)


def test_modify_accepts_numpy_values() -> None:
    import numpy as np

    case = aeroscale.load(TEXTBOOK).modify({"stability.speeds": np.array([0.5, 3.0])})
    assert case.stability.speeds == (0.5, 3.0) or list(case.stability.speeds) == [0.5, 3.0]


def test_to_toml_loads_as_it_is() -> None:
    case = aeroscale.load(INCOMPRESSIBLE).modify({"section.mass_ratio": 30})
    again = aeroscale.load(case.to_toml())
    assert again.settings == case.settings


def test_run_gives_typed_results_that_are_the_document() -> None:
    case = aeroscale.load(INCOMPRESSIBLE)
    results = aeroscale.run(case)
    document = engine_run(load_case(INCOMPRESSIBLE)).to_json()
    assert results.to_json() == document
    flutter = results.open_loop.flutter
    assert isinstance(flutter, aeroscale.Flutter)
    assert isinstance(results.open_loop.divergence, aeroscale.Divergence | None)
    written = document["open_loop"]["flutter"]
    for key in ("speed", "speed_si", "mach", "flight_mach", "frequency_ratio", "frequency_hz"):
        assert getattr(flutter, key) == written[key], key
    for point, row in zip(results.closed_loop, document["closed_loop"], strict=True):
        assert isinstance(point, aeroscale.ClosedLoopPoint)
        assert point.to_json() == row
    # the document is built once per results object
    assert results.to_json() is results.to_json()


def test_run_records_when_asked(tmp_path: Path) -> None:
    target = tmp_path / "textbook.rrd"
    aeroscale.run(aeroscale.load(TEXTBOOK), record=target)
    assert target.stat().st_size > 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["textbook.rrd"]  # no temporary left


def test_run_refuses_what_is_not_a_case() -> None:
    with pytest.raises(aeroscale.UsageError, match="expected a Case"):
        aeroscale.run(str(TEXTBOOK))  # type: ignore[arg-type]


def test_sweep_table_has_the_columns_of_study_csv(tmp_path: Path) -> None:
    case = aeroscale.load(TEXTBOOK)
    study = aeroscale.sweep(case, {"section.mass_ratio": "10,20"})
    assert isinstance(study, aeroscale.Study) and len(study) == 2
    assert list(study.table) == study.columns
    assert study.table["status"] == ["ok", "ok"]
    single = aeroscale.run(case.modify({"section.mass_ratio": 10}))
    assert study.table["flutter_speed"][0] == single.open_loop.flutter.speed  # type: ignore[union-attr]
    # the same columns as the file the command writes
    out = tmp_path / "study"
    from aeroscale.cli import main

    with pytest.raises(SystemExit) as code:
        main(
            [
                "sweep",
                str(TEXTBOOK),
                "--vary",
                "section.mass_ratio=10,20",
                "-o",
                str(out),
                "--jobs",
                "1",
                "--no-record",
            ]
        )
    assert code.value.code == 0
    header = (out / "study.csv").read_text(encoding="utf-8").splitlines()[0].split(",")
    assert header == study.columns


def test_sweep_into_a_folder_writes_the_files_and_resumes_from_its_cache(
    tmp_path: Path,
) -> None:
    case = aeroscale.load(TEXTBOOK)
    out = tmp_path / "study"
    first = aeroscale.sweep(case, {"section.mass_ratio": "10,20"}, folder=out)
    csv = (out / "study.csv").read_text(encoding="utf-8").splitlines()
    assert csv[0].split(",") == first.columns and len(csv) == 3
    assert (out / "study.parquet").is_file() and (out / ".cache").is_dir()
    cached = sorted((out / ".cache").rglob("*.json"))
    assert len(cached) == 2
    # run again with one more value: the two cached variants are read, one is computed
    stamps = {p: p.stat().st_mtime_ns for p in cached}
    second = aeroscale.sweep(case, {"section.mass_ratio": "10,20,40"}, folder=out)
    assert second.table["flutter_speed"][:2] == first.table["flutter_speed"]
    assert all(p.stat().st_mtime_ns == t for p, t in stamps.items())
    assert len(sorted((out / ".cache").rglob("*.json"))) == 3
    # a user's own folder is refused, as by ``aeroscale sweep -o``
    own = tmp_path / "mine"
    own.mkdir()
    (own / "notes.txt").write_text("mine", encoding="utf-8")
    with pytest.raises(aeroscale.UsageError):
        aeroscale.sweep(case, {"section.mass_ratio": "10"}, folder=own)
    assert (own / "notes.txt").read_text(encoding="utf-8") == "mine"


def test_sweep_refuses_an_unknown_key_naming_it() -> None:
    with pytest.raises(aeroscale.UsageError, match=r"--vary section\.mas_ratio=10,20"):
        aeroscale.sweep(aeroscale.load(TEXTBOOK), {"section.mas_ratio": "10,20"})


def test_to_pandas_without_pandas_says_what_to_use(monkeypatch: pytest.MonkeyPatch) -> None:
    study = aeroscale.sweep(aeroscale.load(TEXTBOOK), {"section.mass_ratio": "20"})
    monkeypatch.setitem(sys.modules, "pandas", None)  # as if not installed
    with pytest.raises(ImportError, match=r"Study\.table"):
        study.to_pandas()


def test_scale_and_similarity() -> None:
    full = aeroscale.load(TEXTBOOK)
    model = aeroscale.scale(full, length="1:4", preset="mach")
    assert model.scales.semichord == pytest.approx(full.scales.semichord / 4, rel=1e-12)
    assert model.section.mass_ratio == pytest.approx(full.section.mass_ratio, rel=1e-12)
    result = aeroscale.similarity(full, model, attribution=False)
    assert isinstance(result, aeroscale.Similarity)
    flutter = next(row for row in result.outputs if row.name == "flutter_speed")
    # a Mach-scaled model with every group kept is a similarity solution: the same V̄_F to the
    # solver's tolerance (docs/similarity.md)
    assert flutter.held and flutter.relative_error < 1e-6


def test_scale_a_modified_case_and_a_text_case() -> None:
    full = aeroscale.load(TEXTBOOK)
    modified = full.modify({"section.mass_ratio": 30})
    model = aeroscale.scale(modified, length="1:4")
    # the model extends the modified case (its resolved document, in memory), not the file
    assert model.section.mass_ratio == pytest.approx(30.0, rel=1e-12)
    assert model.scales.semichord == pytest.approx(full.scales.semichord / 4, rel=1e-12)
    assert model.path is None and len(model.chain) == 2
    # the same model as the one of the modified case written to a file and scaled from it
    text = aeroscale.load(modified.to_toml())
    from_text = aeroscale.scale(text, length="1:4", name=model.name)
    assert from_text.settings == model.settings
    # its resolved case is self-contained: it loads as it is, without the full scale
    resolved = model.to_toml()
    assert "extends" not in resolved
    again = aeroscale.load(resolved)
    # the same values; [scaling] is a comment of the resolved case (its values are scaled)
    assert again.settings == {k: v for k, v in model.settings.items() if k != "scaling"}
    assert "# [scaling] applied when composed: kind = 'similarity'" in resolved
    # a model of a model, and a model modified further, compose the same way
    assert aeroscale.scale(model, length="1:2").scales.semichord == pytest.approx(
        full.scales.semichord / 8, rel=1e-12
    )
    assert model.modify({"section.mass_ratio": 40}).section.mass_ratio == 40
    # a Mach-scaled model of the modified case is its similarity solution
    result = aeroscale.similarity(modified, model, attribution=False)
    flutter = next(row for row in result.outputs if row.name == "flutter_speed")
    assert flutter.held and flutter.relative_error is not None and flutter.relative_error < 1e-6


def test_report_of_results_in_memory(tmp_path: Path) -> None:
    results = aeroscale.run(aeroscale.load(TEXTBOOK))
    page = aeroscale.report(results, tmp_path / "report.html")
    text = page.read_text(encoding="utf-8")
    assert "<html" in text and "hodges-pierce-pitch-plunge" in text
    with pytest.raises(aeroscale.UsageError, match="is a folder"):
        aeroscale.report(results, tmp_path)


def test_errors_are_the_cli_exit_code_classes() -> None:
    from aeroscale import errors

    assert aeroscale.CaseError is errors.CaseError and aeroscale.CaseError.exit_code == 2
    assert aeroscale.AnalysisError.exit_code == 1 and aeroscale.PluginError.exit_code == 3
    assert aeroscale.UsageError.exit_code == 4
    with pytest.raises(aeroscale.CaseError) as caught:
        aeroscale.load(ROOT / "no-such-case.toml")
    assert caught.value.problems[0].file is not None


def _similarity_of_unrelated() -> None:
    aeroscale.similarity(aeroscale.load(TEXTBOOK), aeroscale.load(INCOMPRESSIBLE))


#: A user's mistakes through the API, each with the documented class it raises and words of
#: its message (a traceback from internals would be any other class).
MISTAKES = {
    "bad path": (lambda: aeroscale.load(ROOT / "nope.toml"), "CaseError", "nope.toml"),
    "a folder as the case": (lambda: aeroscale.load(ROOT / "cases"), "CaseError", "cases"),
    "bad TOML text": (
        lambda: aeroscale.load("schema = 1\n[section\nmass_ratio = 2\n"),
        "CaseError",
        "TOML syntax error",
    ),
    "not a path or text": (lambda: aeroscale.load(42), "UsageError", "42"),  # type: ignore[arg-type]
    "unknown key in modify": (
        lambda: aeroscale.load(TEXTBOOK).modify({"section.mas_ratio": 20}),
        "CaseError",
        "mass_ratio",  # did you mean
    ),
    "bad set value": (
        lambda: aeroscale.load(TEXTBOOK, set={"section.mass_ratio": "heavy"}),
        "CaseError",
        "mass_ratio",
    ),
    "bad modify mapping": (
        lambda: aeroscale.load(TEXTBOOK).modify(["section.mass_ratio"]),  # type: ignore[arg-type]
        "UsageError",
        "",
    ),
    "set not a mapping": (
        lambda: aeroscale.load(TEXTBOOK, set="section.mass_ratio=3"),  # type: ignore[arg-type]
        "UsageError",
        "set=",
    ),
    "set with a bad key": (
        lambda: aeroscale.load(TEXTBOOK, set={"section..mass_ratio": 3}),
        "UsageError",
        "section..mass_ratio",
    ),
    "bad vary range": (
        lambda: aeroscale.sweep(aeroscale.load(TEXTBOOK), {"section.mass_ratio": "10:oops"}),
        "UsageError",
        "section.mass_ratio",
    ),
    "bad sample": (
        lambda: aeroscale.sweep(aeroscale.load(TEXTBOOK), sample="grid:4"),
        "UsageError",
        "sample",
    ),
    "scale with a bad length": (
        lambda: aeroscale.scale(aeroscale.load(TEXTBOOK), length="one to six"),
        "UsageError",
        "length",
    ),
    "scale with a negative length": (
        lambda: aeroscale.scale(aeroscale.load(TEXTBOOK), length=-0.5),
        "UsageError",
        "length",
    ),
    "scale with an unknown preset": (
        lambda: aeroscale.scale(aeroscale.load(TEXTBOOK), length="1:4", preset="machh"),
        "UsageError",
        "",
    ),
    "similarity of unrelated cases": (_similarity_of_unrelated, "CaseError", ""),
    "similarity with a bad rtol": (
        lambda: aeroscale.similarity(aeroscale.load(TEXTBOOK), aeroscale.load(TEXTBOOK), rtol=-1),
        "UsageError",
        "rtol",
    ),
    "report to an input file's folder": (
        lambda: aeroscale.report(aeroscale.run(aeroscale.load(TEXTBOOK)), ROOT / "cases"),
        "UsageError",
        "is a folder",
    ),
    "report onto an input file": (
        lambda: aeroscale.report(aeroscale.run(aeroscale.load(TEXTBOOK)), TEXTBOOK),
        "UsageError",
        "hodges_pierce.toml",
    ),
    "report of a case file": (
        lambda: aeroscale.report(TEXTBOOK, Path("never-written.html")),
        "UsageError",
        "",
    ),
    "run of a path": (lambda: aeroscale.run(str(TEXTBOOK)), "UsageError", "Case"),  # type: ignore[arg-type]
}


@pytest.mark.parametrize("mistake", sorted(MISTAKES))
def test_a_users_mistake_is_a_documented_error(mistake: str) -> None:
    call, name, words = MISTAKES[mistake]
    documented = (aeroscale.CaseError, aeroscale.UsageError, aeroscale.AnalysisError)
    with pytest.raises(documented) as caught:
        call()
    assert type(caught.value).__name__ == name, caught.value
    assert words in str(caught.value)
    assert not Path("never-written.html").exists()


@pytest.mark.usefixtures("figures_left_out")  # tests/conftest.py: the page, not its figures
def test_report_replaces_an_earlier_report_only(tmp_path: Path) -> None:
    results = aeroscale.run(aeroscale.load(TEXTBOOK))
    page = aeroscale.report(results, tmp_path / "report.html")
    aeroscale.report(results, page)  # an earlier report is replaced
    own = tmp_path / "notes.html"
    own.write_text("<p>mine</p>", encoding="utf-8")
    with pytest.raises(aeroscale.UsageError):
        aeroscale.report(results, own)
    assert own.read_text(encoding="utf-8") == "<p>mine</p>"


# -- examples that run --------------------------------------------------------------------------


@pytest.mark.parametrize("module", ["aeroscale.api", "aeroscale.case.model"])
def test_docstring_examples(module: str) -> None:
    import importlib

    failures, tried = doctest.testmod(
        importlib.import_module(module), optionflags=doctest.ELLIPSIS, report=True
    )
    assert tried > 0 and failures == 0


def test_docs_api_examples() -> None:
    """Every ```python block of docs/api.md, in order and in one namespace (as a reader would
    type them), as doctests."""
    text = (ROOT / "docs" / "api.md").read_text(encoding="utf-8")
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert blocks
    test = doctest.DocTestParser().get_doctest("\n".join(blocks), {}, "docs/api.md", None, 0)
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS)
    runner.run(test)
    assert len(test.examples) > 10 and runner.failures == 0


# -- the clone folder named aeroscale ------------------------------------------------------------


def test_import_from_the_folder_that_holds_a_clone_named_aeroscale(tmp_path: Path) -> None:
    """A notebook or script in the folder above a clone named ``aeroscale`` (as ``git clone``
    names it) imports the installed package, not the clone's folder as a namespace package
    (scripts/packaging/aeroscale_build.py says how)."""
    import site

    installed = any(
        (Path(folder) / "__editable__.aeroscale-precedence.pth").is_file()
        for folder in site.getsitepackages()
    )
    editable = any(
        p.name.startswith("__editable___aeroscale")
        for f in site.getsitepackages()
        for p in Path(f).glob("__editable___aeroscale*_finder.py")
    )
    if editable and not installed and not os.environ.get("CI"):
        pytest.skip("this editable install predates the build backend: pip install -e . again")
    (tmp_path / "aeroscale").symlink_to(ROOT, target_is_directory=True)
    code = (
        "import aeroscale\n"
        "from aeroscale.plugins import default_registry\n"
        "assert aeroscale.__file__ is not None, aeroscale\n"
        "print(aeroscale.__file__)\n"
        "aeroscale.load('aeroscale/cases/textbook/hodges_pierce.toml')\n"
    )
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    done = subprocess.run(
        [sys.executable, "-c", code], cwd=tmp_path, env=env, capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr
    assert Path(done.stdout.strip()).resolve() == (ROOT / "aeroscale" / "__init__.py").resolve()


def test_results_json_written_by_the_cli_is_unchanged(tmp_path: Path) -> None:
    """results.json (through the cached document) is the document of the run."""
    from aeroscale.cli import main

    with pytest.raises(SystemExit):
        main(["run", str(TEXTBOOK), "-o", str(tmp_path / "run"), "--no-record"])
    written = json.loads((tmp_path / "run" / "results.json").read_text(encoding="utf-8"))
    assert written == aeroscale.run(aeroscale.load(TEXTBOOK)).to_json()
