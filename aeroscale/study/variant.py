"""Load one variant of a study: the base case with some dotted keys set.

This is the only place a study turns (case file, {dotted key: value}) into a :class:`Case`;
everything else in :mod:`aeroscale.study` works on loaded cases.
"""

from __future__ import annotations

import copy
import tomllib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from aeroscale.case.load import _resolve, load_case
from aeroscale.case.locate import LineLocator
from aeroscale.case.model import Case
from aeroscale.case.problems import ProblemCollector
from aeroscale.registry import Registry


class VariantLoader:
    """Loads variants of one base case file, reading and parsing the file once.

    Parameters
    ----------
    path : Path
        The base case file.
    registry : Registry
    """

    def __init__(self, path: Path, registry: Registry):
        self.path = Path(path)
        self.registry = registry
        self.base: Case = load_case(self.path, registry)
        self._text = self.path.read_bytes().decode("utf-8-sig")
        self._document = tomllib.loads(self._text)

    def load(self, values: Mapping[str, Any], origin: str = "--vary") -> Case:
        """The base case with each dotted key of ``values`` set (raises ``CaseError``)."""
        document = copy.deepcopy(self._document)
        for key, value in values.items():
            *tables, last = key.split(".")
            node = document
            for table in tables:
                node = node.setdefault(table, {})
            node[last] = value
        collector = ProblemCollector(str(self.path), LineLocator(self._text), document)
        return _resolve(document, collector, self.registry, self.path)
