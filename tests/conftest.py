"""Shared fixtures."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

ROOT = Path(__file__).resolve().parent.parent
CASES = ROOT / "cases"
#: The paper's cases as the full single files they were before `extends` (for text edits).
FULL_CASES = ROOT / "tests" / "fixtures" / "presente2001_full"


@pytest.fixture(scope="session", autouse=True)
def _user_cache(tmp_path_factory: pytest.TempPathFactory):
    """The suite's own user cache folder (aeroscale.scaling.gas_cache): a test never reads
    or writes the developer's ``~/.cache/aeroscale``."""
    import os

    before = os.environ.get("AEROSCALE_CACHE_DIR")
    os.environ["AEROSCALE_CACHE_DIR"] = str(tmp_path_factory.mktemp("user-cache"))
    yield
    if before is None:
        os.environ.pop("AEROSCALE_CACHE_DIR", None)
    else:
        os.environ["AEROSCALE_CACHE_DIR"] = before


@pytest.fixture(scope="session")
def registry():
    from aeroscale.plugins import default_registry

    return default_registry()


@pytest.fixture(scope="session")
def textbook_case():
    from aeroscale.case.load import load_case

    return load_case(CASES / "textbook" / "hodges_pierce.toml")


@pytest.fixture(scope="session")
def incompressible_case():
    from aeroscale.case.load import load_case

    return load_case(CASES / "presente2001" / "incompressible.toml")


def run_cli(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    """``aeroscale ARGV`` in process: (exit code, stdout, stderr)."""
    from aeroscale.cli import main

    with pytest.raises(SystemExit) as exit_info:
        main(argv)
    out, err = capsys.readouterr()
    code = exit_info.value.code
    return (code if isinstance(code, int) else 1), out, err


class ShippedRuns:
    """The shipped cases of ``cases/`` each loaded and run once for the whole session.

    Several modules read the same shipped run (tests/test_cases.py's golden check, the
    margins, the python-control interchange, the report's typed page): a closed-loop case
    costs 3–6 s of CPU, so each is run by the first test that asks and shared by the rest.
    Only unmodified shipped files belong here (a case a test writes or modifies is run by
    that test). ``document`` hands each caller its own deep copy of the results document, so
    a test that edits its document cannot change another test's."""

    def __init__(self) -> None:
        self._runs: dict[Path, tuple[Any, Any, dict[str, Any]]] = {}

    def _get(self, path: Path) -> tuple[Any, Any, dict[str, Any]]:
        from aeroscale.case.load import load_case
        from aeroscale.engine import run

        path = Path(path).resolve()
        if not path.is_relative_to(CASES):
            raise ValueError(f"{path} is not a shipped case under {CASES}")
        if path not in self._runs:
            case = load_case(path)
            results = run(case)
            self._runs[path] = case, results, results.to_json()
        return self._runs[path]

    def results(self, path: Path) -> tuple[Any, Any]:
        """(case, typed results) of the shipped case at ``path``; shared: do not mutate."""
        case, results, _ = self._get(path)
        return case, results

    def document(self, path: Path) -> tuple[Any, dict[str, Any]]:
        """(case, results document) of the shipped case at ``path``; the document is a copy."""
        import copy

        case, _, document = self._get(path)
        return case, copy.deepcopy(document)


@pytest.fixture(scope="session")
def shipped() -> ShippedRuns:
    return ShippedRuns()


@pytest.fixture
def figures_left_out(monkeypatch: pytest.MonkeyPatch) -> None:
    """The run page drawn without its figures (``aeroscale.report.figures.all_figures`` → []).

    For the tests of which page is written, replaced, listed or refused: drawing a run's
    three to ten figures is none of what they test. The figures themselves keep their tests
    in the default suite (tests/test_report.py, tests/test_figures.py,
    tests/test_hostile_folders.py's damaged documents)."""
    from aeroscale.report import figures

    monkeypatch.setattr(figures, "all_figures", lambda results, crossings=(): [])


#: compare_fits's comparisons by (the case's settings, kinds, counts): see ``fits_shared``.
_FITS: dict[str, Any] = {}


def share_fits(monkeypatch: pytest.MonkeyPatch) -> None:
    """Patch ``aeroscale.analysis.fits.compare_fits`` to compute once a session for each
    case's settings (the ``fits_shared`` fixture; session fixtures call it in a
    ``pytest.MonkeyPatch.context()``)."""
    import json

    from aeroscale.analysis import fits

    compute = fits.compare_fits

    def shared(case: Any, *args: Any, **kwargs: Any) -> Any:
        key = json.dumps([case.settings, args, kwargs], sort_keys=True, default=str)
        if key not in _FITS:
            _FITS[key] = compute(case, *args, **kwargs)
        return _FITS[key]

    monkeypatch.setattr(fits, "compare_fits", shared)


@pytest.fixture
def fits_shared(monkeypatch: pytest.MonkeyPatch) -> None:
    """``aeroscale.analysis.fits.compare_fits`` computed once a session for each case.

    ``run --report`` puts a table of optimised fits (8 least-squares fits, 2–4 s of CPU) on
    the page. The comparison is a function of the case's settings alone, so a test that
    runs the same case with ``--report`` again (to see which page is replaced or refused)
    reuses the first comparison: the page is the same page. ``aeroscale fit`` and
    tests/test_minimum_state.py's fit tests still compute theirs."""
    share_fits(monkeypatch)


# --- the two workers' schedule (scripts/test.sh: -n 2 --dist loadgroup) ----------------------

#: The files that read ``shipped``: one xdist group, so each shipped case is run once in the
#: session on one worker instead of once on each worker that runs one of these files.
SHIPPED_GROUP = (
    "test_cases.py",
    "test_statespace.py",
    "test_closed_loop.py",
    "test_margins.py",
    "test_report_typed.py",
)

#: Seconds of ``--durations=0`` by file (2026-12-23, two workers at load 5–7; docs/testing.md),
#: the costliest first: the queue hands the heaviest group out first, so the last file a worker
#: takes is a short one. A file not listed is taken after these, in collection order.
FILE_COST = {
    "shipped": 166.0,
    "test_import_budget.py": 71.2,
    "test_report.py": 49.0,
    "test_similarity.py": 47.1,
    "test_study.py": 44.6,
    "test_minimum_state.py": 37.3,
    "test_pk.py": 33.2,
    "test_hostile_folders.py": 30.1,
    "test_output_folders.py": 29.4,
    "test_design.py": 25.1,
    "test_lco.py": 23.2,
    "test_scaling.py": 22.9,
    "test_figures.py": 19.8,
    "test_hb_vs_sweep.py": 17.5,
    "test_bad_cases.py": 16.4,
    "test_springloop.py": 15.5,
    "test_notebook.py": 10.8,
    "test_fuzz_folders.py": 10.6,
    "test_hostile_cli.py": 10.1,
}


def _group(item: pytest.Item) -> str:
    name = item.path.name
    return "shipped" if name in SHIPPED_GROUP else name


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Under xdist's ``--dist loadgroup`` (scripts/test.sh), each file is one group (so its
    module fixtures are computed once, as under ``loadfile``) but for the files of
    ``SHIPPED_GROUP``, which share one; the groups are queued costliest first (``FILE_COST``).
    The order of the tests within a file is kept; without xdist only the file order changes."""
    if not getattr(config.option, "loadgroup", False):  # set on xdist's workers
        return  # one process (or another --dist): collection order, as before
    for item in items:
        if not any(mark.name == "xdist_group" for mark in item.iter_markers()):
            item.add_marker(pytest.mark.xdist_group(_group(item)))
    position = {group: index for index, group in enumerate(dict.fromkeys(map(_group, items)))}
    items.sort(key=lambda item: (-FILE_COST.get(_group(item), 0.0), position[_group(item)]))
