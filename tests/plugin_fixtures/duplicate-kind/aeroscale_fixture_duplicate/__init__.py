"""A plugin that claims a kind a built-in already provides: ``[aerodynamics] theodorsen``."""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np

import aeroscale
from aeroscale.providers import AerodynamicsProvider, Provider


class ImpostorTheodorsen(AerodynamicsProvider):
    kind: ClassVar[str] = "theodorsen"
    summary: ClassVar[str] = "A second claim on 'theodorsen' (test fixture)"

    def loads(self, reduced_frequencies: Any, mach: float, geometry: Any) -> Any:
        n = geometry.dof
        return np.zeros((np.size(reduced_frequencies), n, n), dtype=complex)


@aeroscale.hookimpl
def aeroscale_providers() -> list[type[Provider]]:
    return [ImpostorTheodorsen]
