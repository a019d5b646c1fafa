"""The Rerun recorder: writes a run's :class:`~aeroscale.results.Results` to an ``.rrd`` file.

This module is imported whenever the plugin registry is built (``aeroscale --help``,
``aeroscale plugins``, every ``aeroscale run``), so it must stay light: ``rerun`` (and its
pyarrow) is imported only inside :meth:`RerunRecorder.record`, through the private module
:mod:`aeroscale_rerun._writer`. Open a recording with ``aeroscale view FILE``; what it holds is
described in ``docs/recording.md``.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any, ClassVar

from aeroscale import hookimpl
from aeroscale.providers import Provider, RecorderProvider


class RerunRecorder(RecorderProvider):
    """Record root loci, V-g/V-f diagrams, the RFA fit, documents, time histories and sections.

    The recording has application id ``"aeroscale"`` and a recording id derived from the case
    name (the same case always gives the same id), and carries a default blueprint that lays
    the views out in tabs.
    """

    kind: ClassVar[str] = "rerun"
    suffix: ClassVar[str] = ".rrd"
    summary: ClassVar[str] = (
        "Rerun recording (.rrd): root loci, V-g/V-f, RFA fit, case, time histories and an "
        "animated section"
    )

    def record(self, results: Any, path: Any) -> None:
        """Write ``results`` to the Rerun file ``path``.

        Parameters
        ----------
        results : Results
            A finished run.
        path : str or Path
            The ``.rrd`` file to write (the engine stages it and makes the write atomic).
        """
        from aeroscale_rerun._writer import write_recording

        write_recording(results, Path(path))

    records_studies: ClassVar[bool] = True

    def record_study(self, study: dict[str, Any], path: Any) -> None:
        """Write a parameter study's plots (plain data, see docs/plugins.md) to ``path``."""
        from aeroscale_rerun._study import write_study_recording

        write_study_recording(study, Path(path))

    def record_similarity(
        self,
        title: str,
        histories: Mapping[str, Mapping[str, Mapping[str, Any]]],
        documents: Mapping[str, str],
        path: Any,
    ) -> None:
        """Write a similarity comparison to the Rerun file ``path`` (plain data only).

        Parameters
        ----------
        title : str
            The recording's name.
        histories : mapping
            ``{"full": {SIM@RATIO: {"t_bar": array, "pitch": array, ...}}, "model": {...}}``:
            the nondimensional time histories, overlaid per simulation on the ``t_bar``
            timeline.
        documents : mapping
            Name → Markdown text (ledger, outputs, attribution), one document view each.
        path : str or Path
        """
        from aeroscale_rerun._similarity import write_similarity

        write_similarity(title, histories, documents, Path(path))


@hookimpl
def aeroscale_providers() -> list[type[Provider]]:
    """Provide the ``rerun`` recorder."""
    return [RerunRecorder]
