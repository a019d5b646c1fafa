"""Reports: one self-contained HTML page per run, study or similarity check (docs/report.md).

:mod:`~aeroscale.report.load_folder` reads an output folder, :mod:`~aeroscale.report.figures`
builds the figures (shared with ``aeroscale run --figures``), :mod:`~aeroscale.report.html`
renders the page from the templates in ``templates/``.
"""

from __future__ import annotations

import sys
import types
from pathlib import Path
from typing import Any


def write_text_atomic(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary sibling renamed into place, so a failed
    write leaves the previous file (or none), never half a page."""
    from aeroscale.output_folder import write_atomically

    path.parent.mkdir(parents=True, exist_ok=True)
    write_atomically(
        path, lambda temporary: temporary.write_text(text, encoding="utf-8"), ".partial"
    )


class _CallableModule(types.ModuleType):
    """This package is also the API's :func:`aeroscale.report` (docs/api.md): importing a
    subpackage binds its name on the parent package, so ``aeroscale.report`` is this module
    once it is imported, and calling it calls :func:`aeroscale.report.page.write_report`, as
    :func:`aeroscale.api.report` does."""

    def __call__(self, source: Any, path: Any) -> Path:
        from aeroscale.report.page import write_report

        return write_report(source, path)


sys.modules[__name__].__class__ = _CallableModule
