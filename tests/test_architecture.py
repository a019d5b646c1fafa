"""docs/architecture.md and the documents the code cites: they exist and are in step.

The code, tests and docs cite repository documents by path (``docs/theory.md §6``); a cited
document that is not in the repository (an outside design note, a renamed page) is a dead end
for a reader, so every such citation is checked here.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
ARCHITECTURE = ROOT / "docs" / "architecture.md"

#: Where citations are looked for: the package, the plugins, the tests (this file aside: it
#: names a missing document on purpose), the scripts, the docs and the README.
SOURCES = [
    *sorted((ROOT / "aeroscale").rglob("*.py")),
    *sorted((ROOT / "plugins").rglob("*.py")),
    *sorted(p for p in (ROOT / "tests").rglob("*.py") if p != Path(__file__).resolve()),
    *sorted((ROOT / "scripts").rglob("*.py")),
    *sorted((ROOT / "docs").rglob("*.md")),
    ROOT / "README.md",
]
#: A cited repository document: ``docs/…​.md`` or an upper-case ``NAME.md`` note.
CITATION = re.compile(r"(?<![\w/.])(docs/[\w./-]+\.md|[A-Z][A-Z_]+\.md)")


def test_every_cited_document_is_in_the_repository() -> None:
    missing = []
    for source in SOURCES:
        text = source.read_text(encoding="utf-8")
        for number, line in enumerate(text.splitlines(), start=1):
            for cited in CITATION.findall(line):
                candidates = [ROOT / cited, source.parent / cited]
                if not any(path.is_file() for path in candidates):
                    missing.append(f"{source.relative_to(ROOT)}:{number}: {cited}")
    assert missing == [], "cited documents not in the repository:\n" + "\n".join(missing)


def test_the_pattern_finds_a_citation() -> None:
    """The check above can fail: its pattern sees both forms of citation."""
    line = "the results document (DESIGN.md §6), the theory (docs/theory.md §1)"
    assert CITATION.findall(line) == ["DESIGN.md", "docs/theory.md"]


def test_results_section_names_every_key_of_the_shipped_results() -> None:
    """Every key of every shipped case's results document (the golden files), at the levels
    §5 describes, is named in docs/architecture.md §5."""
    text = ARCHITECTURE.read_text(encoding="utf-8")
    section = text[text.index("## 5. The results document") : text.index("## 6.")]
    keys: set[str] = set()
    for path in sorted((ROOT / "tests" / "fixtures" / "golden").glob("*.json")):
        document = json.loads(path.read_text(encoding="utf-8"))
        keys |= set(document) | set(document["open_loop"]) | set(document["scales"])
        for name in ("flutter", "divergence"):
            keys |= set(document["open_loop"][name] or {})
        for row in (*document["open_loop"]["crossings"], *document["closed_loop"]):
            keys |= set(row)
        for simulation in document["simulations"]:
            keys |= {k for k in simulation if not k.startswith("pzt_")}
    assert keys, "no golden results document found"
    unnamed = sorted(k for k in keys if not re.search(rf"(?<![\w]){re.escape(k)}(?![\w])", section))
    assert unnamed == [], f"docs/architecture.md §5 does not name: {unnamed}"


def test_readme_links_the_architecture() -> None:
    assert "(docs/architecture.md)" in (ROOT / "README.md").read_text(encoding="utf-8")


def test_plugin_guide_lists_every_section() -> None:
    """docs/plugins.md §6 has a row for every section of the table of sections."""
    from aeroscale.sections import SECTIONS

    guide = (ROOT / "docs" / "plugins.md").read_text(encoding="utf-8")
    contract = guide[guide.index("## 6. The contract of each section") :]
    rows = {
        line.split("|")[1].strip().strip("`")
        for line in contract.splitlines()
        if line.startswith("| `")
    }
    assert set(SECTIONS) <= rows, sorted(set(SECTIONS) - rows)
