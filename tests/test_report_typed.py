"""The run page reads the typed results (aeroscale.results), not the results document: the
page built from a run's ``Results`` is the page built from its ``results.json`` alone (the
path of a folder without arrays), value for value."""

from __future__ import annotations

from pathlib import Path

import pytest

from aeroscale.toml_writer import dumps
from tests.conftest import ROOT, ShippedRuns

# aeroscale.report's modules are imported in the tests: imported here, at collection, they
# would stand for the function aeroscale.report in tests/test_api.py's identity check

CASES = [
    ROOT / "cases" / "textbook" / "hodges_pierce.toml",  # open loop, Mach-independent
    ROOT / "cases" / "presente2001" / "full_scale_control.toml",  # closed loop, margins
]


@pytest.mark.parametrize("path", CASES, ids=lambda p: p.stem)
def test_the_page_of_typed_results_is_the_page_of_the_document(
    path: Path, monkeypatch: pytest.MonkeyPatch, shipped: ShippedRuns
) -> None:
    from aeroscale.report import figures as fg
    from aeroscale.report.html import render_run
    from aeroscale.report.load_folder import RunInput

    _, results = shipped.results(path)  # aeroscale.run(aeroscale.load(path)), once a session
    document = results.to_json()
    text = dumps(results.settings)
    # the figures are the figure modules' (drawn from Results in both paths): left out here
    monkeypatch.setattr(fg, "all_figures", lambda results, crossings: [])
    typed = render_run(RunInput(None, document, text, results))
    plain = render_run(RunInput(None, document, text, None))
    assert typed == plain
    assert "flutter" in typed
    assert bool(results.closed_loop) == ("Stability margins at each speed ratio" in typed)


def test_the_page_shows_the_typed_values(
    monkeypatch: pytest.MonkeyPatch, shipped: ShippedRuns
) -> None:
    import dataclasses

    from aeroscale.report import figures as fg
    from aeroscale.report.html import render_run
    from aeroscale.report.load_folder import RunInput

    _, results = shipped.results(CASES[1])  # aeroscale.run(aeroscale.load(...)), once a session
    monkeypatch.setattr(fg, "all_figures", lambda results, crossings: [])
    # a typed value that the document does not hold: the page shows the typed one
    first = dataclasses.replace(results.closed_loop[0], speed_ratio=0.123456)
    flutter = results.open_loop.flutter
    assert flutter is not None
    changed = dataclasses.replace(results, closed_loop=[first, *results.closed_loop[1:]])
    page = render_run(RunInput(None, results.to_json(), None, changed))
    assert '<td class="n">0.1235</td>' in page
    assert f'<td class="n">{flutter.speed:.4f}</td>' in page
