"""``aeroscale sweep``: run a parameter study of a case and tabulate it (docs/studies.md)."""

from __future__ import annotations

import json
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from aeroscale.errors import UsageError


def sweep_command(
    path: Path,
    vary: Sequence[str],
    output: Path,
    sample: str | None,
    seed: int | None,
    jobs: int | None,
    scheduler: str | None,
    yes: bool,
    json_only: bool,
    record: bool,
    figures: bool,
) -> int:
    from aeroscale.plugins import default_registry
    from aeroscale.study.cache import ResultCache
    from aeroscale.study.executors import executor
    from aeroscale.study.output import (
        CACHE,
        check_study_folder,
        open_study_folder,
        study_data,
        write_plots,
        write_tables,
    )
    from aeroscale.study.plan import merge_entries, option_entry, plan_study, table_entries
    from aeroscale.study.runner import StudyRun
    from aeroscale.study.settings import StudySettings
    from aeroscale.study.spec import SpecError, parse_sample
    from aeroscale.study.variant import VariantLoader

    registry = default_registry()
    loader = VariantLoader(path, registry)
    study = StudySettings.model_validate(loader.base.settings.get("study", {}))
    options = [option_entry(text) for text in vary]
    entries = merge_entries(table_entries(loader.base, study.specs()), options)
    sample_text = sample if sample is not None else study.sample
    try:
        drawn = parse_sample(sample_text) if sample_text is not None else None
    except SpecError as exc:
        raise UsageError(f"--sample {sample_text}: {exc}") from None
    plan = plan_study(
        loader.base, entries, drawn, seed if seed is not None else study.seed, allow_large=yes
    )
    check_study_folder(output)
    recorders = _recorders(registry, record, figures)
    runner = executor(jobs, scheduler)  # connects to a scheduler before anything is written
    open_study_folder(output)
    run = StudyRun(plan, loader, ResultCache(output / CACHE))
    progress = _Progress(len(plan.points), enabled=not json_only)
    started = time.perf_counter()
    try:
        table = run.run(runner, progress.update)
    except BaseException:  # Ctrl-C (KeyboardInterrupt, or a signal's own exception), a lost
        # cluster, a plugin failure: keep every finished row, then let main report it
        progress.stop()
        table = run.table()
        written = write_tables(table, output)
        print(
            f"aeroscale: {len(table.rows)} of {table.total} variants finished; they are in "
            f"{written['csv']} (run the sweep again to compute the rest)",
            file=sys.stderr,
        )
        raise
    progress.stop()
    seconds = time.perf_counter() - started
    written = write_tables(table, output)
    written.update(write_plots(study_data(loader.base.name, plan, table), output, recorders))
    counts = table.counts()
    if json_only:
        document = {
            "case": loader.base.name,
            "varied": list(plan.names),
            "variants": table.total,
            "counts": counts,
            "rows": table.records(),
        }
        print(json.dumps(document, indent=2))
    else:
        parts = ", ".join(f"{n} {status}" for status, n in sorted(counts.items()))
        print(
            f"{table.total} variants ({parts}); {run.evaluated} computed, "
            f"{run.from_cache} from the cache, in {seconds:.1f} s"
        )
        print("written: " + ", ".join(str(p) for p in written.values()))
    failed = table.failures()
    if failed:
        print(
            f"aeroscale: {len(failed)} of {len(table.rows)} variants failed; "
            f"the first: {failed[0].outcome.error}",
            file=sys.stderr,
        )
    return table.exit_code()


def _recorders(registry: Any, record: bool, figures: bool) -> list[Any]:
    from aeroscale.providers import RecorderProvider

    out = []
    for kind in registry.kinds("recorder"):
        provider = registry.get("recorder", kind).provider
        if not (issubclass(provider, RecorderProvider) and provider.records_studies):
            continue
        if (record and provider.default_enabled) or (figures and kind == "figures"):
            out.append(provider())
    return out


class _Progress:
    """A rich progress bar on stderr: count, rate and time left.

    Refreshed by hand (``auto_refresh=False``) at most ten times a second: no refresh thread,
    so worker processes can be forked safely while it is shown.
    """

    def __init__(self, total: int, enabled: bool):
        from rich.console import Console
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            TextColumn,
            TimeRemainingColumn,
        )

        self._progress = Progress(
            TextColumn("sweep"),
            BarColumn(),
            MofNCompleteColumn(),
            TextColumn("{task.fields[rate]}"),
            TextColumn("ETA"),
            TimeRemainingColumn(),
            console=Console(stderr=True),
            auto_refresh=False,
            disable=not enabled,
        )
        self._task = self._progress.add_task("sweep", total=total, rate="")
        self._started = time.perf_counter()
        self._shown = 0.0
        self._done = 0
        self._progress.start()

    def update(self, row: Any, cached: bool) -> None:
        self._done += 1
        now = time.perf_counter()
        rate = self._done / max(now - self._started, 1e-9)
        self._progress.update(self._task, advance=1, rate=f"{rate:.1f} variants/s")
        if now - self._shown > 0.1:
            self._shown = now
            self._progress.refresh()

    def stop(self) -> None:
        self._progress.refresh()
        self._progress.stop()
