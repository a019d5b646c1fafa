"""Validation of aeroscale against Presente & Friedmann (``docs/validation/``).

Each study is a function returning data (``open_loop_*``, ``control_*`` modules); a page
module gathers the studies of one document, a Jinja2 template (``templates/*.md.j2``) renders
it, and ``python -m aeroscale.validation`` writes the pages and their figures. The paper
comparisons are asserted by ``pytest -m validation`` (``tests/validation/``), with the
tolerance of each beside it.

The studies read the cases of ``cases/presente2001`` from the source tree (this package is
used from a checkout: the pages and cases are the repository's, not the installed wheel's).
"""

from __future__ import annotations

#: Page name -> (page module, document path relative to the repository root).
PAGES = {
    "open-loop": ("aeroscale.validation.open_loop_page", "docs/validation/presente2001.md"),
    "control": ("aeroscale.validation.control_page", "docs/validation/presente2001-control.md"),
}
