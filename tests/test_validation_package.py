"""aeroscale.validation without its studies (fast; the studies run in ``pytest -m validation``)."""

from __future__ import annotations

import jinja2
import pytest

from aeroscale.validation import PAGES
from aeroscale.validation.__main__ import main
from aeroscale.validation.templates import render


def test_unknown_page_is_a_usage_error(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exit_info:
        main(["open_loop"])
    assert exit_info.value.code == 2
    err = capsys.readouterr().err
    assert "unknown page 'open_loop'" in err and "open-loop, control" in err


@pytest.mark.parametrize("template", ["presente2001.md.j2", "presente2001-control.md.j2"])
def test_a_missing_value_fails_the_render(template: str) -> None:
    # StrictUndefined: a study that stops providing a value cannot render as an empty cell.
    with pytest.raises(jinja2.UndefinedError):
        render(template, {})


def test_every_page_has_a_document_under_docs_validation() -> None:
    from tests.conftest import ROOT

    for module, document in PAGES.values():
        assert module.startswith("aeroscale.validation.")
        assert (ROOT / document).is_file(), document
