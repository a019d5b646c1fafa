"""Render a validation page from its Jinja2 template (``templates/*.md.j2``).

Markdown, not HTML: no autoescaping; a missing name is an error (``StrictUndefined``), so a
study that stops providing a value fails the render instead of printing nothing. Block tags
sit on their own lines and leave no blank line behind (``trim_blocks``, ``lstrip_blocks``).
The template may call Python's ``format`` and the few builtins the page's arithmetic needs.
"""

from __future__ import annotations

import builtins
from collections.abc import Mapping
from typing import Any

#: Builtins a template may call (the page's expressions are small arithmetic on study data).
BUILTINS = ("abs", "enumerate", "float", "format", "len", "max", "min", "repr", "round", "str")


def render(template: str, context: Mapping[str, Any]) -> str:
    """The page ``templates/<template>`` rendered with ``context``."""
    import jinja2

    env = jinja2.Environment(
        loader=jinja2.PackageLoader("aeroscale.validation", "templates"),
        autoescape=False,
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
        keep_trailing_newline=True,
    )
    env.globals.update({name: getattr(builtins, name) for name in BUILTINS})
    # One newline at the end of the page, whatever the template ends with.
    return env.get_template(template).render(**context).rstrip("\n") + "\n"
