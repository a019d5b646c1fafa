"""``python -m aeroscale.validation [PAGE ...] [--no-figures]``: regenerate the validation pages.

PAGE is ``open-loop`` (``docs/validation/presente2001.md``) or ``control``
(``docs/validation/presente2001-control.md``); none means both. Each page is written whole or
not at all; its figures go to ``docs/validation/figures``. Run from the repository root of a
checkout. Exit 1 if a statement a page makes is no longer supported by the numbers (the page
lists it at its end; ``pytest -m validation`` asserts the same comparisons).
"""

from __future__ import annotations

import argparse
import importlib
import sys
import time
from pathlib import Path

from aeroscale.validation import PAGES

ROOT = Path(__file__).resolve().parents[2]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m aeroscale.validation", description=__doc__)
    parser.add_argument("pages", nargs="*", metavar="PAGE", help=" or ".join(PAGES))
    parser.add_argument("--no-figures", action="store_true", help="write the pages only")
    args = parser.parse_args(argv)
    unknown = [name for name in args.pages if name not in PAGES]
    if unknown:
        parser.error(f"unknown page {unknown[0]!r}; the pages are {', '.join(PAGES)}")
    import matplotlib

    matplotlib.use("Agg")
    from aeroscale.report import write_text_atomic

    status = 0
    for name in args.pages or list(PAGES):
        module_name, document = PAGES[name]
        module = importlib.import_module(module_name)
        start = time.perf_counter()
        studies = module.studies()
        if not args.no_figures:
            module.figures(studies)
        context = module.page_context(studies)
        write_text_atomic(ROOT / document, module.page(studies))
        print(f"wrote {document} in {time.perf_counter() - start:.0f} s", file=sys.stderr)
        for statement in context.get("CHECKS", []):
            print(f"  no longer supported by the numbers: {statement}", file=sys.stderr)
            status = 1
    return status


if __name__ == "__main__":
    raise SystemExit(main())
