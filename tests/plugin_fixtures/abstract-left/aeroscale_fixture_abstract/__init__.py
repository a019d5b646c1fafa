"""A plugin whose ``[aerodynamics] half-done`` provider forgets ``loads()`` (abstract in
:class:`aeroscale.providers.AerodynamicsProvider`): the registry must refuse it, naming the
plugin, the class, the section and the method, before any case runs."""

from __future__ import annotations

from typing import Any, ClassVar

import aeroscale
from aeroscale.providers import AerodynamicsProvider, Provider


class HalfDoneAerodynamics(AerodynamicsProvider):
    kind: ClassVar[str] = "half-done"
    summary: ClassVar[str] = "Diagnostics but no loads (test fixture)"

    def diagnostics(self, reduced_frequencies: Any, mach: float, geometry: Any) -> dict[str, Any]:
        return {}


@aeroscale.hookimpl
def aeroscale_providers() -> list[type[Provider]]:
    return [HalfDoneAerodynamics]
