"""The resolved, validated, immutable case."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from aeroscale.case.compose import Origin
from aeroscale.case.schema import FlowSettings, StabilitySettings
from aeroscale.model.section import Scales, TypicalSection
from aeroscale.providers import Provider


@dataclass(frozen=True)
class ResolvedProvider:
    """A provider chosen for a section, instantiated with its validated settings."""

    section: str
    kind: str
    plugin: str
    version: str
    instance: Provider
    #: The entry's name in an array of provider tables (``[[actuator]]``): its ``name`` key,
    #: default its kind.
    name: str = ""


@dataclass(frozen=True)
class Case:
    """A validated case: SI quantities, nondimensional section, providers chosen.

    Attributes
    ----------
    path : Path or None
        The case file.
    name : str
    description : str
    section : TypicalSection
    scales : Scales
        Dimensional scales (b, ω_α, ρ, a, μ).
    flow : FlowSettings
    stability : StabilitySettings
    providers : dict
        Section name → :class:`ResolvedProvider`.
    simulations : tuple
        Validated ``[[simulation]]`` entries.
    settings : dict
        The resolved settings of every table, as plain data (for ``check``, results and the
        study's cache key): SI values, defaults filled, atmospheres replaced by the density and
        speed of sound they stand for; ``extends`` and modifiers already applied.
    origins : dict
        Key path (e.g. ``("section", "pitch", "frequency")``) → :class:`Origin` of each value
        written in the case files or by a modifier (defaults have none).
    chain : tuple of str
        The files of the ``extends`` chain, **the named file first, the root base last**.
    actuators : tuple of ResolvedProvider
        Every actuator, in the order of the case's ``[[actuator]]`` entries (one for a single
        ``[actuator]`` table): control input j is ``actuators[j]``. ``providers["actuator"]``
        is the first.
    notes : tuple of str
        What the plausibility rules found suspicious but legal (see ``case/plausibility.py``).
    """

    path: Path | None
    name: str
    description: str
    section: TypicalSection
    scales: Scales
    flow: FlowSettings
    stability: StabilitySettings
    providers: dict[str, ResolvedProvider]
    simulations: tuple[Any, ...] = ()
    settings: dict[str, Any] = field(default_factory=dict)
    notes: tuple[str, ...] = ()
    origins: dict[tuple[str | int, ...], Origin] = field(default_factory=dict)
    chain: tuple[str, ...] = ()
    actuators: tuple[ResolvedProvider, ...] = ()

    def provider(self, section: str) -> Provider | None:
        resolved = self.providers.get(section)
        return resolved.instance if resolved is not None else None
