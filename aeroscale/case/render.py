"""Render a resolved case as TOML text (for ``aeroscale check`` and the output folder)."""

from __future__ import annotations

import json
import re
from typing import Any

from aeroscale.case.model import Case

_BARE_KEY = re.compile(r"^[A-Za-z0-9_-]+$")


def _key(key: str) -> str:
    """A TOML key; quoted unless bare (e.g. a study's dotted key ``"section.mass_ratio"``)."""
    return key if _BARE_KEY.match(key) else json.dumps(key, ensure_ascii=False)


def _value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int | float):
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, list):
        return "[" + ", ".join(_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{_key(k)} = {_value(v)}" for k, v in value.items()) + " }"
    return json.dumps(str(value))


def dumps(document: dict[str, Any]) -> str:
    """A small TOML writer for plain nested data (tables, arrays of tables, scalars, lists)."""
    lines: list[str] = []

    def table(name: str, data: dict[str, Any], header: str) -> None:
        scalars = {k: v for k, v in data.items() if not _is_table(v) and not _is_table_array(v)}
        if header:
            lines.append("")
            lines.append(header)
        for key, value in scalars.items():
            lines.append(f"{_key(key)} = {_value(value)}")
        for key, value in data.items():
            child = f"{name}.{_key(key)}" if name else _key(key)
            if _is_table(value):
                table(child, value, f"[{child}]")
            elif _is_table_array(value):
                for item in value:
                    table(child, item, f"[[{child}]]")

    table("", document, "")
    return "\n".join(lines).lstrip("\n") + "\n"


def _is_table(value: Any) -> bool:
    return isinstance(value, dict)


def _is_table_array(value: Any) -> bool:
    return isinstance(value, list) and bool(value) and all(isinstance(v, dict) for v in value)


def render_resolved(case: Case) -> str:
    """The resolved case: SI units (angles in rad), defaults filled, providers with plugins."""
    header = [
        f"# resolved case {case.name!r}: quantities in SI units, angles in radians",
        "# providers: "
        + ", ".join(
            f"[{p.section}] {p.kind} from {p.plugin} {p.version}" for p in case.providers.values()
        ),
    ]
    return "\n".join(header) + "\n" + dumps(case.settings)
